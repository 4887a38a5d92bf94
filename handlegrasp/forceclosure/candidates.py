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
   :func:`.sufficient.certify` checks ``B^-1 gamma < 0`` (Proposition 3) for all the trials,
   with a round-off bound. Only this says True, so the answer is sound whatever the walk did;
   a walk that ran out of pivots says False.
"""

from __future__ import annotations

import numpy as np

from .cones import check_contacts, check_edges, check_mu
from .sufficient import FARKAS_TOL, certify, gamma_weights, target_basis
from .wrenches import edge_wrench_columns, reference

__all__ = ["closing_candidates", "MAX_PIVOTS", "SEEDS", "SHARE"]

#: pivots per candidate before its walk gives up (measured: walks of the benchmark's grasps
#: end in a median of a few pivots; the cap only bounds degenerate cycling).
MAX_PIVOTS = 40

#: candidates sampled for seed bases.
SEEDS = 8

#: new facets of ``pos(W')`` shared with every walker per pivot step (each blocked walker
#: always uses its own; sharing only prunes hopeless trials earlier).
SHARE = 0

#: a coefficient counts as non-negative (target reached) above ``-_REACH_TOL * max|beta|``.
_REACH_TOL = 1e-12

#: a trial wrench is refuted by a facet y when y . gamma < -_SCORE_TOL (unit-size wrenches).
_SCORE_TOL = 1e-10


def _seed_bases(wp: np.ndarray, targets: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """NNLS bases (column indices into ``wp``) and Farkas directions for a few targets."""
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


def closing_candidates(points: object, normals: object, cand_points: object,
                       cand_normals: object, mu: float, *, edges: int = 8,
                       center: object = None, scale: float | None = None,
                       max_pivots: int = MAX_PIVOTS) -> np.ndarray:
    """Which candidate n-th contacts close the grasp of the ``n - 1`` given ones.

    Sound: True only with a Proposition 3 certificate (see the module docstring for the walk
    that finds each candidate's basis). No Python loop runs over the candidates.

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
    cw = edge_wrench_columns(cp, cn, mu, edges, c, length)  # (k, 6, e)
    rows = cw.transpose(0, 2, 1).reshape(-1, 6)  # (k e, 6): one wrench per row
    gam_axis = cw.mean(axis=2)  # (k, 6)
    target = -gam_axis

    # 1. seeds, and exact rejections by their Farkas directions
    picks = np.random.default_rng(0).choice(k, size=min(SEEDS, k), replace=False)
    bases, farkas = _seed_bases(wp, target[picks])
    alive = np.ones(k, dtype=bool)
    if farkas:
        side = (rows @ np.asarray(farkas).T).reshape(k, edges, -1)  # (k, e, q)
        alive &= ~np.any(np.max(side, axis=1) <= FARKAS_TOL, axis=1)
    idx = np.flatnonzero(alive)
    if idx.size == 0:
        return result  # every candidate refuted exactly
    seed_idx = np.asarray(bases)  # (S, 6)
    seed_inv = np.linalg.inv(wp.T[seed_idx].transpose(0, 2, 1))  # (S, 6, 6)
    beta = (seed_inv.reshape(-1, 6) @ target[idx].T).reshape(len(seed_idx), 6, -1)  # (S, 6, a)
    worst = (np.min(beta, axis=1) / np.max(np.abs(beta), axis=1)).T  # (a, S)
    start = np.argmax(worst, axis=1)
    weights = gamma_weights(edges)
    # (a, g, 6): every trial wrench of every live candidate, in one matrix product
    gam = (cw[idx].reshape(-1, edges) @ weights).reshape(len(idx), 6, -1)
    gam = np.ascontiguousarray(gam.transpose(0, 2, 1))
    reached_id, reached_basis = _walk(wp, gam, seed_idx[start], seed_inv[start],
                                      np.asarray(farkas).reshape(-1, 6), max_pivots)

    # 4. certificates for the walks that reached their targets
    if reached_id.size:
        basis = wp.T[reached_basis].transpose(0, 2, 1)  # (r, 6, 6)
        cand = idx[reached_id]
        result[cand] = certify(basis, gam[reached_id].transpose(0, 2, 1))
    return result


def _walk(wp: np.ndarray, gam: np.ndarray, bidx: np.ndarray, binv: np.ndarray,
          pool: np.ndarray, max_pivots: int) -> tuple[np.ndarray, np.ndarray]:
    """Pivoting walks toward each walker's targets, all at once (module docstring, 2-3).

    Each walker has ``g`` trial wrenches ``gamma_s`` (its cone's axis first) and a score per
    trial, ``min y . gamma_s`` over the facets ``y`` of ``pos(W')`` found so far (``+inf`` at
    first). ``-gamma_s`` can lie in ``pos(W')`` only if its score is >= 0, so the target is
    always the best-scored trial, and a walker whose trials are all scored negative stops: none
    of them could ever be certified.

    Parameters
    ----------
    wp : (6, m) float
        Given wrenches as columns.
    gam : (a, g, 6) float
        Each walker's trial wrenches (rows), ``gam[:, 0]`` the axis.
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
    """
    a, g = gam.shape[:2]
    cid = np.arange(a)
    lam = np.ones((a, 6))
    bidx = bidx.copy()
    binv = binv.copy()
    score = np.full((a, g), np.inf)
    if len(pool):
        score = np.min((gam.reshape(-1, 6) @ np.ascontiguousarray(pool.T)).reshape(a, g, -1),
                       axis=2)
    cur = np.argmax(score, axis=1)
    alive = score[np.arange(a), cur] >= -_SCORE_TOL
    # gam and score stay whole (indexed by cid); only the small per-walk state is compacted
    cid, lam, bidx, binv, cur = (x[alive] for x in (cid, lam, bidx, binv, cur))
    colnorm = np.linalg.norm(wp, axis=0)
    hash_dir = np.random.default_rng(1).normal(size=6)  # fingerprints facets for dedup
    seen = set(np.round(pool @ hash_dir, 9).tolist())
    done_id, done_basis = [], []
    for _ in range(max_pivots):
        if cid.size == 0:
            break
        rows = np.arange(cid.size)
        d = -gam[cid, cur]
        bt = np.einsum("rij,rj->ri", binv, d)  # (r, 6): the target in basis coordinates
        inside = np.min(bt, axis=1) >= -_REACH_TOL * np.max(np.abs(bt), axis=1)
        done_id.append(cid[inside])
        done_basis.append(bidx[inside])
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
            # y = -row separates the given wrenches from d: a facet of pos(W'). New facets
            # rescore every walker; blocked walkers retarget to their best-scored trial.
            y = -row[blocked]
            y /= np.linalg.norm(y, axis=1, keepdims=True)
            proven = np.max(y @ wp, axis=1) <= FARKAS_TOL  # a facet of pos(W'), certainly
            # each blocked walker scores its own trials against its own facet ...
            who = cid[blocked][proven]
            own = np.einsum("bgj,bj->bg", gam[who], y[proven])
            score[who] = np.minimum(score[who], own)
            # ... and a few facets not seen before are shared with every walker
            key = np.round(y[proven] @ hash_dir, 9)
            _, first = np.unique(key, return_index=True)
            fresh = np.asarray([i for i in first if key[i] not in seen], dtype=int)[:SHARE]
            seen.update(key[fresh].tolist())
            y_new = y[proven][fresh]
            if len(y_new):
                side = (gam[cid].reshape(-1, 6) @ np.ascontiguousarray(y_new.T))
                score[cid] = np.minimum(score[cid], np.min(side.reshape(cid.size, g, -1), axis=2))
            sc = score[cid]
            # a blocked walker's own facet, if it was not new (seen before), is in its score
            # already; if it failed the FARKAS_TOL check it is ignored (not a proven facet)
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
    if not done_id:
        return np.zeros(0, dtype=int), np.zeros((0, 6), dtype=int)
    return np.concatenate(done_id), np.concatenate(done_basis)
