"""Batched fast path of the n-th finger search: a few fixed bases tried on every candidate.

The given contacts' wrenches ``W'`` do not change from candidate to candidate, so a small set
of bases ``B_j`` (six independent columns of ``W'`` each, ``j < J``) and their inverses
``X_j`` serve all of them. One product gives every candidate's axis wrench in every basis;
each candidate keeps the ``FAST_PICKS`` bases its axis is least outside, a second product
gives ``X_j w`` for its edge wrenches ``w`` in those, and by linearity a third gives
``X_j gamma`` for its trial wrenches ``gamma`` (positive combinations of the edges, the first
``FAST_TRIALS`` columns of :func:`.sufficient.gamma_weights`). A candidate with a trial whose
coefficients are all negative is certified by Proposition 3: the best ``(basis, trial)`` pair
is checked again by :func:`.sufficient.certify` (with its a-posteriori bound on round-off and
on the inverse), and only that says True. Candidates not certified here go on to the walk.

The bases come from the walks themselves: those with which earlier candidates were certified
(:class:`BasisPool`), the most used first, plus the NNLS seed bases (:func:`seed_bases`).
"""

from __future__ import annotations

import numpy as np

from .sufficient import FARKAS_TOL, certify, target_basis

__all__ = ["FAST_BASES", "FAST_TRIALS", "FAST_PICKS", "BasisPool", "fast_certify", "seed_bases",
           "small_matmul"]

#: most bases tried by the fast path per candidate.
FAST_BASES = 16

#: bases per candidate that see all the trials (those its cone's axis is least outside).
FAST_PICKS = 1

#: trial wrenches tried by the fast path: the first columns of ``gamma_weights`` (the axis,
#: the edges, then the midpoints of adjacent edges).
FAST_TRIALS = 17


def small_matmul(a: np.ndarray, b: np.ndarray, block: int = 64) -> np.ndarray:
    """``a @ b`` for a tall ``a`` and a small ``b``, as a stack of products of ``block`` rows.

    OpenBLAS runs such small products on one thread, while one big product starts threads that
    on a busy machine cost far more than the product itself (measured 2-10x slower here).

    Parameters
    ----------
    a : (n, p) float
    b : (p, q) float
    block : int

    Returns
    -------
    (n, q) float
    """
    n, p = a.shape
    full = n - n % block
    out = np.empty((n, b.shape[1]), dtype=np.result_type(a, b))
    if full:
        np.matmul(a[:full].reshape(-1, block, p), b,
                  out=out[:full].reshape(-1, block, b.shape[1]))
    if n > full:
        out[full:] = a[full:] @ b
    return out


