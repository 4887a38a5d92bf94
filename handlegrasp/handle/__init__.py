"""HandleNet: which part of an object people grasp (paper IV), from the parts' 8-number codes."""

from __future__ import annotations

from handlegrasp.handle.choose import choose_handle, pair_scores
from handlegrasp.handle.find import Analysis, find_handle
from handlegrasp.handle.net import CODE_SIZE, HandleNet
from handlegrasp.handle.train import train
from handlegrasp.handle.weights import load_weights, save_weights, shipped_path, weights_meta

__all__ = [
    "Analysis",
    "find_handle",
    "CODE_SIZE",
    "HandleNet",
    "choose_handle",
    "pair_scores",
    "train",
    "load_weights",
    "save_weights",
    "shipped_path",
    "weights_meta",
]
