"""Area-weighted sampling of triangles: the one rule every stage draws surface points by.

A face is picked with probability proportional to its area, then a point uniformly inside it
(two uniforms folded into the triangle). The draws from ``rng`` are always, in this order, the
``count`` face picks, then ``count`` uniforms ``u``, then ``count`` uniforms ``v``, so a caller
that switched to this function draws exactly what it drew before.
"""

from __future__ import annotations

import numpy as np

from handlegrasp.errors import InputError

__all__ = ["triangle_areas", "sample_triangles"]


def triangle_areas(triangles: np.ndarray) -> np.ndarray:
    """(m,) float: the areas of (m, 3, 3) triangles, ``|(b - a) x (c - a)| / 2``."""
    tri = np.asarray(triangles, dtype=float)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def sample_triangles(triangles: np.ndarray, count: int, rng: np.random.Generator,
                     areas: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Points spread uniformly by area over triangles.

    Parameters
    ----------
    triangles : (m, 3, 3) float
    count : int
    rng : np.random.Generator
    areas : (m,) float or None
        The triangles' areas when the caller has them (``mesh.area_faces``); None: computed
        by :func:`triangle_areas`.

    Returns
    -------
    points : (count, 3) float
    rows : (count,) int
        Index of each point's triangle.

    Raises
    ------
    InputError
        The triangles have no area (callers that need their own error check first).
    """
    tri = np.asarray(triangles, dtype=float)
    area = triangle_areas(tri) if areas is None else np.asarray(areas, dtype=float)
    total = area.sum()
    if not (np.isfinite(total) and total > 0):
        raise InputError(f"the {len(tri)} triangles have no area to sample points on")
    rows = rng.choice(len(tri), size=count, p=area / total)
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    a, b, c = tri[rows, 0], tri[rows, 1], tri[rows, 2]
    return a + u[:, None] * (b - a) + v[:, None] * (c - a), rows
