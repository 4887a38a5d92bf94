"""A batched, bounded Levenberg-Marquardt over many superquadric candidates at once.

Every candidate of the multi-start is iterated in the same numpy calls: residuals (S, n),
Jacobians (S, 15, n), normal equations (S, 15, 15) solved together. Bounds are kept by
projecting each step (sizes, exponents, tapering into their boxes; the bending vector scaled
back inside the no-fold-over limit), the rotation is updated on the manifold
(``R <- R @ expm(omega)``). A robust soft-L1 loss is applied by iteratively reweighting
(the weights are refreshed at every accepted step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from handlegrasp.superquadric.model import E_MAX, E_MIN, MAX_BEND_ANGLE, TAPER_MAX
from handlegrasp.superquadric.residual import residuals
from handlegrasp.superquadric.rotation import rotvec_to_matrix
from handlegrasp.tolerances import DIVISION_FLOOR

__all__ = ["Candidates", "levenberg_marquardt", "project"]

BEND_MARGIN = 0.95  # fitted |k| stays below this fraction of the no-fold-over limit
_LAMBDA_UP, _LAMBDA_DOWN = 4.0, 3.0
_LAMBDA_MAX = 1e8  # a candidate whose damping reaches this is stuck and stops
ATOL = 1e-14  # cost per point (residual ~1e-7 of the points' RMS radius): an exact fit
_DIAG_FLOOR = 1e-9  # relative floor on the Marquardt scaling diag(J^T J)


@dataclass
class Candidates:
    """A batch of superquadrics in the fit parameterisation (mutable work arrays).

    shape : (S, 9) float -- a1, a2, a3, e1, e2, kx, ky, u, v
    rot : (S, 3, 3) float
    trans : (S, 3) float
    """

    shape: np.ndarray
    rot: np.ndarray
    trans: np.ndarray

    def take(self, idx: np.ndarray) -> Candidates:
        return Candidates(self.shape[idx].copy(), self.rot[idx].copy(), self.trans[idx].copy())

    def put(self, idx: np.ndarray, other: Candidates) -> None:
        self.shape[idx], self.rot[idx], self.trans[idx] = other.shape, other.rot, other.trans


def project(shape: np.ndarray, size_bounds: tuple[float, float]) -> np.ndarray:
    """Clip (S, 9) fit parameters into the valid box and the bending limit (in place)."""
    shape[:, 0:3] = np.clip(shape[:, 0:3], *size_bounds)
    shape[:, 3:5] = np.clip(shape[:, 3:5], E_MIN, E_MAX)
    shape[:, 5:7] = np.clip(shape[:, 5:7], -TAPER_MAX, TAPER_MAX)
    a1, a2, a3, kx, ky = shape[:, 0], shape[:, 1], shape[:, 2], shape[:, 5], shape[:, 6]
    u, v = shape[:, 7], shape[:, 8]
    k = np.hypot(u, v)
    safe = np.where(k > 0, k, 1.0)
    # r_max * k = |a1'*u| + |a2'*v|, the widest tapered section in the bending plane
    reach = np.abs(a1 * (1 + np.abs(kx)) * u) + np.abs(a2 * (1 + np.abs(ky)) * v)
    limit = BEND_MARGIN * np.minimum(1.0 / np.maximum(reach / safe, DIVISION_FLOOR),
                                     MAX_BEND_ANGLE / a3)
    factor = np.where(k > limit, limit / safe, 1.0)
    shape[:, 7] *= factor
    shape[:, 8] *= factor
    return shape


def _robust(r: np.ndarray, f_scale: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Soft-L1 cost per candidate (S,) and sqrt-weights (S, n); plain least squares if None."""
    if f_scale is None:
        return 0.5 * np.sum(r * r, axis=1), np.ones_like(r)
    z = (r / f_scale) ** 2
    s = np.sqrt(1.0 + z)
    cost = f_scale**2 * np.sum(s - 1.0, axis=1)
    return cost, 1.0 / np.sqrt(s)


