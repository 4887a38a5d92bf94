"""The part code (paper III.D): 8 numbers per superquadric part, relative to the whole object.

``code = (e1, e2, a1/s, a2/s, a3/s, kx, ky, bend)`` with ``s`` the largest size parameter among
ALL the parts of the object (so part sizes stay comparable to each other: the paper's
pocket-watch example) and ``bend = |k| * a3``, the bend half-angle in radians (dimensionless).

The 15 parameters of a superquadric are not unique: several parameter vectors describe the same
surface. The code is made canonical by picking one representative of each such family:

1. **z stays the deformation axis.** Tapering and bending act along z, and ``e1`` is the
   profile exponent along z, so in general z cannot be exchanged with x or y. Only when the
   part is undeformed (``|kx|, |ky|, |k| a3 <= DEFORM_TOL``) and its exponents are equal
   (``|e1 - e2| <= EXPONENT_TOL``) is the surface symmetric under every permutation of the
   axes; then the sizes are sorted so that ``a3`` is the largest and ``a1 >= a2``.
2. **a1 >= a2.** A quarter turn about z maps ``(x, y) -> (-y, x)``: it swaps a1 and a2 and,
   with them, kx and ky (the bending plane turns by 90 degrees, which the code drops), and
   keeps e1, e2 and the surface. So if ``a2 > a1`` both pairs are swapped.
3. **kx + ky >= 0.** A half turn about x maps ``(y, z) -> (-y, -z)``: it negates both kx and
   ky together (and mirrors the bending plane, which the code drops) and keeps the surface.
   So if ``kx + ky < 0`` (or it is 0 and ``kx < 0``) both are negated. If ``a1 == a2``
   exactly, rule 2 leaves kx, ky in either order; then ``kx >= ky``.
4. **bend >= 0.** ``(k, alpha)`` and ``(-k, alpha + pi)`` are the same bend; ``|k| a3`` is used.

Pose (rotation, translation) is dropped, sizes are divided by ``s`` and the curvature enters
only through ``|k| a3``, so the code is invariant to translation, rotation and uniform scale.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from handlegrasp.errors import InputError

__all__ = ["CODE_NAMES", "CODE_SIZE", "DEFORM_TOL", "EXPONENT_TOL", "part_code", "part_codes"]

CODE_NAMES = ("e1", "e2", "a1/s", "a2/s", "a3/s", "kx", "ky", "bend")
CODE_SIZE = len(CODE_NAMES)
DEFORM_TOL = 0.02  # |kx|, |ky| and |k|*a3 below this count as undeformed (axes may permute)
EXPONENT_TOL = 0.05  # |e1 - e2| below this counts as equal exponents (axes may permute)


def part_code(superquadric: object, scale: float) -> np.ndarray:
    """Canonical 8-number code of one part, sizes divided by ``scale``.

    Parameters
    ----------
    superquadric : Superquadric
    scale : float
        The object's size reference ``s`` (> 0), usually the largest size of all its parts.

    Returns
    -------
    (8,) float
        ``(e1, e2, a1/s, a2/s, a3/s, kx, ky, |k| a3)`` in canonical order (module docstring).
    """
    p = _params(superquadric)
    if not np.isfinite(scale) or scale <= 0:
        raise InputError(f"scale must be finite and > 0, got {scale!r}")
    a = p[0:3].copy()
    e1, e2, kx, ky, k = p[3], p[4], p[5], p[6], p[7]
    bend = abs(k) * a[2]
    undeformed = max(abs(kx), abs(ky), bend) <= DEFORM_TOL
    if undeformed and abs(e1 - e2) <= EXPONENT_TOL:
        # every axis permutation keeps the surface: long axis to z, then a1 >= a2
        a = np.sort(a)[[1, 0, 2]]
    elif a[1] > a[0]:
        a[[0, 1]] = a[[1, 0]]
        kx, ky = ky, kx
    if kx + ky < 0.0 or (kx + ky == 0.0 and kx < 0.0):
        kx, ky = -kx, -ky
    if a[0] == a[1] and kx < ky:  # round or square section: the quarter turn is free
        kx, ky = ky, kx
    return np.array([e1, e2, *(a / scale), kx, ky, bend], dtype=float)


def part_codes(superquadrics: Sequence[object]) -> np.ndarray:
    """Codes of all the parts of one object (paper III.D).

    Parameters
    ----------
    superquadrics : sequence of Superquadric, length S
        The parts of ONE object; sizes are made relative to the largest size among them.

    Returns
    -------
    (S, 8) float
        One row per part, ``(e1, e2, a1/s, a2/s, a3/s, kx, ky, bend)``; ``(0, 8)`` if S = 0.
        Invariant to translating, rotating or uniformly scaling the whole object.

    Raises
    ------
    InputError
        An element is not a superquadric (no 15 finite ``params``).
    """
    parts = list(superquadrics)
    if not parts:
        return np.zeros((0, CODE_SIZE))
    params = [_params(sq) for sq in parts]
    scale = float(max(np.max(p[0:3]) for p in params))
    return np.stack([part_code(sq, scale) for sq in parts])


def _params(superquadric: object) -> np.ndarray:
    raw = getattr(superquadric, "params", None)
    if raw is None:
        raise InputError(
            f"part codes need Superquadric values (with .params), got {type(superquadric).__name__}"
        )
    p = np.asarray(raw, dtype=float)
    if p.shape != (15,) or not np.all(np.isfinite(p)) or np.min(p[0:3]) <= 0:
        raise InputError(
            f"superquadric params must be 15 finite numbers with sizes > 0, got shape {p.shape}"
        )
    return p
