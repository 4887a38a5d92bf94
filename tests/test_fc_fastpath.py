"""The n-th finger search's batched fast path (forceclosure/_search/fastpath.py) on seeded grasps.

Every True of :func:`fast_certify` must be a Proposition 3 certificate that an independent
check (a fresh LAPACK inverse through ``certify``, and the strict LP on the whole grasp) accepts;
the bases it keeps must be usable and its picks must be the bases the target is least outside.
"""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.forceclosure import ellipsoid_contacts
from handlegrasp.forceclosure._search.fastpath import BasisPool, FastBases, fast_certify, seed_bases
from handlegrasp.forceclosure.exact import lp_test
from handlegrasp.forceclosure.sufficient import FARKAS_TOL, certify, gamma_weights, target_basis
from handlegrasp.forceclosure.wrenches import (
    contact_maps,
    contact_wrenches,
    edge_coefficients,
    edge_wrench_columns,
    reference,
)

#: given sets x candidates per configuration.
SETS = 4
CANDIDATES = 150
#: of the candidates that ``certify`` accepts in the basis the fast path picked (every trial),
#: the fast path itself (the target, then the best trial only) must accept at least this share.
AGREEMENT = 0.95
#: fewest candidates the fast path must certify over all sets (so the checks are exercised).
MIN_CERTIFIED = 100
#: certified candidates per case also checked by the (slow) strict LP.
LP_CHECKS = 40
#: ``|B^-1|_2`` must not exceed the kept bound by more than this (relative) round-off.
BOUND_TOL = 1e-12
#: a basis made singular by a repeated column has a condition number far above the cut.
SINGULAR_COND = 1e15


def _case(n: int, edges: int, mu: float, seed: int) -> dict:
    """Given contacts, their wrenches, candidates' edge wrenches and NNLS bases for them."""
    rng = np.random.default_rng(seed)
    axes = rng.uniform(0.5, 2.0, 3)
    p, nrm = ellipsoid_contacts(n - 1, rng, axes)
    cp, cn = ellipsoid_contacts(CANDIDATES, rng, axes)
    c, length = reference(p)
    wp = edge_wrench_columns(p, nrm, mu, edges, c, length).transpose(1, 0, 2).reshape(6, -1)
    cw = edge_wrench_columns(cp, cn, mu, edges, c, length)
    # bases from NNLS on every candidate's axis target: the fast path's pool
    bases = [b for b in (target_basis(wp, -x.mean(axis=1))[0] for x in cw) if b is not None]
    pool = BasisPool(wp)
    pool.add(np.asarray(bases, dtype=int).reshape(-1, 6))
    return {"p": p, "nrm": nrm, "cp": cp, "cn": cn, "wp": wp, "cw": cw, "mu": mu,
            "edges": edges, "fast": pool.top(64), "weights": gamma_weights(edges)}


CASES = [(n, e, mu, 100 * i + n) for n, e in ((4, 8), (5, 16), (6, 8))
         for i, mu in enumerate((0.4, 0.7, 1.0, 0.5)[:SETS])]


@pytest.fixture(scope="module")
def cases() -> list[dict]:
    return [_case(*args) for args in CASES]


