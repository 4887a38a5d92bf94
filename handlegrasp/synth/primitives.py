"""Building blocks for synthetic objects: superquadric parameter vectors placed by geometry.

Every function returns the 15 numbers of docs/ARCHITECTURE.md, "Superquadric parameters"
(``a1, a2, a3, e1, e2, kx, ky, k, alpha, phi, theta, psi, px, py, pz``), so objects are
described by what a designer thinks in (a straight part from here to there, a curved handle with
this apex) while staying exact superquadrics.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from handlegrasp.errors import InputError
from handlegrasp.superquadric.rotation import euler_zyz_to_matrix, matrix_to_euler_zyz
from handlegrasp.tolerances import STRAIGHT_CURVATURE

__all__ = [
    "N_PARAMS",
    "params",
    "segment",
    "bent_handle",
    "axis_point",
    "frame_rotation",
    "transform_params",
]

N_PARAMS = 15


def params(
    size: Sequence[float],
    shape: Sequence[float] = (1.0, 1.0),
    *,
    taper: Sequence[float] = (0.0, 0.0),
    bend: Sequence[float] = (0.0, 0.0),
    rotation: np.ndarray | None = None,
    position: Sequence[float] = (0.0, 0.0, 0.0),
) -> np.ndarray:
    """Assemble a (15,) parameter vector.

    Parameters
    ----------
    size : (3,) float
        Semi-axes ``a1, a2, a3`` (``a3`` along the local z axis, the axis of tapering and bending).
    shape : (2,) float
        Exponents ``e1, e2``.
    taper : (2,) float
        ``kx, ky``.
    bend : (2,) float
        Curvature ``k`` (1/radius) and bending-plane angle ``alpha``.
    rotation : (3, 3) float, optional
        Local-to-world rotation (columns = local axes in the world); identity by default.
    position : (3,) float
        World position of the local origin.
    """
    rot = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    phi, theta, psi = matrix_to_euler_zyz(rot)
    out = np.array([*size, *shape, *taper, *bend, phi, theta, psi, *position], dtype=float)
    if out.shape != (N_PARAMS,) or not np.isfinite(out).all():
        raise InputError(f"superquadric parameters must be {N_PARAMS} finite numbers, got {out}")
    return out


def frame_rotation(z_dir: Sequence[float], x_hint: Sequence[float]) -> np.ndarray:
    """Rotation whose local z is ``z_dir`` and local x is ``x_hint`` made orthogonal to it.

    Returns
    -------
    (3, 3) float
        Columns: local x, y, z in world coordinates.
    """
    z = np.asarray(z_dir, dtype=float)
    z = z / np.linalg.norm(z)
    x = np.asarray(x_hint, dtype=float)
    x = x - z * (x @ z)
    if np.linalg.norm(x) < 1e-9:
        raise InputError("x_hint must not be parallel to z_dir")
    x = x / np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def segment(
    start: Sequence[float],
    end: Sequence[float],
    cross: Sequence[float],
    shape: Sequence[float] = (0.1, 1.0),
    *,
    x_hint: Sequence[float] = (1.0, 0.0, 0.0),
    taper: Sequence[float] = (0.0, 0.0),
) -> np.ndarray:
    """A straight part whose axis runs from ``start`` to ``end`` (tapering grows toward ``end``).

    ``cross`` are the semi-axes ``(a1, a2)`` of the cross-section, ``a1`` along ``x_hint``.
    A taper ``kx = -0.5`` halves the x size at ``end`` and makes it 1.5 times at ``start``.
    """
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    axis = end - start
    half = float(np.linalg.norm(axis)) / 2.0
    if half <= 0:
        raise InputError("a segment needs distinct start and end points")
    hint = np.asarray(x_hint, dtype=float)
    if abs(hint @ axis) > 0.99 * np.linalg.norm(hint) * 2 * half:
        hint = np.eye(3)[int(np.argmin(np.abs(axis)))]  # the world axis most across the segment
    rot = frame_rotation(axis, hint)
    return params(
        (cross[0], cross[1], half), shape, taper=taper, rotation=rot, position=(start + end) / 2
    )


def bent_handle(
    apex: Sequence[float],
    out: Sequence[float],
    tangent: Sequence[float],
    radius: float,
    half_angle: float,
    cross: Sequence[float],
    shape: Sequence[float] = (0.1, 1.0),
) -> np.ndarray:
    """A curved part (a bent superquadric) whose axis is a circular arc.

    The arc has its outermost point at ``apex``, runs along ``tangent`` there and curls back
    toward ``-out`` with the given ``radius``, spanning ``half_angle`` on each side of the apex.
    Its two ends are at ``apex - out * radius * (1 - cos h) +- tangent * radius * sin h``.
    ``cross`` = ``(a1, a2)``: ``a1`` in the plane of the arc, ``a2`` across it.
    """
    out_v = np.asarray(out, dtype=float)
    rot = frame_rotation(tangent, -out_v)  # local z = tangent, local x = -out (alpha = 0)
    return params(
        (cross[0], cross[1], radius * half_angle),
        shape,
        bend=(1.0 / radius, 0.0),
        rotation=rot,
        position=apex,
    )


def axis_point(p: np.ndarray, t: float) -> np.ndarray:
    """World position of the part's deformed axis at local ``z = t * a3`` (t in [-1, 1]).

    Returns
    -------
    (3,) float
    """
    p = np.asarray(p, dtype=float)
    a3, k, alpha = p[2], p[7], p[8]
    z = t * a3
    if abs(k) < STRAIGHT_CURVATURE:
        local = np.array([0.0, 0.0, z])
    else:
        g = z * k
        r = (1.0 - np.cos(g)) / k
        local = np.array([np.cos(alpha) * r, np.sin(alpha) * r, np.sin(g) / k])
    return euler_zyz_to_matrix(*p[9:12]) @ local + p[12:15]


def transform_params(
    p: np.ndarray, rotation: np.ndarray, translation: Sequence[float], scale: float = 1.0
) -> np.ndarray:
    """Parameters of the part after ``x -> scale * rotation @ x + translation``.

    Returns
    -------
    (15,) float
    """
    if not scale > 0:
        raise InputError(f"scale must be positive, got {scale}")
    p = np.asarray(p, dtype=float).copy()
    rot = np.asarray(rotation, dtype=float)
    p[0:3] *= scale
    p[7] /= scale
    p[9:12] = matrix_to_euler_zyz(rot @ euler_zyz_to_matrix(*p[9:12]))
    p[12:15] = scale * rot @ p[12:15] + np.asarray(translation, dtype=float)
    return p
