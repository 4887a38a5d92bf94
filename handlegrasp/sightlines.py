"""A single view's lines of sight: the directions from its camera to what it observed.

The completion (:mod:`handlegrasp.view_completion`) asks which observed point a ray from the
camera meets, and the free space (:mod:`handlegrasp.superquadric.free_space`) which rays meet
none; both measure "near a ray" in the view's own median angular spacing, computed here once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["SightLines"]


@dataclass(frozen=True, eq=False)
class SightLines:
    """The lines of sight from ``camera`` (3,) to the observed points.

    Attributes
    ----------
    rays : (V, 3) float
        Observed point minus camera.
    distances : (V,) float
        Their lengths.
    directions : (V, 3) float
        Unit directions.
    tree : scipy.spatial.cKDTree
        Over ``directions``.
    spacing : float
        The median angle (radians, as a chord) from a direction to its nearest neighbour.
    """

    rays: np.ndarray
    distances: np.ndarray
    directions: np.ndarray
    tree: Any
    spacing: float

    @classmethod
    def of(cls, seen: np.ndarray, camera: np.ndarray) -> SightLines:
        """The lines of sight from ``camera`` (3,) to the observed points ``seen`` (V, 3)."""
        from scipy.spatial import cKDTree

        rays = np.asarray(seen, dtype=float) - np.asarray(camera, dtype=float)
        distances = np.linalg.norm(rays, axis=1)
        directions = rays / distances[:, None]
        tree = cKDTree(directions)
        spacing = float(np.median(tree.query(directions, k=2)[0][:, 1]))
        return cls(rays, distances, directions, tree, spacing)
