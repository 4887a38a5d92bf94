"""Properties on seeded random grasps: the sufficient test is sound, hull and LP agree."""

from __future__ import annotations

import numpy as np
import pytest

from handlegrasp import forceclosure as fc
from handlegrasp.forceclosure.exact import lp_margin
from handlegrasp.forceclosure.wrenches import contact_wrenches

#: hull and LP must agree on grasps whose LP margin t* is at least this far from 0
#: (t* is at most 1/m ~ 0.03 for 32 wrenches).
BOUNDARY = 1e-4
#: fewest grasps per property that must be force-closure / not, so both sides are exercised.
MIN_EACH = 20
GRASPS = 150
#: grasps also run through is_force_closure(method="hull") (qhull in 6-D is the slow part).
HULL_CALLS = 30


def _random_grasps(count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray, float, int]]:
    """Contacts on random ellipsoids, normals the ellipsoid's tilted by up to ~35 degrees."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        n = int(rng.integers(4, 7))
        axes = rng.uniform(0.5, 2.0, 3)
        d = rng.normal(size=(n, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        points = d * axes
        normals = d / axes  # the ellipsoid's gradient
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        normals += rng.normal(scale=0.35, size=(n, 3))
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        out.append((points, normals, float(rng.uniform(0.2, 1.0)), n))
    return out


@pytest.fixture(scope="module")
def grasps() -> list[tuple[np.ndarray, np.ndarray, float, int, bool, float]]:
    rows = []
    for points, normals, mu, n in _random_grasps(GRASPS, 2024):
        w = contact_wrenches(points, normals, mu)
        exact = fc.is_force_closure(points, normals, mu, method="lp")
        rows.append((points, normals, mu, n, exact, lp_margin(w)))
    assert sum(r[4] for r in rows) >= MIN_EACH and sum(not r[4] for r in rows) >= MIN_EACH
    return rows


def test_sufficient_implies_lp(grasps: list) -> None:
    certified = 0
    for points, normals, mu, _, exact, _ in grasps:
        if fc.is_force_closure(points, normals, mu, method="sufficient"):
            certified += 1
            assert exact, "the sufficient test certified a grasp the LP says is not closure"
    assert certified >= MIN_EACH


def test_closing_candidates_imply_lp(grasps: list) -> None:
    # the last contact of each grasp as the single candidate for the others
    for points, normals, mu, _, exact, _ in grasps:
        ok = fc.closing_candidates(points[:-1], normals[:-1], points[-1:], normals[-1:], mu)
        assert not ok[0] or exact


def test_hull_and_lp_agree_away_from_the_boundary(grasps: list) -> None:
    checked = 0
    for i, (points, normals, mu, _, exact, margin) in enumerate(grasps):
        if abs(margin) < BOUNDARY and np.isfinite(margin):
            continue
        checked += 1
        assert (fc.epsilon_quality(points, normals, mu) > 0) == exact
        if i < HULL_CALLS:  # the same qhull facets through the public test
            assert fc.is_force_closure(points, normals, mu, method="hull") == exact
    assert checked >= 0.8 * len(grasps)


def test_lp_margin_sign_matches_the_answer(grasps: list) -> None:
    for *_, exact, margin in grasps:
        assert (margin > 0) == exact or abs(margin) < BOUNDARY
