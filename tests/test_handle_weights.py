"""HandleNet weights: shipped in the package, loaded safely, refused when wrong."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import handlegrasp.handle as handle_pkg
from handlegrasp.errors import WeightsError
from handlegrasp.handle import HandleNet, load_weights, save_weights, shipped_path, weights_meta
from handlegrasp.handle.weights import FORMAT

# Weights round-trip through .npz exactly (float64 stored as is).
ROUNDTRIP_ATOL = 0.0


def test_shipped_weights_live_in_the_package_and_load(tmp_path, monkeypatch) -> None:
    path = shipped_path()
    assert path.is_file() and path.parent == Path(handle_pkg.__file__).parent
    assert path.stat().st_size < 20_000  # a small file
    monkeypatch.chdir(tmp_path)  # found from the package, not the working folder
    net = load_weights()
    assert isinstance(net, HandleNet) and net.w1.shape == (5, 16) and net.w2.shape == (1, 5)
    meta = weights_meta()
    assert meta["format"] == FORMAT and meta["seed"] == 0
    assert meta["metrics"]["test_ideal"] == 1.0


def test_save_and_load_round_trip(tmp_path) -> None:
    net = load_weights()
    path = save_weights(tmp_path / "copy.npz", net, {"note": "copy"})
    again = load_weights(path)
    for name, arr in net.arrays().items():
        np.testing.assert_allclose(getattr(again, name), arr, atol=ROUNDTRIP_ATOL)
    assert weights_meta(path)["note"] == "copy"


def test_missing_weights_raise(tmp_path) -> None:
    with pytest.raises(WeightsError, match="no HandleNet weights"):
        load_weights(tmp_path / "absent.npz")


def test_garbage_file_raises(tmp_path) -> None:
    path = tmp_path / "garbage.npz"
    path.write_bytes(b"this is not a zip archive")
    with pytest.raises(WeightsError, match="not a readable"):
        load_weights(path)


def _write(path: Path, meta: object, **arrays) -> Path:
    with open(path, "wb") as f:
        np.savez(f, meta=np.array(json.dumps(meta)), **arrays)
    return path


def test_mismatched_shapes_raise(tmp_path) -> None:
    arrays = dict(load_weights().arrays())
    arrays["w1"] = np.zeros((6, 16))  # a 16-6-1 network
    path = _write(tmp_path / "wide.npz", {"format": FORMAT}, **arrays)
    with pytest.raises(WeightsError, match="shape"):
        load_weights(path)


def test_missing_array_or_wrong_format_raise(tmp_path) -> None:
    arrays = dict(load_weights().arrays())
    with pytest.raises(WeightsError, match="format"):
        load_weights(_write(tmp_path / "old.npz", {"format": "v0"}, **arrays))
    del arrays["b2"]
    with pytest.raises(WeightsError, match="needs"):
        load_weights(_write(tmp_path / "short.npz", {"format": FORMAT}, **arrays))


def test_pickled_arrays_are_refused(tmp_path) -> None:
    arrays = dict(load_weights().arrays())
    arrays["w1"] = np.array([{"evil": 1}], dtype=object)
    path = tmp_path / "pickle.npz"
    with open(path, "wb") as f:
        np.savez(f, meta=np.array(json.dumps({"format": FORMAT})), **arrays)
    with pytest.raises(WeightsError):
        load_weights(path)


def test_non_finite_weights_raise() -> None:
    arrays = dict(load_weights().arrays())
    arrays["b1"] = np.full(5, np.nan)
    with pytest.raises(WeightsError, match="non-finite"):
        HandleNet(**arrays)
