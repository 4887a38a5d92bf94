"""The n-th finger search's facet screen (forceclosure/_search/facets.py) and batched helpers.

A screened-out candidate must be one no trial wrench could ever certify (checked with NNLS on
the given wrenches), facets must be proven Farkas directions, and the scores must be the plain
``min_y y . gamma_s``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import nnls

from handlegrasp.forceclosure._search.facets import (
    MAX_FACETS,
    SCORE_TOL,
    UNSCORED,
    FacetPool,
    _far,
)
from handlegrasp.forceclosure.batched import max_mid, min_mid, small_matmul, wide_matmul
from handlegrasp.forceclosure.sufficient import FARKAS_TOL, gamma_weights, target_basis
from handlegrasp.forceclosure.wrenches import (
    contact_maps,
    edge_coefficients,
    edge_wrench_columns,
    reference,
)

#: float64 helpers agree with plain numpy to this (relative to the operands' size ~1).
EXACT = 1e-12
#: float32 scores agree with float64 ones to this.
SCORE32 = 1e-5
#: an NNLS residual (relative) above this means the target is outside pos(W').
NNLS_OUTSIDE = 1e-9
#: screened-out candidates whose every trial is checked with NNLS.
DROPPED_CHECKS = 15
CANDIDATES = 400


def _setup(n: int, edges: int, mu: float, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    axes = rng.uniform(0.5, 2.0, 3)

    def contacts(k: int) -> tuple[np.ndarray, np.ndarray]:
        d = rng.normal(size=(k, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        nrm = d / axes + rng.normal(scale=0.35, size=(k, 3)) / np.linalg.norm(d / axes, axis=1,
                                                                             keepdims=True)
        return d * axes, nrm / np.linalg.norm(nrm, axis=1, keepdims=True)

    p, nrm = contacts(n - 1)
    cp, cn = contacts(CANDIDATES)
    c, length = reference(p)
    wp = edge_wrench_columns(p, nrm, mu, edges, c, length).transpose(1, 0, 2).reshape(6, -1)
    cw = edge_wrench_columns(cp, cn, mu, edges, c, length)
    pool = FacetPool(wp)
    # Farkas directions of the candidates' axis targets (as the seeds and walks find them)
    pool.add(np.asarray([y for y in (target_basis(wp, -x.mean(axis=1))[1] for x in cw)
                         if y is not None]).reshape(-1, 6))
    return {"wp": wp, "cw": cw, "maps": contact_maps(cp, cn, c, length), "pool": pool,
            "weights": gamma_weights(edges),
            "coeff": edge_coefficients(mu, edges)}


@pytest.fixture(scope="module", params=[(4, 8, 0.5, 1), (5, 16, 0.4, 2), (6, 8, 0.8, 2)])
def setup(request: pytest.FixtureRequest) -> dict:
    return _setup(*request.param)


def test_pool_keeps_only_new_proven_facets(setup: dict) -> None:
    pool, wp = setup["pool"], setup["wp"]
    assert 0 < len(pool) <= MAX_FACETS
    assert np.all(pool.y @ wp <= FARKAS_TOL)
    assert np.allclose(np.linalg.norm(pool.y, axis=1), 1.0)
    before = len(pool)
    pool.add(pool.y[:3] * 2.0)  # the same facets, scaled: not new
    inside = -wp[:, :1].T  # y = -w has y . w = -|w|^2 < 0 on w, but not on every column
    pool.add(inside if np.max(inside @ wp) > FARKAS_TOL else np.zeros((0, 6)))
    assert len(pool) == before


def test_screened_out_candidates_have_no_certifiable_trial(setup: dict) -> None:
    pool, cw, w, wp = setup["pool"], setup["cw"], setup["weights"], setup["wp"]
    keep, score = pool.screen(setup["maps"], w, setup["coeff"])
    dropped = np.setdiff1d(np.arange(len(cw)), keep)
    assert dropped.size > 0 and keep.size > 0
    # exact rejection: no kept candidate has every edge on the far side of a pool facet
    far = np.einsum("fa,kae->kfe", pool.y, cw).max(axis=2) <= FARKAS_TOL
    assert not np.any(far[keep])
    for i in dropped[:DROPPED_CHECKS]:
        for gamma in (cw[i] @ w).T:  # every trial: -gamma outside pos(W')
            _, res = nnls(wp, -gamma)
            assert res > NNLS_OUTSIDE * np.linalg.norm(gamma)
    assert np.all(np.max(score, axis=1) >= -SCORE_TOL)


def test_scores_are_the_least_facet_product(setup: dict) -> None:
    pool, cw, w = setup["pool"], setup["cw"], setup["weights"]
    keep, score = pool.screen(setup["maps"], w, setup["coeff"])
    exact = np.einsum("fa,kag->kfg", pool.y, cw[keep] @ w).min(axis=1)  # (a, g)
    scored = score != UNSCORED
    assert np.allclose(score[scored], exact[scored], atol=SCORE32)
    # a trial is left unscored only when a first-pass trial already scored >= 0
    lazy = ~np.all(scored, axis=1)
    assert np.all(np.max(score[lazy], axis=1) >= 0.0)


def test_an_empty_pool_keeps_every_candidate_unrefuted() -> None:
    case = _setup(6, 8, 0.8, 3)  # every axis target lies in pos(W'): NNLS proves no facet
    assert len(case["pool"]) == 0
    keep, score = case["pool"].screen(case["maps"], case["weights"], case["coeff"])
    assert np.array_equal(keep, np.arange(CANDIDATES)) and np.all(score == np.inf)


@pytest.mark.parametrize("edges", [3, 8, 12, 16])
@pytest.mark.parametrize("mu", [0.2, 1.0])
def test_far_side_bounds_match_the_products(edges: int, mu: float) -> None:
    rng = np.random.default_rng(edges)
    coeff = edge_coefficients(mu, edges)
    z = rng.normal(size=(9, 3, 700)) * np.array([1.0, 1.0, 3.0])[None, :, None]
    want = np.max(coeff.T @ z, axis=1) <= FARKAS_TOL
    assert want.any() and not want.all()
    assert np.array_equal(_far(z, coeff), want)
    assert np.array_equal(_far(z, coeff[:, ::-1].copy()), want)  # edge order does not matter


@pytest.mark.parametrize("rows", [1, 63, 64, 1000])
def test_blocked_products_and_reductions_match_numpy(rows: int) -> None:
    rng = np.random.default_rng(rows)
    a, b = rng.normal(size=(rows, 6)), rng.normal(size=(6, 17))
    assert np.allclose(small_matmul(a, b), a @ b, atol=EXACT)
    wide = rng.normal(size=(6, rows * 40))
    assert np.allclose(wide_matmul(b.T, wide), b.T @ wide, atol=EXACT)
    x = rng.normal(size=(rows, 5, 7))
    assert np.array_equal(max_mid(x), x.max(axis=1))
    assert np.array_equal(min_mid(x), x.min(axis=1))
