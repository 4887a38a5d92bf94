"""Tapering and bending along the local z axis, forward and exactly inverted (closed form).

The formulas are those of docs/ARCHITECTURE.md, "Superquadric parameters" (Solina & Bajcsy
1990; Jaklič et al. 2000):

* tapering: ``X = (kx*z/a3 + 1)*x``, ``Y = (ky*z/a3 + 1)*y``, ``Z = z``;
* bending with curvature ``k`` in the plane at angle ``alpha`` from x:
  ``r = cos(alpha - beta)*hypot(x, y)``, ``gamma = z*k``, ``R = 1/k - cos(gamma)*(1/k - r)``,
  ``X = x + cos(alpha)*(R - r)``, ``Y = y + sin(alpha)*(R - r)``, ``Z = sin(gamma)*(1/k - r)``.

Bending is evaluated through the bending vector ``(u, v) = k*(cos alpha, sin alpha)``, which
is the same map written without ``1/k``: it is smooth at ``k = 0`` (a straight part) and
valid for either sign of ``k``. With ``c2(t) = (1 - cos t)/t**2`` and ``sinc(t) = sin(t)/t``:

    X = x + u*(1 - u*x - v*y)*z**2*c2(k*z)
    Y = y + v*(1 - u*x - v*y)*z**2*c2(k*z)
    Z =       (1 - u*x - v*y)*z   *sinc(k*z)

and its inverse, with ``w = 1 - u*X - v*Y`` and ``h = hypot(k*Z, w)``:

    z = atan2(k*Z, w)/k,   x = X - u*Z**2/(h + w),   y = Y - v*Z**2/(h + w).
"""

from __future__ import annotations

import numpy as np

from handlegrasp.tolerances import DIVISION_FLOOR, STRAIGHT_CURVATURE

__all__ = ["taper", "untaper", "bend", "unbend", "TAPER_FLOOR"]

TAPER_FLOOR = 1e-9  # smallest taper factor (kx*z/a3 + 1) divided by, at a cone's apex
_K_EPS = STRAIGHT_CURVATURE  # curvature below this is straight in the inverse's atan2(k Z, w)/k


def _c2(t: np.ndarray) -> np.ndarray:
    """(1 - cos t)/t**2, smooth and even; 1/2 at t = 0."""
    return 0.5 * np.sinc(t / (2.0 * np.pi)) ** 2


def taper(points: np.ndarray, a3: float, kx: float, ky: float) -> np.ndarray:
    """Apply tapering along z to canonical points.

    Parameters
    ----------
    points : (n, 3) float
    a3 : float
        Size along z (the taper is relative to it).
    kx, ky : float
        Tapering factors, -1 <= kx, ky <= 1.

    Returns
    -------
    (n, 3) float
    """
    p = np.asarray(points, dtype=float)
    z = p[:, 2]
    out = p.copy()
    out[:, 0] = (kx * z / a3 + 1.0) * p[:, 0]
    out[:, 1] = (ky * z / a3 + 1.0) * p[:, 1]
    return out


def untaper(points: np.ndarray, a3: float, kx: float, ky: float) -> np.ndarray:
    """Invert :func:`taper`; the factor is floored at ``TAPER_FLOOR`` beyond an apex.

    Parameters
    ----------
    points : (n, 3) float

    Returns
    -------
    (n, 3) float
    """
    p = np.asarray(points, dtype=float)
    z = p[:, 2]
    out = p.copy()
    out[:, 0] = p[:, 0] / np.maximum(kx * z / a3 + 1.0, TAPER_FLOOR)
    out[:, 1] = p[:, 1] / np.maximum(ky * z / a3 + 1.0, TAPER_FLOOR)
    return out


def bend(points: np.ndarray, k: float, alpha: float) -> np.ndarray:
    """Apply bending along z with curvature ``k`` in the plane at angle ``alpha`` from x.

    Parameters
    ----------
    points : (n, 3) float
        Tapered points in the part's local frame.
    k : float
        Curvature (1/radius); 0 is straight.
    alpha : float
        Bending plane angle from the local x axis (radians).

    Returns
    -------
    (n, 3) float
    """
    p = np.asarray(points, dtype=float)
    u, v = k * np.cos(alpha), k * np.sin(alpha)
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    t = k * z
    arm = 1.0 - u * x - v * y  # k*(1/k - r)
    lift = arm * z**2 * _c2(t)
    return np.stack([x + u * lift, y + v * lift, arm * z * np.sinc(t / np.pi)], axis=1)


def unbend(points: np.ndarray, k: float, alpha: float) -> np.ndarray:
    """Invert :func:`bend` in closed form.

    Exact for every point whose bending angle ``k*z`` lies in (-pi, pi) and that lies on the
    part's side of the bending centre, which covers every valid superquadric.

    Parameters
    ----------
    points : (n, 3) float
        Bent points in the part's local frame.

    Returns
    -------
    (n, 3) float
    """
    p = np.asarray(points, dtype=float)
    u, v = k * np.cos(alpha), k * np.sin(alpha)
    kk = abs(k)
    big_x, big_y, big_z = p[:, 0], p[:, 1], p[:, 2]
    w = 1.0 - u * big_x - v * big_y
    h = np.hypot(kk * big_z, w)
    if kk > _K_EPS:
        z = np.arctan2(kk * big_z, w) / kk
    else:
        z = big_z / w
    e = big_z**2 / np.maximum(h + w, DIVISION_FLOOR)
    return np.stack([big_x - u * e, big_y - v * e, z], axis=1)
