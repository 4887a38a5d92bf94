"""Batched fast path of the n-th finger search: a few fixed bases tried on every candidate.

The given contacts' wrenches ``W'`` do not change from candidate to candidate, so a set of
bases ``B_j`` (six independent columns of ``W'`` each, ``j < J``) and their inverses ``X_j``
serve all of them (:class:`FastBases`). One product gives every candidate's target trial
wrench (the one :meth:`.facets.FacetPool.screen` found deepest inside the known facets)
against the unit rows of every ``X_j``: the basis it is least outside is picked, and if it is
inside that basis's cone the target itself is a candidate certificate. For the others every
trial (:func:`.sufficient.gamma_weights`) is tried in the picked basis at once, by linearity
(``X_j C w`` from ``X_j C``, or from the contact frame as ``(X_j M) (Q w)``). A candidate
with a trial whose coefficients are all negative is certified by Proposition 3: that trial's
``gamma = C w`` is checked again by :func:`.sufficient.certify_bounded` (the a-posteriori
bound of :func:`.sufficient.certify` on round-off and on the inverse, its per-basis part
computed once per basis), and only that says True. Candidates not certified here go on to
the walk, which starts from the basis picked here.

The bases come from the walks themselves: those with which earlier candidates were certified
(:class:`BasisPool`), the most used first, plus the NNLS seed bases (:func:`seed_bases`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..batched import max_mid, small_matmul
from ..sufficient import FARKAS_TOL, certify_bounded, inverse_bounds, target_basis

__all__ = ["FAST_BASES", "FastBases", "BasisPool", "fast_certify", "seed_bases",
           "small_matmul"]

#: most bases tried by the fast path per candidate.
FAST_BASES = 64

#: bases with a condition number above this are not used by the fast path.
_MAX_COND = 1e12


class FastBases(NamedTuple):
    """Fixed bases of ``W'`` with what the fast path needs of them (``J`` bases).

    Attributes
    ----------
    idx : (J, 6) int
        Column indices into ``wp``.
    mats, inv : (J, 6, 6) float
        The bases and their inverses (LAPACK).
    bound : (J,) float
        :func:`.sufficient.inverse_bounds`' bound on ``|B^-1|`` (only usable bases are kept).
    rows : (6, 6 J) float32
        Row ``i`` of every ``X_j``, normalised, as column ``i J + j``: the sign pattern of
        ``X_j x`` for all ``j`` in one product (float32: it only picks the basis, and
        :func:`.sufficient.certify_bounded` decides).
    """

    idx: np.ndarray
    mats: np.ndarray
    inv: np.ndarray
    bound: np.ndarray
    rows: np.ndarray

    @classmethod
    def build(cls, wp: np.ndarray, idx: np.ndarray) -> FastBases:
        """The usable bases among ``idx`` (J, 6) int of the columns of ``wp`` (6, m)."""
        idx = np.asarray(idx, dtype=int).reshape(-1, 6)
        mats = wp.T[idx].transpose(0, 2, 1)  # (J, 6, 6)
        if len(idx):
            keep = np.linalg.cond(mats) < _MAX_COND
            idx, mats = idx[keep], mats[keep]
        if not len(idx):
            return cls(idx, mats, np.zeros((0, 6, 6)), np.zeros(0), np.zeros((6, 0), np.float32))
        inv = np.linalg.inv(mats)
        good, bound = inverse_bounds(mats, inv)
        return cls.stack(idx[good], mats[good], inv[good], bound[good])

    @classmethod
    def stack(cls, idx: np.ndarray, mats: np.ndarray, inv: np.ndarray,
              bound: np.ndarray) -> FastBases:
        """Usable bases with their inverses and bounds, and the fast path's rows of them."""
        unit = inv / np.linalg.norm(inv, axis=2, keepdims=True)  # (J, 6, 6)
        rows = unit.transpose(1, 0, 2).reshape(-1, 6).T.astype(np.float32)  # (6, 6 J)
        return cls(idx, mats, inv, bound, rows)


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
        # each basis built once: (idx, mat, inverse, bound), leading axis 1; None if unusable
        self._ready: dict[tuple[int, ...], tuple[np.ndarray, ...] | None] = {}
        self._cache: tuple[list[tuple[int, ...]], FastBases] | None = None

    def add(self, bases: np.ndarray) -> None:
        """Count the bases ``(r, 6)`` int (each row's order does not matter)."""
        if len(bases) == 0:
            return
        rows, freq = np.unique(np.sort(bases, axis=1), axis=0, return_counts=True)
        for row, f in zip(rows.tolist(), freq.tolist(), strict=True):
            key = tuple(row)
            self.counts[key] = self.counts.get(key, 0) + int(f)

    def top(self, count: int = FAST_BASES) -> FastBases:
        """The most used usable bases (condition number below 1e12), at most ``count``."""
        ranked = sorted(self.counts, key=self.counts.__getitem__, reverse=True)[:count]
        if self._cache is not None and self._cache[0] == ranked:
            return self._cache[1]
        new = [key for key in ranked if key not in self._ready]
        if new:
            built = FastBases.build(self.wp, np.asarray(new, dtype=int))
            self._ready.update(dict.fromkeys(new))
            for j, key in enumerate(map(tuple, built.idx.tolist())):
                self._ready[key] = tuple(x[j:j + 1] for x in built[:4])
        parts = [b for b in (self._ready[key] for key in ranked) if b is not None]
        if parts:
            fast = FastBases.stack(*(np.concatenate([b[i] for b in parts]) for i in range(4)))
        else:
            fast = FastBases.build(self.wp, np.zeros((0, 6), dtype=int))
        self._cache = (ranked, fast)
        return fast


