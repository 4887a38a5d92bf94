"""Force-closure tests on known grasps: the three methods, epsilon, cones, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from handlegrasp import forceclosure as fc
from handlegrasp.errors import HandleGraspError, InputError

#: cone edges must make the friction angle with -n to this many radians.
ANGLE_TOL = 1e-12
#: edge forces are unit vectors to this tolerance.
UNIT_TOL = 1e-12
#: epsilon computed in two equivalent frames agrees to this.
EPS_TOL = 1e-9

METHODS = ("sufficient", "hull", "lp")

# a regular tetrahedron's vertices on the unit sphere: four well-spread contacts
TETRA = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float) / np.sqrt(3.0)


def _polar_ring(n: int, polar: float, radius: float = 1.0) -> np.ndarray:
    """n points on a sphere at polar angle ``polar`` from +z, evenly spread in azimuth."""
    az = 2 * np.pi * np.arange(n) / n
    return radius * np.stack([np.sin(polar) * np.cos(az), np.sin(polar) * np.sin(az),
                              np.full(n, np.cos(polar))], axis=1)


@pytest.mark.parametrize("method", METHODS)
def test_tetrahedral_sphere_grasp_is_force_closure(method: str) -> None:
    assert fc.is_force_closure(TETRA, TETRA, 0.5, method=method)


def test_sphere_grasp_has_positive_epsilon_growing_with_mu() -> None:
    eps = [fc.epsilon_quality(TETRA, TETRA, mu) for mu in (0.3, 0.5, 1.0)]
    assert 0.0 < eps[0] < eps[1] < eps[2] <= 1.0


@pytest.mark.parametrize("method", METHODS)
def test_all_contacts_on_one_face_is_not_force_closure(method: str) -> None:
    rng = np.random.default_rng(3)
    points = np.column_stack([rng.uniform(-1, 1, (6, 2)), np.zeros(6)])
    normals = np.tile([0.0, 0.0, 1.0], (6, 1))
    assert not fc.is_force_closure(points, normals, 1.0, method=method)
    assert fc.epsilon_quality(points, normals, 1.0) == 0.0


@pytest.mark.parametrize("method", METHODS)
def test_collinear_contacts_are_not_force_closure(method: str) -> None:
    # four contacts on the x axis of a cylinder, pinched from alternating sides: nothing
    # resists a torque about the x axis (every force line meets it)
    points = np.array([[x, 0.0, 0.0] for x in (-1.5, -0.5, 0.5, 1.5)])
    normals = np.array([[0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    assert not fc.is_force_closure(points, normals, 1.0, method=method)
    assert fc.epsilon_quality(points, normals, 1.0) == 0.0


@pytest.mark.parametrize("method", METHODS)
def test_three_contacts_on_a_cap_need_friction(method: str) -> None:
    # three contacts 60 degrees from the pole: their normals all lean up, so with
    # mu < tan(30 deg) no contact force has an upward component and nothing resists +z
    cap = _polar_ring(3, np.pi / 3)
    assert not fc.is_force_closure(cap, cap, 0.2, method=method)
    assert fc.epsilon_quality(cap, cap, 0.2) == 0.0
    # Proposition 3 needs three non-aligned contacts besides the n-th one, so the paper's
    # test only certifies n >= 4; the exact tests see that more friction closes the cap
    assert fc.is_force_closure(cap, cap, 1.5, method=method) == (method != "sufficient")
    # a fourth contact at the opposite pole closes it even with little friction
    four = np.vstack([cap, [0.0, 0.0, -1.0]])
    assert fc.is_force_closure(four, four, 0.2, method=method)


def test_two_contacts_are_never_force_closure() -> None:
    points = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    for method in METHODS:
        assert not fc.is_force_closure(points, points, 5.0, method=method)


@pytest.mark.parametrize("method", METHODS)
def test_answer_independent_of_frame_units_and_reference(method: str) -> None:
    rng = np.random.default_rng(7)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    points = 250.0 * TETRA @ q.T + np.array([10.0, -3.0, 4.0])
    normals = TETRA @ q.T
    assert fc.is_force_closure(points, normals, 0.5, method=method)
    assert fc.is_force_closure(points, normals, 0.5, method=method, center=np.zeros(3),
                               scale=1e-3)
    cap = _polar_ring(3, np.pi / 3)
    assert not fc.is_force_closure(1e3 * cap @ q.T, cap @ q.T, 0.2, method=method)


def test_epsilon_invariant_under_translation_and_scaling() -> None:
    # (not under rotation: the pyramid's edges turn with the tangent frames, not the object)
    e0 = fc.epsilon_quality(TETRA, TETRA, 0.5)
    e1 = fc.epsilon_quality(40.0 * TETRA + np.array([5.0, -2.0, 9.0]), TETRA, 0.5)
    assert e1 == pytest.approx(e0, abs=EPS_TOL)


@pytest.mark.parametrize("mu,edges", [(0.2, 3), (0.5, 8), (1.0, 16)])
def test_friction_cone_edges_lie_on_the_cone(mu: float, edges: int) -> None:
    rng = np.random.default_rng(edges)
    normals = rng.normal(size=(20, 3))
    normals[0] = [0, 0, -1.0]  # the frame's branch point
    unit = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    cone = fc.friction_cone(normals, mu, edges)
    assert cone.shape == (20, edges, 3)
    assert np.allclose(np.linalg.norm(cone, axis=2), 1.0, atol=UNIT_TOL)
    angle = np.arccos(np.clip(np.einsum("nej,nj->ne", cone, -unit), -1, 1))
    assert np.allclose(angle, np.arctan(mu), atol=ANGLE_TOL)
    # evenly spread around the axis: consecutive edges all equally far apart
    gaps = np.linalg.norm(cone - np.roll(cone, 1, axis=1), axis=2)
    assert np.allclose(gaps, gaps[:, :1], atol=1e-12)


def test_closing_candidates_on_a_sphere_match_lp() -> None:
    rng = np.random.default_rng(5)
    given = TETRA[:3]
    cand = rng.normal(size=(300, 3))
    cand /= np.linalg.norm(cand, axis=1, keepdims=True)
    ok = fc.closing_candidates(given, given, cand, cand, 0.5)
    assert ok.shape == (300,) and ok.dtype == bool
    exact = np.array([fc.is_force_closure(np.vstack([given, c]), np.vstack([given, c]), 0.5,
                                          method="lp") for c in cand])
    assert not np.any(ok & ~exact)  # sound
    assert np.count_nonzero(ok & exact) >= 0.9 * np.count_nonzero(exact) > 0
    assert ok[np.argmax(cand @ -TETRA[:3].sum(axis=0))]  # the antipode of the three closes


def test_closing_candidates_empty_and_degenerate() -> None:
    cand = np.zeros((0, 3))
    assert fc.closing_candidates(TETRA[:3], TETRA[:3], cand, cand, 0.5).shape == (0,)
    one = TETRA[:1]  # a single given contact has rank < 6: nothing can be certified
    assert not np.any(fc.closing_candidates(one, one, TETRA, TETRA, 0.5))


@pytest.mark.parametrize("kwargs,needle", [
    ({"mu": 0.0}, "mu"),
    ({"mu": -1.0}, "mu"),
    ({"mu": float("nan")}, "mu"),
    ({"edges": 2}, "edges"),
    ({"method": "qhull"}, "'sufficient', 'hull' or 'lp'"),
    ({"normals": np.zeros((4, 3))}, "non-zero"),
    ({"normals": TETRA[:3]}, "same shape"),
    ({"points": np.full((4, 3), np.nan)}, "non-finite"),
    ({"points": TETRA[:, :2]}, "(n, 3)"),
])
def test_bad_input_raises_with_reason(kwargs: dict, needle: str) -> None:
    args = {"points": TETRA, "normals": TETRA, "mu": 0.5} | kwargs
    with pytest.raises(InputError, match=None) as info:
        fc.is_force_closure(**args)
    assert needle in str(info.value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, HandleGraspError)


def test_bad_candidates_and_cone_input_raise() -> None:
    with pytest.raises(InputError, match="cand_points"):
        fc.closing_candidates(TETRA, TETRA, TETRA, TETRA[:2], 0.5)
    with pytest.raises(InputError, match="mu"):
        fc.friction_cone(TETRA, 0.0, 8)
    with pytest.raises(InputError, match="non-zero"):
        fc.epsilon_quality(TETRA, np.zeros((4, 3)), 0.5)


def test_task_quality_prefers_a_finger_under_the_part() -> None:
    # a bar along x held by four fingers at x = +-0.05: on top and bottom (a pinch across
    # gravity) or on the two sides (held up by friction alone)
    x = np.array([-0.05, 0.05, -0.05, 0.05])
    vertical = np.column_stack([x, np.zeros(4), [0.015, 0.015, -0.015, -0.015]])
    v_normals = np.array([[0, 0, 1], [0, 0, 1], [0, 0, -1], [0, 0, -1]], float)
    sideways = np.column_stack([x, [0.015, 0.015, -0.015, -0.015], np.zeros(4)])
    s_normals = np.array([[0, 1, 0], [0, 1, 0], [0, -1, 0], [0, -1, 0]], float)
    down = np.array([0.0, 0.0, -9.81])
    q_vertical = fc.task_quality(vertical, v_normals, 0.5, down, center=np.zeros(3))
    q_sideways = fc.task_quality(sideways, s_normals, 0.5, down, center=np.zeros(3))
    assert q_vertical > 1.25 * q_sideways > 0  # measured 0.447 vs 0.298 at mu 0.5
    # with the bar turned so that gravity is along y the roles swap
    side = np.array([0.0, -1.0, 0.0])
    assert fc.task_quality(sideways, s_normals, 0.5, side) > fc.task_quality(
        vertical, v_normals, 0.5, side)
    cap = _polar_ring(3, np.pi / 3)  # not force-closure at mu 0.2 (see above)
    assert fc.task_quality(cap, cap, 0.2, down) == 0.0
    with pytest.raises(InputError, match="gravity"):
        fc.task_quality(vertical, v_normals, 0.5, np.zeros(3))
