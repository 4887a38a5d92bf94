"""Where contacts can go on a part: area-weighted samples, spread seeds, fingertip reach.

Normals are the faces' outward normals (docs/ARCHITECTURE.md, "Units and frames");
``load_mesh`` orients the faces of a closed mesh outward. :class:`ReachFilter` says whether a
fingertip ball of a given radius can touch the surface at a point and come in along the
normal.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.forceclosure.cones import cross
from handlegrasp.sampling import sample_triangles

from .config import SynthesisConfig

if TYPE_CHECKING:
    import trimesh
    from scipy.spatial import cKDTree

__all__ = ["sample_contacts", "spread_seeds", "ReachFilter"]


def sample_contacts(triangles: np.ndarray, normals: np.ndarray, count: int,
                    rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points spread uniformly by area over triangles, with their faces' normals.

    Parameters
    ----------
    triangles : (m, 3, 3) float
    normals : (m, 3) float
        Unit outward normals of the triangles.
    count : int
    rng : np.random.Generator

    Returns
    -------
    points : (count, 3) float
    normals : (count, 3) float
    rows : (count,) int
        Index of each sample's triangle.
    """
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    area = 0.5 * np.linalg.norm(cross(b - a, c - a), axis=1)
    # the areas as this module always computed them (its cross), so the draws stay the same
    pts, rows = sample_triangles(triangles, count, rng, areas=area)
    return pts, normals[rows], rows


def spread_seeds(points: np.ndarray, normals: np.ndarray, count: int, spacing: float,
                 rng: np.random.Generator, *, first: int | None = None,
                 within: np.ndarray | None = None, quota: int = 0) -> np.ndarray | None:
    """Indices of ``count`` well-spread contacts among candidates: an antipodal pair, then
    farthest-point additions.

    The first contact is random; the second maximises the antipodal score
    ``min(-u . n_1, u . n_2)`` (``u`` the unit vector from the first to the second point: both
    contact forces push along the line between them), drawn among the best eighth for variety;
    each further contact is the candidate farthest from those chosen. Every chosen contact is at
    least ``spacing`` from the others. With ``within``, exactly ``quota`` of the chosen
    contacts are among the candidates it marks and the others outside it: each step chooses
    only among the candidates of a side that still has room.

    Parameters
    ----------
    points : (k, 3) float
    normals : (k, 3) float, unit outward
    count : int, >= 2
    spacing : float
        Least distance between chosen contacts.
    rng : np.random.Generator
    first : int or None
        The first contact (of a side with room); None draws it.
    within : (k,) bool or None
        The candidates ``quota`` counts (a handle's); None: no quota.
    quota : int
        With ``within``: how many chosen contacts lie there, in ``[0, count]``.

    Returns
    -------
    (count,) int or None
        None when the candidates cannot hold ``count`` contacts that far apart (on each side as
        many as the quota asks).
    """
    k = len(points)
    if k < count:
        return None
    room = None if within is None else np.array([count - quota, quota])  # outside, inside
    side = None if within is None else np.asarray(within, dtype=bool).astype(int)

    def allowed() -> np.ndarray:
        """(k,) bool: the candidates on a side that still has room."""
        return np.ones(k, dtype=bool) if room is None else room[side] > 0

    def take(i: int) -> None:
        if room is not None:
            room[side[i]] -= 1

    if first is None:
        pool = np.flatnonzero(allowed())
        if pool.size == 0:
            return None
        first = int(pool[rng.integers(pool.size)])
    elif not allowed()[first]:
        return None
    take(first)
    d = points - points[first]
    dist = np.linalg.norm(d, axis=1)
    u = d / np.maximum(dist, 1e-300)[:, None]
    score = np.minimum(-(u @ normals[first]), np.einsum("ij,ij->i", u, normals))
    score[(dist < spacing) | ~allowed()] = -np.inf
    if not np.isfinite(score).any():
        return None
    top = np.argsort(-score)[: max(1, int(np.count_nonzero(np.isfinite(score))) // 8)]
    chosen = [first, int(top[rng.integers(len(top))])]
    take(chosen[1])
    near = np.minimum(dist, np.linalg.norm(points - points[chosen[1]], axis=1))
    while len(chosen) < count:
        nxt = int(np.argmax(np.where(allowed(), near, -np.inf)))
        if not allowed()[nxt] or near[nxt] < spacing:
            return None
        chosen.append(nxt)
        take(nxt)
        near = np.minimum(near, np.linalg.norm(points - points[nxt], axis=1))
    return np.asarray(chosen, dtype=int)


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
