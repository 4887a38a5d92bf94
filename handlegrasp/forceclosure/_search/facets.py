"""Proven facets of ``pos(W')``: they reject n-th finger candidates and score their trials.

A unit ``y`` with ``y . w <= FARKAS_TOL`` for every given wrench ``w`` (a Farkas direction; the
NNLS seeds and blocked walks find them) separates ``pos(W')`` from every candidate whose edge
wrenches ``c`` all have ``y . c <= FARKAS_TOL``: then every wrench of the grasp lies in one
closed half-space (up to the tolerance), so the grasp is not force-closure. Rejection only ever
says False, so a wrongly kept candidate costs time and a wrongly rejected one at most recall
on a knife-edge grasp, never soundness.

The same facets score a candidate's trial wrenches ``gamma_s`` (``min_y y . gamma_s``):
``-gamma_s`` can lie in ``pos(W')`` only if its score is >= 0, so a candidate whose trials all
score negative can never be certified (by any basis) and is dropped, and the best-scored trial
(deepest inside the known facets) is the target the fast path and the walk aim at first.

:meth:`FacetPool.screen` does both in two stages. The pool is kept sorted by how many
candidates each facet rejected (a few reject most: on the benchmark's grasps the best four
facets reject over half of all candidates), and the first ``STAGE`` facets are applied to
every candidate; the survivors meet all facets. Everything is computed in the candidates'
contact frames: a contact's wrenches are ``M q`` (``M`` its (6, 3) map, ``q`` a force in
its frame), so ``y . (M q) = z . q`` with ``z = M^T y``, three numbers per facet and
candidate, after which an edge or a trial costs three products. Trials are scored in two
passes (the axis, edges and edge midpoints first; all of them only where none of those
scores >= 0).
"""

from __future__ import annotations

import numpy as np

from ..batched import SERIAL_FLOPS, small_matmul, wide_matmul
from ..sufficient import FARKAS_TOL

__all__ = ["MAX_FACETS", "STAGE", "SCORE_TOL", "FacetPool"]

#: most facets kept.
MAX_FACETS = 64

#: facets applied to every candidate (the rest only to those that survive these).
STAGE = 4

#: a trial wrench is refuted by a facet y when y . gamma < -SCORE_TOL (unit-size wrenches;
#: float32 scores, so well above their round-off).
SCORE_TOL = 1e-5

#: trials scored first: the axis and ``COARSE`` per edge (the edges, then the midpoints of
#: adjacent ones); the rest only for candidates none of these suits.
COARSE = 2

#: the score of a trial left unscored (see :func:`_two_pass`).
UNSCORED = np.float32(-SCORE_TOL / 2)

#: two facets are the same when their unit normals' fingerprints agree to this many digits.
_DIGITS = 9


class FacetPool:
    """Proven facets ``y`` (unit, ``y . w <= FARKAS_TOL`` on the given wrenches), by use.

    Parameters
    ----------
    wp : (6, m) float
        The given wrenches as columns; facets are checked against them when added.
    """

    def __init__(self, wp: np.ndarray) -> None:
        self.wp = wp
        self.y = np.zeros((0, 6))
        self.hits = np.zeros(0, dtype=np.int64)
        self._hash = np.random.default_rng(1).normal(size=6)
        self._seen: set[float] = set()

    def __len__(self) -> int:
        return len(self.y)

    def add(self, facets: np.ndarray) -> None:
        """Add the proven ones among ``facets`` (f, 6) not yet known, up to ``MAX_FACETS``."""
        y = np.asarray(facets, dtype=float).reshape(-1, 6)
        if not len(y) or len(self.y) >= MAX_FACETS:
            return
        y = y / np.linalg.norm(y, axis=1, keepdims=True)
        y = y[np.max(y @ self.wp, axis=1) <= FARKAS_TOL]
        key = np.round(y @ self._hash, _DIGITS)
        _, first = np.unique(key, return_index=True)
        fresh = [i for i in np.sort(first) if key[i] not in self._seen]
        fresh = fresh[: MAX_FACETS - len(self.y)]
        self._seen.update(key[fresh].tolist())
        self.y = np.vstack([self.y, y[fresh]])
        self.hits = np.concatenate([self.hits, np.zeros(len(fresh), dtype=np.int64)])

    def screen(self, maps: np.ndarray, weights: np.ndarray, coeff: np.ndarray,
               ) -> tuple[np.ndarray, np.ndarray]:
        """The candidates that some trial could still certify, and their trial scores.

        Counts each facet's rejections and re-sorts the pool by them. A candidate's wrenches
        are ``M q`` for its map ``M`` (:func:`.wrenches.contact_maps`) and forces ``q`` in its
        contact frame, so ``y . (M q) = z . q`` with ``z = M^T y``: three numbers per facet
        and candidate, after which an edge or a trial costs 3 products.

        Parameters
        ----------
        maps : (k, 6, 3) float
            Each candidate's map from contact-frame forces to wrenches.
        weights : (e, g) float
            Trial combinations (:func:`.sufficient.gamma_weights`).
        coeff : (3, e) float
            The edge forces in the contact frame (:func:`.wrenches.edge_coefficients`).

        Returns
        -------
        idx : (a,) int
            Candidates not rejected by a facet and with a trial scored >= ``-SCORE_TOL``.
        score : (a, g) float32
            Their trials' least ``y . gamma_s`` over the pool (``+inf`` when it is empty).
        """
        k, g = len(maps), weights.shape[1]
        idx = np.arange(k)
        if not len(self.y) or k == 0:
            return idx, np.full((k, g), np.inf, dtype=np.float32)
        cols = maps.transpose(1, 2, 0).reshape(6, -1)  # (6, 3 k), candidate-minor
        first = wide_matmul(self.y[:STAGE], cols).reshape(-1, 3, k)
        out = _far(first, coeff)  # (f, k): every edge on the far side
        self.hits[:STAGE] += np.count_nonzero(out, axis=1)
        idx = idx[~np.any(out, axis=0)]
        score = np.zeros((0, g), dtype=np.float32)
        if idx.size:  # every facet on the survivors
            sub = cols.reshape(6, 3, k)[:, :, idx].reshape(6, -1)
            z = wide_matmul(self.y, sub).reshape(len(self.y), 3, idx.size)  # (F, 3, s)
            far = _far(z, coeff)
            self.hits += np.count_nonzero(far, axis=1)
            live = ~np.any(far, axis=0)
            idx = idx[live]
            if idx.size:
                score = _two_pass(z[:, :, live], weights, coeff)
        order = np.argsort(-self.hits, kind="stable")
        self.y, self.hits = self.y[order], self.hits[order]
        keep = np.max(score, axis=1) >= -SCORE_TOL
        return idx[keep], score[keep]


