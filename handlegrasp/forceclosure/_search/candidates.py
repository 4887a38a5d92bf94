"""The n-th finger search: which candidate contacts close the grasp of ``n - 1`` given ones.

This is where the paper's speed comes from (section V.B): the given contacts' wrenches ``W'``
are fixed, so their bases and the facets of ``pos(W')`` serve every candidate, and each
candidate costs a few small matrix products. All candidates of a chunk go through each stage
at once (no Python loop over candidates):

1. Seeds: NNLS (:func:`.sufficient.target_basis`) finds, for a few sampled candidates, the
   basis of ``W'`` whose simplicial cone holds ``-gamma`` (``gamma`` the candidate's axis
   wrench), or a Farkas direction ``y`` (``y . w <= 0`` on ``pos(W')``): the first bases of
   the fast path and the first facets.
2. Screen (:mod:`.facets`): a candidate whose edge wrenches all lie on the far side of a
   proven facet is not force-closure (exact). The others' trial wrenches ``gamma_s``
   (:func:`.sufficient.gamma_weights`, the axis first) are scored by ``min_y y . gamma_s``
   over the facets: a negative score proves ``-gamma_s`` is outside ``pos(W')``, so no basis
   can ever certify that trial, and a candidate whose trials are all refuted is dropped (it
   may still close with a combination not among the trials, which only costs recall). The
   target is the best-scored trial, the one deepest inside the known facets.
3. Fast path (:mod:`.fastpath`): the bases that certified earlier candidates, the most used
   first; each candidate's target picks the one it is least outside, and every trial is tried
   in that basis.
4. Walk (:mod:`.walk`) for the rest, from the basis the fast path picked: simplex pivots
   toward the target; a facet of ``pos(W')`` met on the way is proven, rescores the walker
   (which retargets) and joins the pool. The walk ends when the cone of its basis holds the
   target.
5. Certificate: every True comes from :func:`.sufficient.certify` or
   :func:`.sufficient.certify_bounded` checking ``B^-1 gamma < 0`` (Proposition 3) with a
   bound on round-off and on the drift of a pivoted inverse. Only this says True, so the
   answer is sound whatever the screens, the picks and the walks did.

Candidates go through in chunks of ``CHUNK`` (arrays that stay in cache), the first one
smaller: facets and bases found by one chunk serve the next.
"""

from __future__ import annotations

import numpy as np

from ..batched import small_matmul
from ..cones import check_contacts, check_edges, check_mu
from ..sufficient import certify, gamma_weights
from ..wrenches import contact_maps, edge_coefficients, edge_wrench_columns, reference
from .facets import FacetPool
from .fastpath import BasisPool, fast_certify, seed_bases
from .walk import walk

__all__ = ["closing_candidates", "MAX_PIVOTS", "SEEDS", "CHUNK", "FIRST_CHUNK", "WALK_BATCH"]

#: pivots per candidate before its walk gives up (measured: walks of the benchmark's grasps
#: end in a median of a few pivots; the cap only bounds degenerate cycling).
MAX_PIVOTS = 40

#: candidates sampled for seed bases.
SEEDS = 24

#: candidates processed together (arrays that stay in cache).
CHUNK = 4096

#: size of the first chunk, whose walks supply the fast path's bases for the later ones.
FIRST_CHUNK = 512

#: walkers gathered from later chunks before their walks run together.
WALK_BATCH = 4096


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
    # seeds from a few sampled candidates: bases by NNLS, Farkas facets of pos(W')
    count = min(SEEDS, max(4, k // 64), k)  # NNLS costs ~0.1 ms: fewer for small batches
    picks = np.sort(np.random.default_rng(0).choice(k, size=count, replace=False))
    seed_targets = -edge_wrench_columns(cp[picks], cn[picks], mu, edges, c, length).mean(axis=2)
    bases, farkas = seed_bases(wp, seed_targets)
    facets = FacetPool(wp)
    facets.add(np.asarray(farkas))
    pool = BasisPool(wp)  # bases that certified candidates: the fast path's
    pool.add(np.asarray(bases))
    weights = gamma_weights(edges)
    coeff = edge_coefficients(mu, edges)
    pending: list[tuple[np.ndarray, ...]] = []  # walks not yet run: ids, cw, bases, inverses
    lo = 0
    while lo < k:
        sl = slice(lo, min(lo + (FIRST_CHUNK if lo == 0 else CHUNK), k))
        lo = sl.stop
        maps = contact_maps(cp[sl], cn[sl], c, length)  # (c, 6, 3)
        cw = small_matmul(maps.reshape(-1, 3), coeff).reshape(len(maps), 6, edges)  # edges
        alive, score = facets.screen(maps, weights, coeff)  # (a,), (a, g) float32
        target = np.argmax(score, axis=1)  # the deepest trial (the axis when no facet cuts)
        if alive.size:
            fast = pool.top()
            ok, pick = fast_certify(cw[alive], weights, fast, target, maps=maps[alive],
                                    coeff=coeff)
            result[sl.start + alive[ok]] = True
            rest = np.flatnonzero(~ok)
            pending.append((sl.start + alive[rest], cw[alive[rest]], fast.idx[pick[rest]],
                            fast.inv[pick[rest]], score[rest]))
        # walks go in batches (each walk step costs the same for one walker or many): the
        # first chunk's at once, for the bases and facets they find; later ones together
        if pending and (sl.start == 0 or lo >= k or
                        sum(len(x[0]) for x in pending) >= WALK_BATCH):
            ids, *walkers = (np.concatenate(x) for x in zip(*pending, strict=True))
            pending = []
            ok, found, used = _walk_rest(wp, *walkers, weights, max_pivots)
            result[ids[ok]] = True
            pool.add(used)
            facets.add(found)
    return result


def _walk_rest(wp: np.ndarray, cw: np.ndarray, bidx: np.ndarray, binv: np.ndarray,
               score: np.ndarray, weights: np.ndarray, max_pivots: int,
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Walks for the candidates the fast path left, from the bases it picked, and their
    certificates.

    Parameters
    ----------
    wp : (6, m) float
    cw : (a, 6, e) float
        The walkers' edge wrenches.
    bidx : (a, 6) int
        Start bases (the fast path's picks), column indices into ``wp``.
    binv : (a, 6, 6) float
        Their inverses.
    score : (a, g) float32
        The walkers' trial scores (:meth:`.facets.FacetPool.screen`).
    weights : (e, g) float
    max_pivots : int

    Returns
    -------
    ok : (a,) bool
    found : (f, 6) float
        Facets the walks proved.
    used : (r, 6) int
        The bases that certified walkers.
    """
    a = len(cw)
    ok = np.zeros(a, dtype=bool)
    used = np.zeros((0, 6), dtype=int)
    if a == 0:
        return ok, np.zeros((0, 6)), used
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # see `sane` there
        reached, basis_idx, inverse, trial, found = walk(wp, cw, weights, bidx, binv, score,
                                                         max_pivots)
    if reached.size:  # certificates: first the trial each walk reached, then all trials
        basis = wp.T[basis_idx].transpose(0, 2, 1)  # (r, 6, 6)
        gamma = cw[reached] @ weights.T[trial, :, None]  # (r, 6, 1)
        good = certify(basis, gamma, inverse)
        retry = np.flatnonzero(~good)
        if retry.size:
            good[retry] = certify(basis[retry], cw[reached[retry]] @ weights, inverse[retry])
        ok[reached] = good
        used = basis_idx[good]
    return ok, found, used
