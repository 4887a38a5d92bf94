"""The pivoting walk of the n-th finger search (:mod:`.candidates`, step 4), all walkers at once.

Each walker starts in a simplicial cone ``pos(B)`` of the given wrenches and moves toward a
target ``d = -gamma_s`` (one of its trial wrenches) by simplex pivots: in basis coordinates the
segment from the current point ``lam`` (> 0) to ``beta = B^-1 d`` leaves ``pos(B)`` through the
facet of the first coefficient to reach 0; a given wrench across that facet replaces the basis
column (ratio test and pivot; the inverse is updated in rank one). No wrench across means
``y = -(B^-1)_i`` is a facet of ``pos(W')``: the walker rescores its trials against it and
retargets. The walk ends when ``beta >= 0``: the cone of ``B`` holds the target. What it finds
is only a candidate certificate; :func:`.sufficient.certify` decides.
"""

from __future__ import annotations

import numpy as np

from ..batched import small_matmul
from ..sufficient import FARKAS_TOL
from .facets import SCORE_TOL

__all__ = ["REACH_TOL", "walk"]

#: a coefficient counts as non-negative (target reached) above ``-REACH_TOL * max|beta|``.
REACH_TOL = 1e-12


def walk(wp: np.ndarray, cw: np.ndarray, weights: np.ndarray, bidx: np.ndarray,
         binv: np.ndarray, score: np.ndarray, max_pivots: int,
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Pivoting walks toward each walker's targets, all at once (see the module docstring).

    Each walker has ``g`` trial wrenches ``gamma_s = cw @ weights[:, s]`` (its cone's axis
    first) and a score per trial, ``min y . gamma_s`` over the facets ``y`` of ``pos(W')`` it
    has met (``+inf`` at first). ``-gamma_s`` can lie in ``pos(W')`` only if its score is >= 0,
    so the target is always the best-scored trial, and a walker whose trials are all scored
    negative stops: none of them could ever be certified.

    Parameters
    ----------
    wp : (6, m) float
        Given wrenches as columns.
    cw : (a, 6, e) float
        Each walker's edge wrenches.
    weights : (e, g) float
        Trial combinations (:func:`.sufficient.gamma_weights`).
    bidx : (a, 6) int
        Start bases (column indices into ``wp``).
    binv : (a, 6, 6) float
        Their inverses.
    score : (a, g) float32
        Each walker's trial scores against the facets known at the start
        (:meth:`.facets.FacetPool.scores`; ``+inf`` without facets). Not modified.
    max_pivots : int

    Returns
    -------
    ids : (r,) int
        Walkers that reached a target.
    bases : (r, 6) int
        The bases whose cones hold their targets.
    inverses : (r, 6, 6) float
        Their inverses as the pivots left them (approximate; :func:`certify` bounds that).
    trials : (r,) int
        The trial each reached.
    facets : (f, 6) float
        Proven unit facets ``y`` of ``pos(wp)`` met on the way (possibly known ones).
    """
    a = len(cw)
    cid = np.arange(a)
    lam = np.ones((a, 6))
    bidx = bidx.copy()
    binv = binv.copy()
    score = score.copy()
    cur = np.argmax(score, axis=1)
    alive = score[np.arange(a), cur] >= -SCORE_TOL
    # cw and score stay whole (indexed by cid); only the small per-walk state is compacted
    cid, lam, bidx, binv, cur = (x[alive] for x in (cid, lam, bidx, binv, cur))
    colnorm = np.linalg.norm(wp, axis=0)
    done_id, done_basis, done_inv, done_trial, facets = [], [], [], [], []
    for _ in range(max_pivots):
        if cid.size == 0:
            break
        rows = np.arange(cid.size)
        d = -np.einsum("rje,re->rj", cw[cid], weights.T[cur])
        bt = np.einsum("rij,rj->ri", binv, d)  # (r, 6): the target in basis coordinates
        sane = np.all(np.isfinite(bt), axis=1)
        if not np.all(sane):  # a near-singular pivot spoilt the inverse: that walk is over
            cid, lam, bidx, binv, cur, d, bt = (x[sane] for x in (cid, lam, bidx, binv, cur,
                                                                  d, bt))
            if cid.size == 0:
                break
            rows = np.arange(cid.size)
        inside = np.min(bt, axis=1) >= -REACH_TOL * np.max(np.abs(bt), axis=1)
        done_id.append(cid[inside])
        done_basis.append(bidx[inside])
        done_inv.append(binv[inside])
        done_trial.append(cur[inside])
        keep = ~inside
        # ratio test: walk lam -> bt until the first coefficient reaches 0
        delta = bt - lam
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(delta < 0, lam / -delta, np.inf)
        leave = np.argmin(ratio, axis=1)
        step = np.minimum(ratio[rows, leave], 1.0)
        step[inside] = 0.0
        lam = np.maximum(lam + step[:, None] * delta, 0.0)
        lam[rows, leave] = 0.0
        row = binv[rows, leave]  # (r, 6)
        across = small_matmul(row, wp) / colnorm  # (r, m): coefficient `leave` of each
        np.put_along_axis(across, bidx, np.inf, axis=1)
        enter = np.argmin(across, axis=1)
        blocked = keep & (across[rows, enter] >= -1e-12)
        if np.any(blocked):
            # y = -row separates the given wrenches from d: a facet of pos(W') if proven.
            # The blocked walker rescores its trials against it and retargets.
            y = -row[blocked]
            y /= np.linalg.norm(y, axis=1, keepdims=True)
            proven = np.max(small_matmul(y, wp), axis=1) <= FARKAS_TOL
            bl = np.flatnonzero(blocked)[proven]
            yp = y[proven]
            who = cid[bl]
            own = small_matmul(np.einsum("bj,bje->be", yp, cw[who]), weights)  # (b, g)
            score[who] = np.minimum(score[who], own)
            facets.append(yp)  # FacetPool.add drops those already known
            # unproven facets are ignored: the walker gives up below (its target unrefuted)
            sc = score[cid]
            best = np.argmax(sc, axis=1)
            best_score = sc[rows, best]
            stale = keep & (blocked | (sc[rows, cur] < -SCORE_TOL))
            keep &= ~(stale & (best_score < -SCORE_TOL))
            move = stale & keep
            same = move & (best == cur)  # blocked but its target still unrefuted: give up
            keep &= ~same
            cur = np.where(move & ~same, best, cur)
        piv = np.flatnonzero(keep & ~blocked)
        if piv.size:  # rank-one update of the inverse: column `enter` replaces `leave`
            lp, ep = leave[piv], enter[piv]
            alpha = np.einsum("pij,pj->pi", binv[piv], wp[:, ep].T)
            new_row = binv[piv, lp] / alpha[np.arange(piv.size), lp][:, None]
            binv[piv] -= alpha[:, :, None] * new_row[:, None, :]
            binv[piv, lp] = new_row
            bidx[piv, lp] = ep
        cid, lam, bidx, binv, cur = (x[keep] for x in (cid, lam, bidx, binv, cur))
    found = np.concatenate(facets) if facets else np.zeros((0, 6))
    if not done_id:
        empty = np.zeros(0, dtype=int)
        return empty, np.zeros((0, 6), dtype=int), np.zeros((0, 6, 6)), empty, found
    return (np.concatenate(done_id), np.concatenate(done_basis), np.concatenate(done_inv),
            np.concatenate(done_trial), found)
