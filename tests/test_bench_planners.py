"""Benchmark planners and the trial's geometry helpers, on real meshes (a synthetic mug)."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.corpora import get_corpus
from benchmarks.errors import BenchError
from benchmarks.placement import closest_faces, handle_contact_rate, perturb_hand
from benchmarks.planners import PLANNERS, Budget, get_planner, planner_names
from benchmarks.trial import trial_seed
from envs.examples import box, box_pinch
from handlegrasp import forceclosure as fc
from handlegrasp.geometry import closest_point, line_crossings

FINGERS = 4
MU = 0.5
ON_SURFACE = 1e-9  # m: a sampled or projected point lies on a face, to rounding
UNIT = 1e-9  # normals are unit vectors to rounding
SIGMA = 0.002  # m, the runner's default perturbation
# the hand's offset (std SIGMA per axis) plus its 2-degree rotation about the contacts' centre
# moves a contact of a grasp a few cm across by well under this
MAX_SHIFT = 6 * SIGMA
RIGID = 1e-9  # a rigid motion keeps the angles between approach directions, to rounding


@pytest.fixture(scope="module")
def mug():
    return get_corpus("synthetic").objects(1)[0]  # the first template is the mug


def _plan(name: str, obj, seed: int = 3, sets: int = 40):
    planner = get_planner(name, Budget(sets=sets))
    return planner.plan(obj.mesh(), fingers=FINGERS, mu=MU, gravity=np.array([0.0, 0, -1]),
                        rng=np.random.default_rng(seed), seed=seed)


def test_registry_order_and_errors() -> None:
    assert planner_names()[:5] == ["handle", "handle-hull", "hull-random", "hull-best", "random"]
    with pytest.raises(BenchError, match="valid: 'handle'"):
        get_planner("best")
    with pytest.raises(BenchError, match="sets"):
        Budget(sets=0)
    assert all(cls.description for cls in PLANNERS.values())


def _on_surface(obj, points: np.ndarray, normals: np.ndarray) -> None:
    mesh = obj.mesh()
    near, faces = closest_faces(mesh, points)
    assert np.linalg.norm(near - points, axis=1).max() < ON_SURFACE
    assert np.abs(np.linalg.norm(normals, axis=1) - 1).max() < UNIT
    assert np.allclose(normals, mesh.face_normals[faces])


@pytest.mark.parametrize("name", ["random", "hull-random", "hull-best"])
def test_sampling_planners_give_surface_contacts_reproducibly(mug, name: str) -> None:
    grasp = _plan(name, mug)
    assert grasp.contacts.shape == (FINGERS, 3)
    _on_surface(mug, grasp.contacts, grasp.normals)
    again = _plan(name, mug)
    assert np.array_equal(grasp.contacts, again.contacts)


def test_hull_planners_return_force_closure(mug) -> None:
    for name in ("hull-random", "hull-best"):
        g = _plan(name, mug, sets=40)
        assert fc.is_force_closure(g.contacts, g.normals, MU, method="hull")
    best = _plan("hull-best", mug, sets=40)
    assert best.info["epsilon"] == pytest.approx(
        fc.epsilon_quality(best.contacts, best.normals, MU), rel=1e-9)
    assert 1 <= best.info["force_closure_sets"] <= 40
    first = _plan("hull-random", mug, sets=40)
    assert 1 <= first.info["sets_tried"] <= 40


def test_hull_random_reports_planning_failure_when_nothing_closes(mug) -> None:
    # one set of 4 random points with almost no friction is essentially never force-closure
    from handlegrasp.errors import GraspError

    planner = get_planner("hull-random", Budget(sets=1))
    with pytest.raises(GraspError, match="none of 1 random contact sets"):
        planner.plan(mug.mesh(), fingers=FINGERS, mu=1e-4, gravity=np.array([0.0, 0, -1]),
                     rng=np.random.default_rng(0), seed=0)


def test_handle_hull_contacts_lie_on_one_part_and_close(mug) -> None:
    g = _plan("handle-hull", mug)
    assert fc.is_force_closure(g.contacts, g.normals, MU, method="hull")
    _on_surface(mug, g.contacts, g.normals)
    assert {"segment", "fit", "handle", "hull_test"} <= set(g.timings)


def test_handle_contact_rate(mug) -> None:
    mesh = mug.mesh()
    handle, body = mug.handle_faces(), np.setdiff1d(np.arange(len(mesh.faces)), mug.handle_faces())
    assert handle_contact_rate(mug, mesh, mesh.triangles_center[handle[:FINGERS]]) == 1.0
    assert handle_contact_rate(mug, mesh, mesh.triangles_center[body[:FINGERS]]) == 0.0


def test_hand_perturbation_is_rigid_and_keeps_pinches_opposed() -> None:
    mesh = box()
    contacts, normals = box_pinch()
    for seed in range(10):
        moved, dirs = perturb_hand(mesh, contacts, normals, SIGMA, np.random.default_rng(seed))
        _, dist, _ = closest_point(mesh, moved)
        assert np.all(dist < ON_SURFACE)
        assert np.allclose(np.linalg.norm(dirs, axis=1), 1.0, atol=UNIT)
        assert np.allclose(dirs @ dirs.T, normals @ normals.T, atol=RIGID)
        shift = np.linalg.norm(moved - contacts, axis=1)
        assert 0 < shift.max() < MAX_SHIFT
    same, same_dirs = perturb_hand(mesh, contacts, normals, 0.0, np.random.default_rng(0),
                                   rotation_sigma=0.0)
    assert np.array_equal(same, contacts) and np.array_equal(same_dirs, normals)


def test_line_crossings_nearest_surface_crossing() -> None:
    mesh = box()
    half = mesh.extents / 2
    origins = np.array([[half[0] - 0.001, 0.0, 0.0], [0.0, 0.0, 0.0], [5.0, 5.0, 5.0]])
    dirs = np.array([[1.0, 0, 0], [0, 0, 1.0], [1.0, 0, 0]])
    points, faces = line_crossings(mesh, origins, dirs, reach=1.0)
    assert np.allclose(points[0], [half[0], 0, 0], atol=ON_SURFACE)
    assert np.isclose(abs(points[1, 2]), half[2], atol=ON_SURFACE)
    assert faces[0] >= 0 and faces[1] >= 0
    assert np.isnan(points[2]).all() and faces[2] == -1  # the line misses the box


def test_trial_seeds_paired_across_planners_distinct_across_trials() -> None:
    seeds = {trial_seed(0, f"synthetic/obj-{i}", t) for i in range(20) for t in range(3)}
    assert len(seeds) == 60
    assert trial_seed(0, "a/b", 1) == trial_seed(0, "a/b", 1) != trial_seed(1, "a/b", 1)
