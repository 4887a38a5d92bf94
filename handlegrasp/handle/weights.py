"""Saving and safely loading HandleNet weights (plain numpy ``.npz``, no pickle).

The shipped file ``weights.npz`` lives inside this package and is found with
:mod:`importlib.resources`, never from the working directory.
"""

from __future__ import annotations

import json
import os
import zipfile
from importlib import resources
from pathlib import Path

import numpy as np

from handlegrasp.errors import WeightsError
from handlegrasp.handle.net import HandleNet

__all__ = ["SHIPPED_NAME", "FORMAT", "shipped_path", "save_weights", "load_weights", "weights_meta"]

SHIPPED_NAME = "weights.npz"
FORMAT = "handlegrasp.handlenet.v1"  # bump when the network or its input code changes


def shipped_path() -> Path:
    """Path of the weights file shipped inside the package."""
    return Path(str(resources.files("handlegrasp.handle").joinpath(SHIPPED_NAME)))


def save_weights(path: str | os.PathLike, net: HandleNet, meta: dict | None = None) -> Path:
    """Write ``net`` (and JSON-able ``meta``: seed, accuracies...) to an ``.npz`` file."""
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz") if path.suffix else path.with_suffix(".npz")
    path.parent.mkdir(parents=True, exist_ok=True)
    header = {"format": FORMAT, **(meta or {})}
    with open(path, "wb") as f:  # a file object: numpy must not rename the path
        np.savez(f, meta=np.array(json.dumps(header, sort_keys=True)), **net.arrays())
    return path


def _read(path: Path) -> tuple[HandleNet, dict]:
    if not path.is_file():
        raise WeightsError(
            f"no HandleNet weights at {path}; run `handlegrasp train --out {path}` to make them"
        )
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise WeightsError(f"{path} is not a readable .npz weights file: {exc}") from None
    try:
        meta = json.loads(str(arrays.pop("meta")))
    except (KeyError, json.JSONDecodeError) as exc:
        raise WeightsError(f"{path} has no valid 'meta' header ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        found = meta.get("format") if isinstance(meta, dict) else meta
        raise WeightsError(f"{path} holds weights of format {found!r}; expected {FORMAT!r}")
    expected = set(HandleNet.__dataclass_fields__)
    if set(arrays) != expected:
        raise WeightsError(
            f"{path} has arrays {sorted(arrays)}; the 16-5-1 network needs {sorted(expected)}"
        )
    return HandleNet(**arrays), meta


_CACHE: dict[tuple[str, float], tuple[HandleNet, dict]] = {}


def _cached(path: Path) -> tuple[HandleNet, dict]:
    try:
        key = (str(path.resolve()), path.stat().st_mtime)
    except OSError:
        return _read(path)
    if key not in _CACHE:
        _CACHE[key] = _read(path)
    return _CACHE[key]


def load_weights(source: str | os.PathLike | HandleNet | None = None) -> HandleNet:
    """The network from a file (default: the shipped weights), or ``source`` itself.

    Raises
    ------
    WeightsError
        If the file is missing, unreadable, or its arrays do not fit the 16-5-1 network.
    """
    if isinstance(source, HandleNet):
        return source
    return _cached(shipped_path() if source is None else Path(source))[0]


def weights_meta(source: str | os.PathLike | None = None) -> dict:
    """The JSON header stored with the weights (seed, training metrics...)."""
    return dict(_cached(shipped_path() if source is None else Path(source))[1])