def fast_certify(cw: np.ndarray, weights: np.ndarray, bases: FastBases, target: np.ndarray, *,
                 maps: np.ndarray | None = None, coeff: np.ndarray | None = None,
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Candidates certified by one of the fixed bases, all at once.

    Parameters
    ----------
    cw : (k, 6, e) float
        Each candidate's edge wrenches.
    weights : (e, g) float
        Trial combinations (:func:`.sufficient.gamma_weights`); all are tried.
    bases : FastBases
        ``J`` bases.
    target : (k,) int
        Each candidate's target trial (a column of ``weights``), which picks its basis.
    maps, coeff : (k, 6, 3) and (3, e) float, optional
        The candidates' contact maps and the edge forces (``cw = maps @ coeff``,
        :func:`.wrenches.contact_maps`, :func:`.wrenches.edge_coefficients`): with them the
        trials are screened in the basis as ``(X M) (Q w)``, 3 products per coefficient instead
        of ``e``. The certificates themselves always use ``gamma = cw @ w``.

    Returns
    -------
    ok : (k,) bool
        True only where :func:`.sufficient.certify_bounded` accepts the best trial in the
        basis picked for the candidate.
    pick : (k,) int
        The basis (index into ``bases``) the target trial is least outside; -1 when ``J = 0``.
    """
    k, _, e = cw.shape
    nb = len(bases.idx)
    ok = np.zeros(k, dtype=bool)
    if nb == 0 or k == 0:
        return ok, np.full(k, -1)
    # the target wrench against the unit rows of every inverse: its worst coefficient per
    # basis, (k, J); a negative one is a candidate certificate for the target itself
    gamma = cw @ weights.T[target, :, None]  # (k, 6, 1)
    worst = max_mid(small_matmul(gamma[:, :, 0].astype(np.float32), bases.rows).reshape(k, 6, nb))
    pick = np.argmin(worst, axis=1)
    hit = np.flatnonzero(worst[np.arange(k), pick] < 0.0)
    if hit.size:
        j = pick[hit]
        ok[hit] = certify_bounded(bases.mats[j], gamma[hit], bases.inv[j], bases.bound[j])
    # the others: every trial in the picked basis (by linearity, from the edges' coefficients)
    rest = np.flatnonzero(~ok)
    if rest.size:
        sub = None if maps is None or coeff is None else (maps[rest], coeff)
        ok[rest] = _all_trials(cw[rest], weights, bases, pick[rest], sub)
    return ok, pick


def _all_trials(cw: np.ndarray, weights: np.ndarray, bases: FastBases, pick: np.ndarray,
                frames: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
    """(k,) bool: some trial of candidate ``i`` certified in basis ``pick[i]``; ``frames`` is
    ``(maps, coeff)`` or None (see :func:`fast_certify`)."""
    k, _, e = cw.shape
    ok = np.zeros(k, dtype=bool)
    if frames is None:  # by linearity, from the edges' coefficients
        edge_beta = bases.inv[pick] @ cw  # (k, 6, e)
        beta = small_matmul(edge_beta.reshape(-1, e), weights).reshape(k, 6, -1)
    else:  # from the contact frame: X M (k, 6, 3) times the trial forces Q w (3, g)
        maps, coeff = frames
        beta = small_matmul((bases.inv[pick] @ maps).reshape(-1, 3), coeff @ weights)
        beta = beta.reshape(k, 6, -1)
    worst = max_mid(beta)  # (k, g): < 0 is a candidate certificate
    best = np.argmin(worst, axis=1)
    hit = np.flatnonzero(worst[np.arange(k), best] < 0.0)
    if hit.size:
        j = pick[hit]
        gamma = cw[hit] @ weights.T[best[hit], :, None]  # (r, 6, 1)
        ok[hit] = certify_bounded(bases.mats[j], gamma, bases.inv[j], bases.bound[j])
    return ok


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