class BasisPool:
    """Bases (column indices into ``wp``) that certified candidates, counted by use.

    Parameters
    ----------
    wp : (6, m) float
        The given contacts' wrenches as columns.
    """

    def __init__(self, wp: np.ndarray) -> None:
        self.wp = wp
        self.counts: dict[tuple[int, ...], int] = {}
        self._cache: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def add(self, bases: np.ndarray) -> None:
        """Count the bases ``(r, 6)`` int (each row's order does not matter)."""
        if len(bases) == 0:
            return
        rows, freq = np.unique(np.sort(bases, axis=1), axis=0, return_counts=True)
        for row, f in zip(rows.tolist(), freq.tolist(), strict=True):
            key = tuple(row)
            self.counts[key] = self.counts.get(key, 0) + int(f)
        self._cache = None

    def top(self, count: int = FAST_BASES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The ``J <= count`` most used bases: indices (J, 6), matrices and inverses (J, 6, 6).

        Singular or badly conditioned bases (condition number above 1e12) are left out.
        """
        if self._cache is not None and len(self._cache[0]) <= count:
            return self._cache
        ranked = sorted(self.counts, key=self.counts.__getitem__, reverse=True)[:count]
        idx = np.asarray(ranked, dtype=int).reshape(-1, 6)
        mats = self.wp.T[idx].transpose(0, 2, 1)  # (J, 6, 6)
        if len(idx):
            keep = np.linalg.cond(mats) < 1e12
            idx, mats = idx[keep], mats[keep]
        inv = np.linalg.inv(mats) if len(idx) else np.zeros((0, 6, 6))
        self._cache = (idx, mats, inv)
        return self._cache


def fast_certify(cw: np.ndarray, weights: np.ndarray, mats: np.ndarray, inv: np.ndarray,
                 ) -> np.ndarray:
    """Candidates certified by one of the fixed bases, all at once.

    Parameters
    ----------
    cw : (k, 6, e) float
        Each candidate's edge wrenches.
    weights : (e, g) float
        Trial combinations; the first ``FAST_TRIALS`` columns are tried.
    mats, inv : (J, 6, 6) float
        The bases (columns are given wrenches) and their inverses.

    Returns
    -------
    (k,) bool
        True only where :func:`.sufficient.certify` accepts the best ``(basis, trial)``.
    """
    k, _, e = cw.shape
    out = np.zeros(k, dtype=bool)
    nb = len(inv)
    if nb == 0 or k == 0:
        return out
    w = weights[:, :FAST_TRIALS]
    g = w.shape[1]
    # each candidate's axis wrench in every basis (one (J*6, 6) @ (6, k) product) picks the
    # FAST_PICKS bases it is best inside (least outside); only those see all the trials
    axis = cw.mean(axis=2)  # (k, 6)
    ab = small_matmul(axis, inv.reshape(-1, 6).T).T.reshape(nb, 6, k)
    score = np.max(ab, axis=1) / np.max(np.abs(ab), axis=1)  # (J, k): < 0 is inside
    t = min(FAST_PICKS, nb)
    if t == 1:
        picks = np.argmin(score, axis=0)[:, None]  # (k, 1)
    elif t < nb:
        picks = np.argpartition(score, t - 1, axis=0)[:t].T  # (k, t)
    else:
        picks = np.broadcast_to(np.arange(nb), (k, nb))
    edge_beta = inv[picks] @ cw[:, None]  # (k, t, 6, e)
    # coefficient-major (6, k*t, e) so that the max over the 6 coefficients runs over rows
    edge_beta = edge_beta.transpose(2, 0, 1, 3).reshape(6 * k * t, e)
    beta = small_matmul(edge_beta, w).reshape(6, k * t * g)  # by linearity: the trials
    worst = np.max(beta, axis=0).reshape(k, t * g)  # < 0: a candidate certificate
    best = np.argmin(worst, axis=1)
    hit = np.flatnonzero(worst[np.arange(k), best] < 0.0)
    if hit.size == 0:
        return out
    jt, s = np.divmod(best[hit], g)
    j = picks[hit, jt]
    gamma = np.einsum("rie,re->ri", cw[hit], w.T[s])[:, :, None]  # (r, 6, 1)
    out[hit] = certify(mats[j], gamma, inv[j])
    return out


def seed_bases(wp: np.ndarray, targets: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """NNLS bases and Farkas directions for a few targets (the walks' and the pool's seeds).

    Parameters
    ----------
    wp : (6, m) float
        The given wrenches as columns.
    targets : (s, 6) float
        Wrenches ``-gamma`` of a few candidates.

    Returns
    -------
    bases : list of (6,) int
        Column indices of bases whose cones hold a target (at least one: a pivoted-QR
        fallback when none does).
    farkas : list of (6,) float
        Proven facets ``y`` of ``pos(wp)`` (``y . w <= 0``) that separate a target.
    """
    bases, farkas = [], []
    for d in targets:
        basis, y = target_basis(wp, d)
        if basis is not None:
            bases.append(basis)
        elif y is not None and np.max(y @ wp) <= FARKAS_TOL:
            farkas.append(y)
    if not bases:  # a fallback basis: six columns chosen by pivoted QR
        from scipy.linalg import qr

        _, _, piv = qr(wp / np.linalg.norm(wp, axis=0), pivoting=True, mode="economic")
        bases.append(np.sort(piv[:6]))
    return bases, farkas
