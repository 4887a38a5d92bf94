"""Region merging on a cut-cost criterion and a size criterion.

Watershed over-segments: noise makes small basins, and a smooth surface can be split where two
floods met on flat ground. A cut between two parts deserves to stay only where the surface is
concave (or saddle-shaped) along it, the minima rule of Hoffman and Richards. So:

1. Cut cost: neighbouring regions whose shared boundary is, on average, weaker than
   ``min_strength`` are merged, weakest boundary first (the boundary sums are updated as regions
   grow, so the order is exact, not a one-shot threshold).
2. Size: a region below ``min_area`` of the total area joins the neighbour across its weakest
   boundary (the paper's size criterion).
3. Count: optionally, the weakest boundaries are merged until at most ``max_parts`` remain.

The loop is over regions (tens to hundreds), with a heap; never over vertices.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handlegrasp.errors import InputError
from handlegrasp.tolerances import DIVISION_FLOOR

__all__ = ["RegionGraph", "merge_regions"]


@dataclass
class RegionGraph:
    """Regions of a face labelling and their shared boundaries (mutable while merging).

    Attributes
    ----------
    area : dict region -> total face area
    length : dict region -> dict neighbour -> shared boundary length
    strength : dict region -> dict neighbour -> length-weighted sum of boundary strength
    """

    area: dict[int, float]
    length: dict[int, dict[int, float]]
    strength: dict[int, dict[int, float]]
    level: dict[int, float]
    contrast: float = 0.0

    @classmethod
    def build(
        cls,
        labels: NDArray[np.int64],
        face_areas: NDArray[np.float64],
        pairs: NDArray[np.int64],
        edge_length: NDArray[np.float64],
        edge_strength: NDArray[np.float64],
        face_level: NDArray[np.float64] | None = None,
        contrast: float = 0.0,
    ) -> RegionGraph:
        """From face labels (m,), face areas (m,), face pairs (p, 2) and per-pair values (p,).

        ``face_level`` (m,) is the same boundary measure read on the faces; a boundary counts
        only by how much it exceeds ``contrast`` times the larger of its two regions' mean level.
        """
        k = int(labels.max()) + 1
        area = np.bincount(labels, weights=face_areas, minlength=k)
        if face_level is None:
            face_level = np.zeros(len(labels))
        lev = np.bincount(labels, weights=face_areas * face_level, minlength=k)
        la, lb = labels[pairs[:, 0]], labels[pairs[:, 1]]
        cut = la != lb
        a, b = np.minimum(la, lb)[cut], np.maximum(la, lb)[cut]
        key = a * k + b
        uk, inv = np.unique(key, return_inverse=True)
        sl = np.bincount(inv, weights=edge_length[cut])
        ss = np.bincount(inv, weights=edge_length[cut] * edge_strength[cut])
        length: dict[int, dict[int, float]] = {r: {} for r in range(k)}
        strength: dict[int, dict[int, float]] = {r: {} for r in range(k)}
        for ra, rb, lv, sv in zip(
            (uk // k).tolist(), (uk % k).tolist(), sl.tolist(), ss.tolist(), strict=True
        ):
            length[ra][rb] = length[rb][ra] = lv
            strength[ra][rb] = strength[rb][ra] = sv
        return cls(
            {r: float(area[r]) for r in range(k)},
            length,
            strength,
            {r: float(lev[r]) for r in range(k)},
            float(contrast),
        )

    def mean_strength(self, a: int, b: int) -> float:
        """Mean boundary strength between regions ``a`` and ``b`` above the regions' level."""
        s = self.strength[a][b] / max(self.length[a][b], DIVISION_FLOOR)
        if self.contrast:
            la = self.level[a] / max(self.area[a], DIVISION_FLOOR)
            lb = self.level[b] / max(self.area[b], DIVISION_FLOOR)
            s -= self.contrast * max(la, lb)
        return s

    def weakest_neighbour(self, a: int) -> int | None:
        """The neighbour of ``a`` across the weakest boundary, or None if ``a`` has none."""
        if not self.length[a]:
            return None
        return min(self.length[a], key=lambda b: (self.mean_strength(a, b), b))

    def merge(self, a: int, b: int) -> None:
        """Merge region ``b`` into region ``a``."""
        for c in list(self.length[b]):
            lv, sv = self.length[b].pop(c), self.strength[b].pop(c)
            del self.length[c][b], self.strength[c][b]
            if c == a:
                continue
            self.length[a][c] = self.length[c][a] = self.length[a].get(c, 0.0) + lv
            self.strength[a][c] = self.strength[c][a] = self.strength[a].get(c, 0.0) + sv
        self.area[a] += self.area.pop(b)
        self.level[a] += self.level.pop(b)
        del self.length[b], self.strength[b]


