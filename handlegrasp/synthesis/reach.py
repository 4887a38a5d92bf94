"""Fingertip reach: whether a fingertip ball of a given radius can touch the surface at a point."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .config import SynthesisConfig
from .sampling import sample_contacts

if TYPE_CHECKING:
    import trimesh
    from scipy.spatial import cKDTree

__all__ = ["ReachFilter"]


class ReachFilter:
    """Whether a fingertip ball of a given radius can touch the surface at a point.

    A ball of radius ``r`` touching at ``p`` with outward normal ``n`` has its centre at
    ``p + r n``; it fits when no other part of the surface is closer to that centre than
    ``(1 - reach_slack) r``, and so does a ball moved out along ``n`` by each of ``approach``
    (times ``r``: the way the fingertip comes in; both from the :class:`SynthesisConfig`). The
    surface is represented by the mesh's vertices, face centroids and ``density``
    area-weighted samples of the *whole* mesh (other parts can block a crease too), so creases
    narrower than the fingertip are rejected up to the sample spacing.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    radius : float
        Fingertip radius, > 0, in the mesh's units.
    rng : np.random.Generator
    density : int or None
        Extra surface samples; None: ``config.reach_density``.
    config : SynthesisConfig or None
        ``reach_slack``, ``approach`` and ``reach_density``; None: the defaults.
    """

    def __init__(self, mesh: trimesh.Trimesh, radius: float, rng: np.random.Generator,
                 density: int | None = None, *, config: SynthesisConfig | None = None) -> None:
        from scipy.spatial import cKDTree

        config = config if config is not None else SynthesisConfig()
        density = config.reach_density if density is None else density
        tri = np.asarray(mesh.triangles, dtype=float)
        fn = np.asarray(mesh.face_normals, dtype=float)
        extra, _, _ = sample_contacts(tri, fn, density, rng)
        cloud = np.vstack([np.asarray(mesh.vertices, dtype=float), tri.mean(axis=1), extra])
        self.radius = float(radius)
        self.tree: cKDTree = cKDTree(cloud)
        self.mesh = mesh
        self.slack = config.reach_slack
        self.approach = config.approach

    def __call__(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """(k,) bool: which contacts (``(k, 3)`` points, unit normals) a fingertip reaches."""
        if len(points) == 0:
            return np.zeros(0, dtype=bool)
        ok = np.ones(len(points), dtype=bool)
        for out in self.approach:
            centres = points + (1.0 + out) * self.radius * normals
            dist, _ = self.tree.query(centres, k=1)
            ok &= dist >= (1.0 - self.slack) * self.radius
        return ok

    def exact(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """(k,) bool: the same test against every triangle instead of the samples, for the few
        contacts of a chosen grasp, and each ball's centre must lie outside the surface (a
        scanned can's inner lid faces point into the solid, and samples cannot tell)."""
        from handlegrasp.geometry import signed_distance

        centres = np.concatenate([points + (1.0 + out) * self.radius * normals
                                  for out in self.approach])
        ok = signed_distance(self.mesh, centres) >= (1.0 - self.slack) * self.radius
        return ok.reshape(len(self.approach), len(points)).all(axis=0)