def _residuals(c: Candidates, points: np.ndarray, free: np.ndarray | None, cost: str,
               normal: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Residuals (S, n [+ m]) and Jacobian (S, 15, n [+ m]) of the points and of the ``free``
    points that lie inside (a hinge: zero outside the surface)."""
    r, jac = residuals(c.shape, c.rot, c.trans, points, cost=cost, normal=normal)
    if free is None or not len(free):
        return r, jac
    r_free, jac_free = residuals(c.shape, c.rot, c.trans, free, cost="radial")
    inside = r_free < 0
    return (np.concatenate([r, np.where(inside, r_free, 0.0)], axis=1),
            np.concatenate([jac, np.where(inside[:, None, :], jac_free, 0.0)], axis=2))


def _step(c: Candidates, delta: np.ndarray, size_bounds: tuple[float, float]) -> Candidates:
    shape = project(c.shape + delta[:, :9], size_bounds)
    rot = c.rot @ rotvec_to_matrix(delta[:, 9:12])
    trans = c.trans + np.einsum("sij,sj->si", c.rot, delta[:, 12:15])
    return Candidates(shape, rot, trans)


def levenberg_marquardt(
    cands: Candidates,
    points: np.ndarray,
    *,
    cost: str,
    f_scale: float | None,
    max_iter: int,
    size_bounds: tuple[float, float],
    ftol: float = 1e-6,
    atol: float = ATOL,
    lambda0: float = 1e-2,
    normal: np.ndarray | None = None,
    free: np.ndarray | None = None,
) -> tuple[Candidates, np.ndarray, np.ndarray]:
    """Iterate every candidate to convergence (or ``max_iter`` residual evaluations).

    Parameters
    ----------
    cands : Candidates, S of them (its arrays may be modified in place; use the returned one)
    points : (n, 3) float
    cost : residual name (see :mod:`residual`)
    f_scale : soft-L1 scale in the points' units, or None for plain least squares
    ftol : a candidate stops when an accepted step lowers its cost by less than this fraction
    atol : ... or when its cost per point is below this (exact data: the cost keeps falling
        by large fractions long after the surface has converged)
    normal : (S,) bool or None -- with ``cost="radial"``, the candidates fitted by the
        ``"normal"`` residual instead (see :func:`residuals`)
    free : (m, 3) float or None -- points known to lie outside the object (space a camera saw
        empty): each inside a candidate adds its radial residual, pushing the surface past it

    Returns
    -------
    cands : Candidates
    final_cost : (S,) float (robust cost, comparable between candidates)
    iterations : (S,) int
    """
    n_cand = len(cands.shape)
    r, jac = _residuals(cands, points, free, cost, normal)
    cur_cost, sw = _robust(r, f_scale)
    lam = np.full(n_cand, lambda0)
    iters = np.zeros(n_cand, dtype=int)
    active = np.ones(n_cand, dtype=bool)
    eye = np.eye(jac.shape[1])
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        everyone = idx.size == n_cand
        jac_a, sw_a, r_a = (jac, sw, r) if everyone else (jac[idx], sw[idx], r[idx])
        jw = jac_a if f_scale is None else jac_a * sw_a[:, None, :]
        rw = r_a if f_scale is None else r_a * sw_a
        jtj = np.matmul(jw, jw.transpose(0, 2, 1))
        grad = np.matmul(jw, rw[..., None])
        diag = np.einsum("skk->sk", jtj)
        diag = np.maximum(diag, _DIAG_FLOOR * diag.max(axis=1, keepdims=True) + 1e-30)
        lhs = jtj + (lam[idx, None] * diag)[:, :, None] * eye
        delta = -np.linalg.solve(lhs, grad)[..., 0]
        trial = _step(cands if everyone else cands.take(idx), delta, size_bounds)
        r_t, jac_t = _residuals(trial, points, free, cost,
                                None if normal is None else normal[idx])
        cost_t, sw_t = _robust(r_t, f_scale)
        ok = np.isfinite(cost_t) & (cost_t < cur_cost[idx])
        iters[idx] += 1
        acc = idx[ok]
        if acc.size:
            gain = (cur_cost[acc] - cost_t[ok]) / np.maximum(cur_cost[acc], DIVISION_FLOOR)
            if acc.size == n_cand:
                cands, r, jac, sw, cur_cost = trial, r_t, jac_t, sw_t, cost_t
            else:
                cands.put(acc, trial.take(ok))
                r[acc], jac[acc], sw[acc], cur_cost[acc] = r_t[ok], jac_t[ok], sw_t[ok], cost_t[ok]
            lam[acc] = np.maximum(lam[acc] / _LAMBDA_DOWN, 1e-9)
            exact = cost_t[ok] < atol * points.shape[0]
            active[acc[(gain < ftol) | exact]] = False
        rej = idx[~ok]
        if rej.size:
            lam[rej] *= _LAMBDA_UP
            active[rej[lam[rej] > _LAMBDA_MAX]] = False
    return cands, cur_cost, iters
