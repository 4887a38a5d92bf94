"""Contact samples on a part: area-weighted points with their faces' normals, and spread seeds.

Normals are the faces' outward normals (docs/ARCHITECTURE.md, "Units and frames");
``load_mesh`` orients the faces of a closed mesh outward.
"""

from __future__ import annotations

import numpy as np

from handlegrasp.forceclosure.cones import cross

__all__ = ["sample_contacts", "spread_seeds"]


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
    rows = rng.choice(len(triangles), size=count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    pts = a[rows] + u[:, None] * (b[rows] - a[rows]) + v[:, None] * (c[rows] - a[rows])
    return pts, normals[rows], rows


def spread_seeds(points: np.ndarray, normals: np.ndarray, count: int, spacing: float,
                 rng: np.random.Generator, *, first: int | None = None) -> np.ndarray | None:
    """Indices of ``count`` well-spread contacts among candidates: an antipodal pair, then
    farthest-point additions.

    The first contact is random; the second maximises the antipodal score
    ``min(-u . n_1, u . n_2)`` (``u`` the unit vector from the first to the second point: both
    contact forces push along the line between them), drawn among the best eighth for variety;
    each further contact is the candidate farthest from those chosen. Every chosen contact is at
    least ``spacing`` from the others.

    Parameters
    ----------
    points : (k, 3) float
    normals : (k, 3) float, unit outward
    count : int, >= 2
    spacing : float
        Least distance between chosen contacts.
    rng : np.random.Generator
    first : int or None
        The first contact; None draws it.

    Returns
    -------
    (count,) int or None
        None when the candidates cannot hold ``count`` contacts that far apart.
    """
    k = len(points)
    if k < count:
        return None
    if first is None:
        first = int(rng.integers(k))
    d = points - points[first]
    dist = np.linalg.norm(d, axis=1)
    u = d / np.maximum(dist, 1e-300)[:, None]
    score = np.minimum(-(u @ normals[first]), np.einsum("ij,ij->i", u, normals))
    score[dist < spacing] = -np.inf
    if not np.isfinite(score).any():
        return None
    top = np.argsort(-score)[: max(1, int(np.count_nonzero(np.isfinite(score))) // 8)]
    chosen = [first, int(top[rng.integers(len(top))])]
    near = np.minimum(dist, np.linalg.norm(points - points[chosen[1]], axis=1))
    while len(chosen) < count:
        nxt = int(np.argmax(near))
        if near[nxt] < spacing:
            return None
        chosen.append(nxt)
        near = np.minimum(near, np.linalg.norm(points - points[nxt], axis=1))
    return np.asarray(chosen, dtype=int)
