"""HandleNet: which part of an object people grasp (paper IV), from the parts' 8-number codes.

The network, the choice rules (the tournament, the thin-part, stand-out and cap rules, whether
any part is a handle), the weights, and training with its data. The analysis that runs the
stages and calls the choice is :mod:`handlegrasp.analysis` (``handlegrasp.find_handle``).
"""

from __future__ import annotations

from handlegrasp.handle.choose import choose_handle, pair_scores
from handlegrasp.handle.net import CODE_SIZE, HandleNet
from handlegrasp.handle.train import train
from handlegrasp.handle.weights import load_weights, save_weights, shipped_path, weights_meta

__all__ = [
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


#: names that moved out of this package, and where they live now
_MOVED = {"find_handle": "handlegrasp.analysis", "Analysis": "handlegrasp.analysis"}


def __getattr__(name: str) -> object:
    if name in _MOVED:
        raise AttributeError(f"handlegrasp.handle.{name} moved to {_MOVED[name]}.{name} "
                             f"(also handlegrasp.{name}): the analysis runs the stages, this "
                             "package is the network and the choice")
    raise AttributeError(f"module 'handlegrasp.handle' has no attribute {name!r}")
