"""The n-th finger search: which candidate contacts close the grasp of ``n - 1`` given ones.

This is where the paper's speed comes from (section V.B): the given contacts' wrenches ``W'``
are fixed, so their bases serve every candidate, and each candidate costs a few small matrix
products. Bases are chosen per candidate by a *pivoting walk*, all candidates at once (no
Python loop over candidates):

1. Seeds: NNLS (:func:`.sufficient.target_basis`) finds, for a few sampled candidates, the
   basis of ``W'`` whose simplicial cone holds ``-gamma`` (``gamma`` the candidate's axis
   wrench), or a Farkas direction ``y`` (``y . w <= 0`` on ``pos(W')``). Each candidate starts
   in the seed cone its target is least outside.
2. Trials and scores: each candidate has ``g`` trial wrenches ``gamma_s`` of its cone
   (:func:`.sufficient.gamma_weights`, the axis first) scored by ``min_y y . gamma_s`` over
   the facets ``y`` of ``pos(W')`` found so far. A negative score proves ``-gamma_s`` is outside
   ``pos(W')``, so no basis can ever certify that trial; a candidate whose trials are all
   refuted is dropped (it may still close with a combination not among the trials, which only
   costs recall). The target is the best-scored trial.
3. Walk: from the current point ``x = B lam`` (``lam > 0``, first the seed cone's central ray)
   move along the segment toward the target ``d = -gamma_s``: in basis coordinates
   ``lam + s (beta - lam)``, ``beta = B^-1 d``. The first coefficient ``i`` to reach 0 names
   the facet the segment leaves by; a given wrench ``w_j`` across it (``(B^-1 w_j)_i < 0``)
   replaces ``b_i``, so the new simplicial cone shares the facet and holds the continuation of
   the segment (the simplex method's ratio test and pivot; the inverse is updated in rank one).
   No wrench across means ``y = -(B^-1)_i`` is a facet of ``pos(W')``: it is pooled, rescores
   every candidate, and the blocked candidate moves to its best unrefuted trial. The walk ends
   when ``beta >= 0``: the cone of ``B`` holds ``-gamma_s``.
4. Certificate: for every walk that reached a target, ``B`` is rebuilt from its columns and
   :func:`.sufficient.certify` checks ``B^-1 gamma < 0`` (Proposition 3) for the trial reached
   (then, if that fails, for all trials), with a bound on round-off and on the drift of the
   pivoted inverse. Only this says True, so the answer is sound whatever the walk did; a walk
   that ran out of pivots says False.

Candidates go through in chunks of ``CHUNK`` (arrays that stay in cache; no Python loop over
single candidates), and facets proved by one chunk's walks reject later candidates upfront.
Before any walk, the batched fast path (:mod:`.fastpath`) tries the bases that certified
earlier candidates on the whole chunk at once; only what it leaves goes to the walk.
"""

from __future__ import annotations

import numpy as np

from .cones import check_contacts, check_edges, check_mu
from .fastpath import BasisPool, fast_certify, seed_bases, small_matmul
from .sufficient import FARKAS_TOL, certify, gamma_weights
from .wrenches import edge_wrench_columns, reference

__all__ = ["closing_candidates", "MAX_PIVOTS", "SEEDS", "CHUNK", "FIRST_CHUNK", "MAX_POOL"]

#: pivots per candidate before its walk gives up (measured: walks of the benchmark's grasps
#: end in a median of a few pivots; the cap only bounds degenerate cycling).
MAX_PIVOTS = 40

#: candidates sampled for seed bases.
SEEDS = 24

#: candidates processed together (arrays that stay in cache).
CHUNK = 4096

#: size of the first chunk, whose walks supply the fast path's bases for the later ones.
FIRST_CHUNK = 512

#: most facets of ``pos(W')`` kept for exact rejection of later chunks' candidates.
MAX_POOL = 48

#: a coefficient counts as non-negative (target reached) above ``-_REACH_TOL * max|beta|``.
_REACH_TOL = 1e-12

#: a trial wrench is refuted by a facet y when y . gamma < -_SCORE_TOL (unit-size wrenches;
#: float32 scores, so well above their round-off).
_SCORE_TOL = 1e-5


