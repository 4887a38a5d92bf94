"""Principal axes of a point cloud: of the points themselves and of their estimated normals.

The fit's starts put the superquadric's local z along each of these axes (:mod:`fit`).
"""

from __future__ import annotations

import numpy as np

from handlegrasp.errors import FitError
from handlegrasp.tolerances import DIVISION_FLOOR

__all__ = ["principal_axes", "normal_axes", "smallest_eigenvectors", "NORMAL_POINTS", "NORMAL_K"]

FLAT_RATIO = 1e-6  # smallest/largest principal std below this: coplanar (or collinear) points
NORMAL_POINTS = 250  # points whose normals are estimated (the first ones of a random subsample)
NORMAL_K = 8  # neighbours per normal (local PCA)


def principal_axes(p: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """Centroid (3,), RMS radius and axes (3, 3; columns by decreasing variance) of (n, 3) points.

    Axis signs follow the third moment, so the axes move with the points. Raises FitError for
    points that are all equal, collinear or coplanar.
    """
    c = p.mean(axis=0)
    d = p - c
    cov = d.T @ d / len(p)
    evals, evecs = np.linalg.eigh(cov)
    evals, evecs = evals[::-1], evecs[:, ::-1]
    skew = np.sum((d @ evecs) ** 3, axis=0)
    evecs = evecs * np.where(skew < 0.0, -1.0, 1.0)  # covariant signs: the fit moves along
    std = np.sqrt(np.maximum(evals, 0.0))
    if std[0] <= 0.0:
        raise FitError("points are all the same point: nothing to fit")
    if std[1] < FLAT_RATIO * std[0]:
        raise FitError("points are collinear: a superquadric needs a 3-D spread of points")
    if std[2] < FLAT_RATIO * std[0]:
        raise FitError("points are coplanar: a superquadric needs a 3-D spread of points")
    return c, float(np.sqrt(np.sum(evals))), evecs


def smallest_eigenvectors(c: np.ndarray) -> np.ndarray:
    """Unit eigenvectors of the smallest eigenvalue of (m, 3, 3) symmetric matrices.

    Closed form (trigonometric eigenvalue, then the largest cross product of two rows of
    ``C - lambda I``): ~30 vectorised operations instead of m small eigen-decompositions.
    Zero vectors where the smallest eigenvalue is not simple (e.g. an isotropic matrix).
    """
    q = np.trace(c, axis1=1, axis2=2) / 3.0
    b = c - q[:, None, None] * np.eye(3)
    p = np.sqrt(np.maximum(np.einsum("mij,mij->m", b, b) / 6.0, DIVISION_FLOOR))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        r = np.nan_to_num(np.linalg.det(b) / (2.0 * p**3))  # isotropic (p ~ 0): any vector
    lam = q + 2.0 * p * np.cos(np.arccos(np.clip(r, -1.0, 1.0)) / 3.0 + 2.0 * np.pi / 3.0)
    m = c - lam[:, None, None] * np.eye(3)
    cand = np.stack(
        [np.cross(m[:, 0], m[:, 1]), np.cross(m[:, 0], m[:, 2]), np.cross(m[:, 1], m[:, 2])], 1
    )
    norms = np.linalg.norm(cand, axis=2)
    best = np.argmax(norms, axis=1)
    rows = np.arange(len(c))
    top = norms[rows, best]
    # else isotropic: 0
    ok = top > 1e-12 * np.maximum(np.einsum("mij,mij->m", c, c), DIVISION_FLOOR)
    return np.nan_to_num(cand[rows, best] / np.where(ok, top, 1.0)[:, None]) * ok[:, None]


def normal_axes(p: np.ndarray, n: int = NORMAL_POINTS, k: int = NORMAL_K) -> np.ndarray:
    """(3, 3) principal axes (columns) of the estimated normals of the first ``n`` points.

    Each normal is the least-variance direction of the point's ``k`` nearest neighbours.

    Unlike the moments of the points, the spread of the normals does not move when one side
    of the part is unseen, so these axes are a second set of starts.
    """
    from scipy.spatial import cKDTree

    p = p[:n]
    _, nb = cKDTree(p).query(p, k=min(k, len(p)))
    local = p[nb]
    local = local - local.mean(axis=1, keepdims=True)
    normals = smallest_eigenvectors(np.matmul(local.transpose(0, 2, 1), local))
    _, evecs = np.linalg.eigh(normals.T @ normals)
    skew = np.sum(((p - p.mean(axis=0)) @ evecs) ** 3, axis=0)
    return evecs[:, ::-1] * np.where(skew[::-1] < 0.0, -1.0, 1.0)