def merge_regions(
    labels: NDArray[np.int64],
    face_areas: NDArray[np.float64],
    pairs: NDArray[np.int64],
    edge_length: NDArray[np.float64],
    edge_strength: NDArray[np.float64],
    *,
    min_strength: float = 0.0,
    min_area: float = 0.0,
    max_parts: int | None = None,
    face_level: NDArray[np.float64] | None = None,
    contrast: float = 0.0,
) -> NDArray[np.int64]:
    """Merge the regions of a face labelling; returns new face labels 0..k-1, (m,).

    Parameters
    ----------
    labels : (m,) int, 0..k-1
    face_areas : (m,) float
    pairs : (p, 2) int, adjacent faces
    edge_length : (p,) float, length of each shared edge
    edge_strength : (p,) float, how strongly each shared edge marks a part boundary
    min_strength : boundaries weaker than this (on average) are merged away
    min_area : fraction of the total area below which a region joins a neighbour
    max_parts : merge the weakest boundaries until at most this many regions remain
    face_level : (m,) float, the boundary measure on each face (see ``contrast``)
    contrast : a boundary's strength is its mean minus ``contrast`` times the larger mean
        ``face_level`` of its two regions, so a cut through a uniformly concave area (the
        inside of a cup, where two floods met) is weak although it is concave
    """
    if not 0.0 <= min_area < 1.0:
        raise InputError(f"min_area must be a fraction in [0, 1), got {min_area}")
    if max_parts is not None and max_parts < 1:
        raise InputError(f"max_parts must be >= 1 or None, got {max_parts}")
    labels = np.unique(labels, return_inverse=True)[1].astype(np.int64)
    rg = RegionGraph.build(
        labels, face_areas, pairs, edge_length, edge_strength, face_level, contrast
    )
    parent = np.arange(int(labels.max()) + 1)

    def join(a: int, b: int) -> None:
        rg.merge(a, b)
        parent[b] = a

    # 1. Cut cost, weakest first, with lazy deletion of stale heap entries.
    heap = [(rg.mean_strength(a, b), a, b) for a in rg.length for b in rg.length[a] if a < b]
    heapq.heapify(heap)
    while heap:
        s, a, b = heapq.heappop(heap)
        if a not in rg.area or b not in rg.area or b not in rg.length[a]:
            continue
        if abs(rg.mean_strength(a, b) - s) > 1e-12 * max(1.0, abs(s)):
            continue
        if s >= min_strength:
            break
        if rg.area[b] > rg.area[a]:
            a, b = b, a
        join(a, b)
        for c in rg.length[a]:
            heapq.heappush(heap, (rg.mean_strength(a, c), min(a, c), max(a, c)))

    # 2. Size: smallest region first into its weakest-bounded neighbour.
    total = sum(rg.area.values())
    alone: set[int] = set()  # separate shells with no neighbour stay as they are
    while len(rg.area) - len(alone) > 1:
        small = min((r for r in rg.area if r not in alone), key=lambda r: (rg.area[r], r))
        if rg.area[small] >= min_area * total:
            break
        nb = rg.weakest_neighbour(small)
        if nb is None:
            alone.add(small)
            continue
        join(nb, small)
    # 3. Count.
    while max_parts is not None and len(rg.area) > max_parts:
        best = min(
            ((rg.mean_strength(a, b), a, b) for a in rg.length for b in rg.length[a] if a < b),
            default=None,
        )
        if best is None:
            break
        _, a, b = best
        join(a, b) if rg.area[a] >= rg.area[b] else join(b, a)

    # Resolve the union chains.
    root = parent.copy()
    while True:
        nxt = root[root]
        if np.array_equal(nxt, root):
            break
        root = nxt
    return np.unique(root[labels], return_inverse=True)[1].astype(np.int64)