def _run(case: dict, target: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    if target is None:
        target = np.zeros(len(case["cw"]), dtype=int)  # the axis
    return fast_certify(case["cw"], case["weights"], case["fast"], target)


def test_fast_certify_agrees_with_certify(cases: list[dict]) -> None:
    certified = 0
    for case in cases:
        ok, pick = _run(case)
        trials = case["cw"] @ case["weights"]  # (k, 6, g)
        fast = case["fast"]
        # certify from scratch (fresh LAPACK inverse) over every trial in the picked basis
        again = certify(fast.mats[pick], trials)
        assert not np.any(ok & ~again), "fast path said True where certify says no"
        if again.any():
            assert ok[again].mean() >= AGREEMENT
        certified += int(ok.sum())
    assert certified >= MIN_CERTIFIED


def test_contact_frame_screening_finds_the_same_certificates(cases: list[dict]) -> None:
    for case in cases:
        ok, pick = _run(case)
        c, length = reference(case["p"])
        maps = contact_maps(case["cp"], case["cn"], c, length)
        coeff = edge_coefficients(case["mu"], case["edges"])
        assert np.allclose(maps @ coeff, case["cw"], atol=BOUND_TOL)
        ok2, pick2 = fast_certify(case["cw"], case["weights"], case["fast"],
                                  np.zeros(len(ok), dtype=int), maps=maps, coeff=coeff)
        assert np.array_equal(pick, pick2)
        assert np.sum(ok != ok2) <= (1.0 - AGREEMENT) * max(ok.sum(), 1)


def test_fast_certify_never_true_where_the_lp_says_not_closure(cases: list[dict]) -> None:
    checked = 0
    for case in cases:
        ok, _ = _run(case)
        for j in np.flatnonzero(ok)[:LP_CHECKS]:
            pts = np.vstack([case["p"], case["cp"][j]])
            nrm = np.vstack([case["nrm"], case["cn"][j]])
            w = contact_wrenches(pts, nrm, case["mu"], edges=case["edges"])
            assert lp_test(w), "fast path certified a grasp the strict LP says is not closure"
            checked += 1
    assert checked >= MIN_CERTIFIED


def test_pick_is_the_basis_the_target_is_least_outside(cases: list[dict]) -> None:
    rng = np.random.default_rng(5)
    for case in cases:
        g = case["weights"].shape[1]
        target = rng.integers(0, g, len(case["cw"]))
        _, pick = _run(case, target)
        gamma = case["cw"] @ case["weights"][:, target].T[:, :, None]  # (k, 6, 1)
        beta = np.einsum("jab,kbc->kja", case["fast"].inv, gamma)  # (k, J, 6)
        unit = beta / np.linalg.norm(case["fast"].inv, axis=2)[None]  # rows normalised
        worst = unit.max(axis=2)  # (k, J)
        chosen = worst[np.arange(len(pick)), pick]
        # float32 selection: the pick is the best basis up to float32 round-off
        assert np.all(chosen <= worst.min(axis=1) + 1e-5)


def test_kept_bases_are_usable_and_bounded(cases: list[dict]) -> None:
    for case in cases:
        fast = case["fast"]
        assert len(fast.idx) > 0
        assert np.allclose(fast.mats, case["wp"].T[fast.idx].transpose(0, 2, 1))
        norm2 = np.linalg.norm(np.linalg.inv(fast.mats), ord=2, axis=(1, 2))
        assert np.all(norm2 <= fast.bound * (1 + BOUND_TOL))
    wp = cases[0]["wp"]
    good = cases[0]["fast"].idx[0]
    singular = np.array([good[0], good[0], *good[2:]])  # a repeated column
    built = FastBases.build(wp, np.stack([good, singular]))
    assert np.linalg.cond(wp[:, singular]) > SINGULAR_COND
    assert built.idx.tolist() == [good.tolist()]


def test_basis_pool_counts_bases_whatever_their_column_order(cases: list[dict]) -> None:
    case = cases[0]
    a, b = np.sort(case["fast"].idx[:2], axis=1)
    pool = BasisPool(case["wp"])
    pool.add(np.stack([a, a[::-1], b]))
    assert pool.counts[tuple(a.tolist())] == 2
    assert pool.top(1).idx.tolist() == [a.tolist()]
    pool.add(np.stack([b, b[::-1], b]))
    assert pool.top(1).idx.tolist() == [b.tolist()]
    assert len(pool.top(2).idx) == 2


def test_seed_bases_hold_their_targets_or_prove_facets(cases: list[dict]) -> None:
    for case in cases[:3]:
        targets = -case["cw"][:20].mean(axis=2)
        bases, farkas = seed_bases(case["wp"], targets)
        for idx in bases:
            beta = np.linalg.lstsq(case["wp"][:, idx], targets.T, rcond=None)[0]
            assert np.any(np.all(beta >= -BOUND_TOL, axis=0)) or len(bases) == 1
        for y in farkas:
            assert np.max(y @ case["wp"]) <= FARKAS_TOL
            assert np.any(targets @ y > 0)


def test_no_bases_certify_nothing() -> None:
    case = _case(5, 8, 0.5, 3)
    empty = FastBases.build(case["wp"], np.zeros((0, 6), dtype=int))
    ok, pick = fast_certify(case["cw"], case["weights"], empty, np.zeros(CANDIDATES, int))
    assert not ok.any() and np.all(pick == -1)