def _far(z: np.ndarray, coeff: np.ndarray) -> np.ndarray:
    """``(F, s)`` bool: ``max_j z . q_j <= FARKAS_TOL`` over the edges ``q_j`` (columns of
    ``coeff``) for ``z`` (F, 3, s).

    The edges lie on a circle, ``q_j = (r cos a_j, r sin a_j, -h)``, so with ``rho = |z_12|``
    the max lies between ``r rho cos(gap / 2) - h z_3`` (``gap`` the widest angle between
    neighbouring edges) and ``r rho - h z_3``: only pairs between the bounds take the ``e``
    products (measured: faster above 8 edges). Edges off a common circle take them all.
    """
    r = np.hypot(coeff[0], coeff[1])
    if coeff.shape[1] <= 8 or not (np.allclose(r, r[0]) and np.allclose(coeff[2], coeff[2, 0])):
        return np.max(coeff.T @ z, axis=1) <= FARKAS_TOL
    a = np.sort(np.arctan2(coeff[1], coeff[0]))
    gap = float(np.max(np.diff(np.r_[a, a[0] + 2.0 * np.pi])))
    base = coeff[2, 0] * z[:, 2]
    rho = np.sqrt(z[:, 0] ** 2 + z[:, 1] ** 2) * r[0]
    far = base + rho <= FARKAS_TOL
    unsure = ~far & (base + rho * np.cos(gap / 2.0) <= FARKAS_TOL) if gap < np.pi else ~far
    fi, si = np.nonzero(unsure)
    if fi.size:
        far[fi, si] = np.max(small_matmul(z[fi, :, si], coeff), axis=1) <= FARKAS_TOL
    return far


def _two_pass(z: np.ndarray, weights: np.ndarray, coeff: np.ndarray) -> np.ndarray:
    """``(s, g)`` float32 trial scores: first the ``COARSE`` trials of every candidate; all of
    them only where none of those scores >= 0. Elsewhere the others stay unscored, as
    ``UNSCORED`` (not refuted, but below every coarse trial that is not refuted either)."""
    g = weights.shape[1]
    c = min(g, 1 + COARSE * weights.shape[0])
    score = np.full((z.shape[2], g), UNSCORED, dtype=np.float32)
    score[:, :c] = _scores(z, weights[:, :c], coeff)
    redo = np.flatnonzero(np.max(score[:, :c], axis=1) < 0.0)
    if redo.size and c < g:
        score[redo] = _scores(z[:, :, redo], weights, coeff)
    return score


def _scores(z: np.ndarray, weights: np.ndarray, coeff: np.ndarray) -> np.ndarray:
    """``(s, g)`` float32: each trial's least ``y . gamma`` over the facets, from their
    ``z = M^T y`` (F, 3, s) of :meth:`FacetPool.screen`. One facet at a time into a buffer
    that stays in cache, candidate-minor so that the running minimum runs over contiguous
    rows."""
    nf, _, s = z.shape
    z = z.astype(np.float32)
    qt = np.ascontiguousarray((coeff @ weights).T, dtype=np.float32)  # (g, 3): trial forces
    step = max(64, SERIAL_FLOPS // (3 * len(qt)))  # each product on one thread
    parts = []
    for lo in range(0, s, step):  # candidate blocks whose buffers stay in cache
        zb = z[:, :, lo:lo + step].copy()
        part = qt @ zb[0]  # (g, b)
        buf = np.empty_like(part)
        for f in range(1, nf):
            np.matmul(qt, zb[f], out=buf)
            np.minimum(part, buf, out=part)
        parts.append(part.T)
    return np.concatenate(parts)
