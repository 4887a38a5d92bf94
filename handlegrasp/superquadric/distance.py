"""Distances between superquadric surfaces: outward normals and a two-way Chamfer distance.

A superquadric has no closed-form point-to-surface distance. Nearest-neighbour distances
between two samplings are biased by the sampling density, which hides errors smaller than
the sample spacing. So the Chamfer distance here measures each point's distance to the
*tangent plane* at its nearest sample of the other surface (point-to-plane), which removes the
density bias to second order: two samplings of the same surface come out about a hundred times
closer than with point-to-point distances (CHANGELOG.md has the measurement).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.errors import InputError

if TYPE_CHECKING:
    from handlegrasp.superquadric.model import Superquadric

__all__ = ["surface_normals", "bbox_diagonal", "chamfer_distance", "oriented_chamfer",
           "CHAMFER_SAMPLES"]

CHAMFER_SAMPLES = 20000  # points per surface for chamfer_distance
_FD_STEP = 1e-6  # central-difference step for normals, relative to the bounding-box diagonal


def bbox_diagonal(sq: Superquadric, resolution: int = 24) -> float:
    """Length of the diagonal of the axis-aligned (world) bounding box of the surface."""
    v = sq.to_mesh(resolution).vertices
    return float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))


def surface_normals(sq: Superquadric, points: np.ndarray, step: float | None = None) -> np.ndarray:
    """Outward unit normals at points on (or near) the surface: the gradient of ``log F``.

    Parameters
    ----------
    sq : Superquadric
    points : (n, 3) float, world frame
    step : central-difference step in world units (default 1e-6 of the bounding-box diagonal)

    Returns
    -------
    (n, 3) float
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"points must have shape (n, 3), got {p.shape}")
    h = _FD_STEP * bbox_diagonal(sq) if step is None else float(step)
    grad = np.empty_like(p)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        for axis in range(3):
            d = np.zeros(3)
            d[axis] = h
            grad[:, axis] = np.log(sq.inside_outside(p + d)) - np.log(sq.inside_outside(p - d))
    norm = np.linalg.norm(grad, axis=1, keepdims=True)
    return grad / np.where(norm > 0, norm, 1.0)


def chamfer_distance(
    a: Superquadric,
    b: Superquadric,
    *,
    n: int = CHAMFER_SAMPLES,
    rng: np.random.Generator | int | None = None,
) -> float:
    """Two-way Chamfer distance between the surfaces, point-to-plane (module docstring).

    The mean, over ``n`` area-uniform samples of each surface, of the distance to the tangent
    plane at the nearest sample of the other; the two means are averaged.

    Returns
    -------
    float, in world units (divide by :func:`bbox_diagonal` for a relative error)
    """
    gen = np.random.default_rng(rng)
    pa, pb = a.sample_surface(n, gen), b.sample_surface(n, gen)
    return oriented_chamfer(pa, surface_normals(a, pa), pb, surface_normals(b, pb))


def oriented_chamfer(pa: np.ndarray, na: np.ndarray, pb: np.ndarray, nb: np.ndarray) -> float:
    """Two-way point-to-plane Chamfer distance between two sets of oriented points.

    ``(mean |(a - b) . n_b| + mean |(b - a) . n_a|) / 2``, each point paired with its nearest
    point of the other set.

    Parameters
    ----------
    pa, na : (m, 3) float
        Points and unit normals of one surface.
    pb, nb : (k, 3) float
        Points and unit normals of the other.
    """
    from scipy.spatial import cKDTree

    _, ib = cKDTree(pb).query(pa)
    _, ia = cKDTree(pa).query(pb)
    da = np.abs(np.einsum("ij,ij->i", pa - pb[ib], nb[ib]))
    db = np.abs(np.einsum("ij,ij->i", pb - pa[ia], na[ia]))
    return 0.5 * (float(da.mean()) + float(db.mean()))
