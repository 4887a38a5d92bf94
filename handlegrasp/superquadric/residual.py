"""Fitting residuals of a batch of superquadrics and their analytic Jacobian.

The fit works on a batch of ``S`` candidate superquadrics at once (the multi-start), each in
the *fit parameterisation*: ``shape = (a1, a2, a3, e1, e2, kx, ky, u, v)`` with the bending
vector ``(u, v) = k*(cos alpha, sin alpha)`` (smooth through k = 0), a rotation matrix and a
translation. The Jacobian's 15 columns are the 9 shape parameters, then a small rotation
``omega`` and a small translation ``delta`` in the part's local frame (the update is
``R <- R @ expm([omega]x)``, ``t <- t + R @ delta``), so no Euler angle ever reaches gimbal lock.

Residuals (``cost``):

* ``"radial"``: ``|x| * (1 - F**(-e1/2))``, the distance from the canonical point to the
  surface along the ray through the centre (Jaklič, Leonardis & Solina 2000, §2.4; Gross &
  Boult 1988). In units of length, roughly Euclidean where the ray meets the surface
  square on; many times the distance where it meets it at a grazing angle (the faces of a
  thin part).
* ``"normal"``: the radial residual times the cosine between the ray and the surface normal
  there, ``1/(|x| |grad((e1/2) ln F)|)`` (F is homogeneous, so the normal is the same along
  the ray): the first-order distance to the surface, in the canonical frame. The cosine is
  held fixed in the Jacobian (a weight, refreshed at every step of the fit).
* ``"solina"``: ``sqrt(a1*a2*a3) * (F**e1 - 1)``, the paper's cost (Solina & Bajcsy 1990).

``F`` is evaluated in the log domain, so points far out (outliers) never overflow.
"""

from __future__ import annotations

import numpy as np

from handlegrasp.tolerances import DIVISION_FLOOR, STRAIGHT_CURVATURE

__all__ = ["COSTS", "N_JAC", "residuals"]

COSTS = ("radial", "solina", "normal")
N_JAC = 15
_TINY = 1e-12  # relative floor on |x|/a, |y|/a, |z|/a before taking logs
_K_EPS = STRAIGHT_CURVATURE  # |k| below this is straight in atan2(k Z, w)/k
_SERIES_T2 = 1e-3  # below this (k Z/w)**2 the d z/d(u, v) term uses its Taylor series