def closing_candidates(points: object, normals: object, cand_points: object,
                       cand_normals: object, mu: float, *, edges: int = 8,
                       center: object = None, scale: float | None = None,
                       max_pivots: int = MAX_PIVOTS) -> np.ndarray:
    """Which candidate n-th contacts close the grasp of the ``n - 1`` given ones.

    Sound: True only with a Proposition 3 certificate (see the module docstring for the walk
    that finds each candidate's basis). No Python loop runs over single candidates.

    Parameters
    ----------
    points, normals : (n - 1, 3) float
        The given contacts; outward normals. Three non-aligned ones give a basis.
    cand_points, cand_normals : (k, 3) float
        Candidate n-th contacts; outward normals.
    mu : float, > 0
    edges : int
    center, scale
        Moment reference and characteristic length of the *given* contacts
        (:func:`~.wrenches.reference`); the answer does not depend on them.
    max_pivots : int
        Walk length cap per candidate.

    Returns
    -------
    (k,) bool
    """
    p, nrm = check_contacts(points, normals)
    cp, cn = check_contacts(cand_points, cand_normals, name="cand_points", min_count=0)
    mu = check_mu(mu)
    edges = check_edges(edges)
    k = len(cp)
    result = np.zeros(k, dtype=bool)
    if k == 0 or len(p) < 2:
        return result
    c, length = reference(p, center, scale)
    wp = edge_wrench_columns(p, nrm, mu, edges, c, length).transpose(1, 0, 2).reshape(6, -1)
    if np.linalg.matrix_rank(wp) < 6:
        return result  # no basis at all: Proposition 3 cannot certify anything
    # 1. seeds from a few sampled candidates: bases by NNLS, Farkas facets of pos(W')
    count = min(SEEDS, max(4, k // 64), k)  # NNLS costs ~0.1 ms: fewer for small batches
    picks = np.sort(np.random.default_rng(0).choice(k, size=count, replace=False))
    seed_targets = -edge_wrench_columns(cp[picks], cn[picks], mu, edges, c, length).mean(axis=2)
    bases, farkas = seed_bases(wp, seed_targets)
    seed_idx = np.asarray(bases)  # (S, 6)
    seed_inv = np.linalg.inv(wp.T[seed_idx].transpose(0, 2, 1))  # (S, 6, 6)
    pool = np.asarray(farkas).reshape(-1, 6)
    fast = BasisPool(wp)  # bases that certified candidates: the fast path's (fastpath.py)
    fast.add(seed_idx)
    weights = gamma_weights(edges)
    # chunk by chunk (cache-sized arrays): the fast path with the bases of earlier chunks'
    # certificates first, the walk for the rest; facets found by one chunk's walks refute
    # candidates of the next ones before they walk
    lo = 0
    while lo < k:
        sl = slice(lo, min(lo + (FIRST_CHUNK if lo == 0 else CHUNK), k))
        lo = sl.stop
        cw = edge_wrench_columns(cp[sl], cn[sl], mu, edges, c, length)  # (c, 6, e)
        _, mats, inv = fast.top()
        done = fast_certify(cw, weights, mats, inv)
        rest = np.flatnonzero(~done)
        ok, found, used = _chunk(wp, cw[rest], weights, seed_idx, seed_inv, pool, max_pivots)
        done[rest] = ok
        result[sl] = done
        fast.add(used)
        if len(found) and len(pool) < MAX_POOL:
            pool = np.vstack([pool, found[: MAX_POOL - len(pool)]])
    return result


def _chunk(wp: np.ndarray, cw: np.ndarray, weights: np.ndarray, seed_idx: np.ndarray,
           seed_inv: np.ndarray, pool: np.ndarray, max_pivots: int,
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The walk on one chunk's edge wrenches ``cw`` (k, 6, e): (k,) bool, the new facets its
    walks proved (f, 6) and the bases (r, 6) int that certified candidates.

    Trial wrenches are never stored for all trials at once: trial ``s`` of candidate ``i`` is
    ``cw[i] @ weights[:, s]``, formed when the walk targets it or a facet scores it.
    """
    k, _, edges = cw.shape
    result = np.zeros(k, dtype=bool)
    used = np.zeros((0, 6), dtype=int)
    if k == 0:
        return result, np.zeros((0, 6)), used
    alive = np.ones(k, dtype=bool)
    if len(pool):  # exact rejections: every edge wrench on the far side of a facet
        side = small_matmul(cw.transpose(0, 2, 1).reshape(-1, 6), pool.T).reshape(k, edges, -1)
        alive &= ~np.any(np.max(side, axis=1) <= FARKAS_TOL, axis=1)
    idx = np.flatnonzero(alive)
    if idx.size == 0:
        return result, np.zeros((0, 6)), used
    cwa = cw[idx]  # (a, 6, e)
    target = -cwa.mean(axis=2)  # (a, 6): minus the axis wrench
    beta = (seed_inv.reshape(-1, 6) @ target.T).reshape(len(seed_idx), 6, -1)  # (S, 6, a)
    worst = (np.min(beta, axis=1) / np.max(np.abs(beta), axis=1)).T  # (a, S)
    start = np.argmax(worst, axis=1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # see `sane` there
        reached, basis_idx, inverse, trial, found = _walk(wp, cwa, weights, seed_idx[start],
                                                          seed_inv[start], pool, max_pivots)
    if reached.size:  # certificates: first the trial each walk reached, then all trials
        basis = wp.T[basis_idx].transpose(0, 2, 1)  # (r, 6, 6)
        gamma = np.einsum("rje,re->rj", cwa[reached], weights.T[trial])[:, :, None]
        ok = certify(basis, gamma, inverse)
        retry = np.flatnonzero(~ok)
        if retry.size:
            ok[retry] = certify(basis[retry], cwa[reached[retry]] @ weights, inverse[retry])
        result[idx[reached]] = ok
        used = basis_idx[ok]
    return result, found, used


def _walk(wp: np.ndarray, cw: np.ndarray, weights: np.ndarray, bidx: np.ndarray,
          binv: np.ndarray, pool: np.ndarray, max_pivots: int,
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Pivoting walks toward each walker's targets, all at once (module docstring, 2-3).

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
    pool : (q, 6) float
        Facets ``y`` of ``pos(wp)`` known at the start (``y . w <= 0``).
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
        Proven facets ``y`` of ``pos(wp)`` met on the way, not in ``pool``.
    """
    a, g = len(cw), weights.shape[1]
    cid = np.arange(a)
    lam = np.ones((a, 6))
    bidx = bidx.copy()
    binv = binv.copy()
    # (a, g): min over the pool of y . gamma_s, in float32 (4x less memory traffic than
    # float64; scores only steer and prune walks, _SCORE_TOL covers their round-off)
    score = np.full((a, g), np.inf, dtype=np.float32)
    if len(pool):
        side = small_matmul(cw.transpose(0, 2, 1).reshape(-1, 6), pool.T)  # (a*e, q)
        side = side.astype(np.float32).reshape(a, -1, len(pool)).transpose(2, 0, 1).copy()
        w32 = weights.astype(np.float32)
        for lo in range(0, len(pool), 8):  # 8 facets at a time: (8, a, g) stays small
            part = small_matmul(side[lo:lo + 8].reshape(-1, side.shape[2]), w32)
            np.minimum(score, np.min(part.reshape(-1, a, g), axis=0), out=score)
    cur = np.argmax(score, axis=1)
    alive = score[np.arange(a), cur] >= -_SCORE_TOL
    # cw and score stay whole (indexed by cid); only the small per-walk state is compacted
    cid, lam, bidx, binv, cur = (x[alive] for x in (cid, lam, bidx, binv, cur))
    colnorm = np.linalg.norm(wp, axis=0)
    hash_dir = np.random.default_rng(1).normal(size=6)  # fingerprints facets for dedup
    seen = set(np.round(pool @ hash_dir, 9).tolist())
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
        inside = np.min(bt, axis=1) >= -_REACH_TOL * np.max(np.abs(bt), axis=1)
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
        across = (row @ wp) / colnorm  # (r, m): coefficient `leave` of each given wrench
        np.put_along_axis(across, bidx, np.inf, axis=1)
        enter = np.argmin(across, axis=1)
        blocked = keep & (across[rows, enter] >= -1e-12)
        if np.any(blocked):
            # y = -row separates the given wrenches from d: a facet of pos(W') if proven.
            # The blocked walker rescores its trials against it and retargets.
            y = -row[blocked]
            y /= np.linalg.norm(y, axis=1, keepdims=True)
            proven = np.max(y @ wp, axis=1) <= FARKAS_TOL
            bl = np.flatnonzero(blocked)[proven]
            yp = y[proven]
            who = cid[bl]
            own = np.einsum("bj,bje->be", yp, cw[who]) @ weights  # (b, g)
            score[who] = np.minimum(score[who], own)
            key = np.round(yp @ hash_dir, 9)
            _, first = np.unique(key, return_index=True)
            fresh = np.asarray([i for i in first if key[i] not in seen], dtype=int)
            seen.update(key[fresh].tolist())
            facets.append(yp[fresh])
            # unproven facets are ignored: the walker gives up below (its target unrefuted)
            sc = score[cid]
            best = np.argmax(sc, axis=1)
            best_score = sc[rows, best]
            stale = keep & (blocked | (sc[rows, cur] < -_SCORE_TOL))
            keep &= ~(stale & (best_score < -_SCORE_TOL))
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
