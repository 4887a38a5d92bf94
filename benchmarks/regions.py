"""Grip regions of the YCB handle objects, read from ``benchmarks/handle_regions.toml``.

A region is a list of half-space conditions in the mesh frame as shipped: the coordinate of a
point along a direction (an axis or a unit vector) above ``gt`` and/or below ``lt``; a point is
in the region when all hold. The file is validation data (see its header).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from benchmarks.errors import BenchError
from benchmarks.gates import _toml

__all__ = ["REGIONS_FILE", "Condition", "Region", "load_regions"]

REGIONS_FILE = Path(__file__).resolve().parent / "handle_regions.toml"
_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class Condition:
    """``gt < points @ direction < lt`` (either bound may be absent)."""

    direction: tuple[float, float, float]
    gt: float = -np.inf
    lt: float = np.inf

    def holds(self, points: np.ndarray) -> np.ndarray:
        t = np.asarray(points, dtype=float).reshape(-1, 3) @ np.asarray(self.direction)
        return (t > self.gt) & (t < self.lt)

    def describe(self) -> str:
        d = next((k for k, v in _AXES.items() if v == self.direction),
                 "(" + ", ".join(f"{c:.3f}" for c in self.direction) + ")")
        lo = f"{self.gt:g} < " if np.isfinite(self.gt) else ""
        hi = f" < {self.lt:g}" if np.isfinite(self.lt) else ""
        return f"{lo}{d}{hi}"


@dataclass(frozen=True)
class Region:
    """Where people grasp one object: ``grip`` says what it is, ``why`` how it was measured."""

    name: str
    grip: str
    conditions: tuple[Condition, ...]
    why: str = ""

    def contains(self, points: np.ndarray) -> np.ndarray:
        """(n,) bool: which of the (n, 3) points lie in the region."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        inside = np.ones(len(p), dtype=bool)
        for condition in self.conditions:
            inside &= condition.holds(p)
        return inside

    def describe(self) -> str:
        return " and ".join(c.describe() for c in self.conditions)


def _condition(name: str, raw: dict) -> Condition:
    along = raw.get("along")
    if isinstance(along, str) and along in _AXES:
        direction = _AXES[along]
    elif isinstance(along, list) and len(along) == 3:
        v = np.asarray(along, dtype=float)
        if not abs(np.linalg.norm(v) - 1.0) < 1e-2:
            raise BenchError(f"{name}: direction {along} is not a unit vector")
        direction = tuple(float(c) for c in v / np.linalg.norm(v))
    else:
        raise BenchError(f"{name}: 'along' must be x, y, z or [dx, dy, dz], got {along!r}")
    if "gt" not in raw and "lt" not in raw:
        raise BenchError(f"{name}: a condition needs 'gt' or 'lt'")
    return Condition(direction, float(raw.get("gt", -np.inf)), float(raw.get("lt", np.inf)))


def load_regions(path: str | Path = REGIONS_FILE) -> dict[str, Region]:
    """Object stem (``"025_mug"``) -> its grip region, in the file's order."""
    with Path(path).open("rb") as fh:
        raw = _toml().load(fh)
    out = {}
    for name, entry in raw.items():
        conditions = tuple(_condition(name, c) for c in entry.get("where", []))
        if not conditions:
            raise BenchError(f"{name}: no 'where' conditions")
        out[name] = Region(name, str(entry.get("grip", "")), conditions, str(entry.get("why", "")))
    return out