def _log_add(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``log(exp(a) + exp(b))`` and the weight ``exp(a)/(exp(a) + exp(b))``, stably.

    Written out because ``np.logaddexp`` is ~20x slower than these few ufuncs.
    """
    d = a - b
    lse = np.maximum(a, b) + np.log1p(np.exp(-np.abs(d)))
    return lse, 0.5 + 0.5 * np.tanh(0.5 * d)


def residuals(
    shape: np.ndarray,
    rot: np.ndarray,
    trans: np.ndarray,
    points: np.ndarray,
    *,
    cost: str = "radial",
    jacobian: bool = True,
    normal: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Residual of every point for every candidate, and optionally the Jacobian.

    Parameters
    ----------
    shape : (S, 9) float
        ``a1, a2, a3, e1, e2, kx, ky, u, v`` per candidate.
    rot : (S, 3, 3) float
    trans : (S, 3) float
    points : (n, 3) float
    cost : ``"radial"``, ``"normal"`` or ``"solina"``
    normal : (S,) bool or None -- with ``cost="radial"``, the candidates whose residual is
        the ``"normal"`` one (one batch of both kinds)

    Returns
    -------
    r : (S, n) float
    jac : (S, 15, n) float or None
        Transposed Jacobian (parameters first, for contiguous rows): the 9 shape parameters,
        then the local rotation omega (3) and the local translation delta (3).
    """
    s_count, n = len(shape), len(points)
    # local coordinates as contiguous (S, 3, n) rows: q = R^T (p - t)
    rt = rot.transpose(0, 2, 1)
    q = np.matmul(rt, points.T[None]) - np.matmul(rt, trans[:, :, None])
    big_z = q[:, 2]
    a = shape[:, 0:3, None]
    a3, e1, e2 = shape[:, 2:3], shape[:, 3:4], shape[:, 4:5]
    kxy, uv = shape[:, 5:7, None], shape[:, 7:9, None]

    # ---- unbend (closed form, see deform.py)
    k2 = np.sum(shape[:, 7:9] ** 2, axis=1, keepdims=True)
    kk = np.sqrt(k2)
    w = 1.0 - np.einsum("skn,skn->sn", uv, q[:, :2])
    z2 = big_z * big_z
    h = np.sqrt(k2 * z2 + w * w)
    if np.all(kk >= _K_EPS):
        zt = np.arctan2(kk * big_z, w) / kk
    else:
        straight = kk < _K_EPS
        zt = np.where(straight, big_z / w, np.arctan2(kk * big_z, w) / np.where(straight, 1.0, kk))
    hw = np.maximum(h + w, DIVISION_FLOOR)
    e_lift = z2 / hw

    # ---- untaper; p3 = canonical (x, y, z)
    f = np.maximum(kxy * (zt / a3)[:, None] + 1.0, 1e-9)
    p3 = np.empty((s_count, 3, n))
    np.divide(q[:, :2] - uv * e_lift[:, None], f, out=p3[:, :2])
    p3[:, 2] = zt

    # ---- inside-outside function in the log domain (no overflow far out)
    ratio = np.maximum(np.abs(p3) / a, _TINY)
    logs = np.log(ratio)
    lxy = (2.0 / e2)[:, :, None] * logs[:, :2]
    la, wx = _log_add(lxy[:, 0], lxy[:, 1])  # ln A, Ax/A
    wy = 1.0 - wx
    lb = (e2 / e1) * la
    lc = (2.0 / e1) * logs[:, 2]
    lf, wb = _log_add(lb, lc)  # ln F, B/F
    wc = 1.0 - wb

    rho = np.sqrt(np.einsum("skn,skn->sn", p3, p3))
    # (e1/2) * d lnF / d(x, y, z): its dot product with p3 is 1 (F is homogeneous), so
    # 1/(rho*|hxyz|) is the cosine between the ray and the surface normal
    num = np.empty((s_count, 3, n))
    np.multiply(wb, wx, out=num[:, 0])
    np.multiply(wb, wy, out=num[:, 1])
    num[:, 2] = wc
    hxyz = num / np.copysign(ratio * a, p3)
    cosine = None
    if cost == "normal" or (cost == "radial" and normal is not None and np.any(normal)):
        hn = np.sqrt(np.einsum("skn,skn->sn", hxyz, hxyz))
        cosine = np.clip(1.0 / np.maximum(rho * hn, DIVISION_FLOOR), 0.0, 1.0)
        if cost == "radial":
            cosine[~np.asarray(normal, dtype=bool)] = 1.0
    if cost in ("radial", "normal"):
        g = np.exp(-0.5 * e1 * lf)  # F**(-e1/2)
        r = rho * (1.0 - g)
    elif cost == "solina":
        scale = np.sqrt(np.prod(shape[:, 0:3], axis=1, keepdims=True))
        hf = np.exp(e1 * lf)  # F**e1
        r = scale * (hf - 1.0)
    else:
        raise ValueError(f"cost must be one of {COSTS}, got {cost!r}")
    if not jacobian:
        return (r if cosine is None else r * cosine), None

    ha = num / -a
    dl_e1 = -(wb * lb + wc * lc) / e1
    dl_e2 = (wb / e1) * (la - wx * lxy[:, 0] - wy * lxy[:, 1])

    jac = np.empty((s_count, N_JAC, n))
    if cost in ("radial", "normal"):
        c = rho * g
        grad = p3 * ((1.0 - g) / np.maximum(rho, DIVISION_FLOOR))[:, None] + c[:, None] * hxyz
        np.multiply(c[:, None], ha, out=jac[:, 0:3])
        jac[:, 3] = (0.5 * c) * (lf + e1 * dl_e1)
        jac[:, 4] = (0.5 * e1) * c * dl_e2
    else:
        c = scale * hf * 2.0  # d r / d((e1/2) lnF)
        grad = c[:, None] * hxyz
        jac[:, 0:3] = c[:, None] * ha + ((hf - 1.0) * scale * 0.5)[:, None] / a
        jac[:, 3] = scale * hf * (lf + e1 * dl_e1)
        jac[:, 4] = scale * hf * e1 * dl_e2

    # ---- back through the untaper: x = xt/fx, fx = 1 + kx*zt/a3
    txy = grad[:, :2] * p3[:, :2] / (a3[:, :, None] * f)
    g_xyt = grad[:, :2] / f
    kt = np.einsum("skn,skn->sn", kxy, txy)
    gzt = grad[:, 2] - kt
    np.multiply(txy, -zt[:, None], out=jac[:, 5:7])
    jac[:, 2] += kt * zt / a3

    # ---- back through the unbend
    h2 = np.maximum(h * h, DIVISION_FLOOR)
    h_safe = np.maximum(h, DIVISION_FLOOR)
    ge = -np.einsum("skn,skn->sn", uv, g_xyt)
    elh = e_lift / h_safe
    de_dz = 2.0 * big_z / hw - elh * k2 * big_z / hw
    de_common = -elh * z2 / hw
    zh2 = big_z / h2
    # d zt / d(u, v) = (u, v) * dd + Z * (X, Y) / h**2, dd = (w Z / h**2 - zt) / k**2
    t2 = k2 * z2 / np.maximum(w * w, DIVISION_FLOOR)
    series = (t2 < _SERIES_T2) & (w > 0)
    n_series = np.count_nonzero(series)
    if n_series:
        ratio3 = big_z * z2 / np.where(w > 0, w, 1.0) ** 3
        dd = ratio3 * (-2.0 / 3.0 + t2 * (4.0 / 5.0 - t2 * (6.0 / 7.0 - t2 * (8.0 / 9.0))))
        if n_series < series.size:
            dd = np.where(series, dd, (w * zh2 - zt) / np.where(series, 1.0, k2))
    else:
        dd = (w * zh2 - zt) / k2
    g_big = np.empty((s_count, 3, n))
    np.add(g_xyt, uv * (ge * elh + gzt * zh2)[:, None], out=g_big[:, :2])
    g_big[:, 2] = ge * de_dz + gzt * w / h2
    jac[:, 7:9] = (
        -g_xyt * e_lift[:, None]
        + (ge * de_common + gzt * dd)[:, None] * uv
        + (ge * elh + gzt * zh2)[:, None] * q[:, :2]
    )

    # ---- pose: q' = q + q x omega - delta, so d r / d omega = g_big x q
    np.subtract(
        g_big[:, [1, 2, 0]] * q[:, [2, 0, 1]],
        g_big[:, [2, 0, 1]] * q[:, [1, 2, 0]],
        out=jac[:, 9:12],
    )
    np.negative(g_big, out=jac[:, 12:15])
    if cosine is not None:  # the cosine is held fixed: a reweighting, refreshed every step
        return r * cosine, jac * cosine[:, None, :]
    return r, jac
