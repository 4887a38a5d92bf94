"""Physical outcomes of the lift-and-shake trial (issue 7) on a box and a mug-like mesh."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
import trimesh

import envs
import handlegrasp
from envs import examples
from handlegrasp.assets import bundled_path
from handlegrasp.errors import HandleGraspWarning
from handlegrasp.geometry import closest_point, signed_distance

# A held object still sits where it sat in the hand: well inside the 3 cm / 30 degree success
# limits. Measured here: ~1.5 mm and < 1 degree for the box pinch, ~0.5 cm and ~5 degrees for the
# bundled mug's handle (pinched 6 cm from the mug's centre of mass, so it swings a little).
HELD_BOX_DISPLACEMENT = 0.01  # m
HELD_BOX_ROTATION = np.radians(5.0)
HELD_MUG_DISPLACEMENT = 0.02  # m
HELD_MUG_ROTATION = np.radians(15.0)
# Determinism: MuJoCo is deterministic on one machine, so the same seed gives the same final pose
# to rounding (no tolerance for chaos is needed; 1e-9 m only absorbs float printing).
SAME_SEED_POSE = 1e-9
# A fingertip starts `standoff` (4 mm) outside the surface; the clearance search may place it a
# little farther where a hull bulges, never closer. Allow 0.1 mm for the mesh's own facets.
START_CLEARANCE_SLACK = 1e-4  # m
# The pinch with mu = 0.02 can carry at most 4 x 15 N x 0.02 = 1.2 N < the box's weight 2.1 N.
SLIPPERY_MU = 0.02
GRIPPY_MU = 0.8
PLANNER_MU = 0.5  # the benchmark's friction
# CoACD runs in a child Python process, which takes far longer than this to start: a trial with
# this per-attempt limit really times out and really falls back to one convex hull.
NO_TIME_FOR_COACD = 0.01  # s


@pytest.fixture(scope="module")
def config(tmp_path_factory: pytest.TempPathFactory) -> envs.TrialConfig:
    return envs.TrialConfig(cache_dir=str(tmp_path_factory.mktemp("coacd")))


@pytest.fixture(scope="module")
def box() -> trimesh.Trimesh:
    return examples.box()


@pytest.fixture(scope="module")
def pinch_result(box: trimesh.Trimesh, config: envs.TrialConfig) -> envs.TrialResult:
    contacts, normals = examples.box_pinch()
    return envs.run_trial(box, contacts, normals, mu=GRIPPY_MU, seed=0, config=config)


@pytest.mark.slow
def test_box_pinch_holds_through_lift_and_shake(pinch_result: envs.TrialResult) -> None:
    r = pinch_result
    assert r.success and r.lifted and r.reason == "held"
    assert r.displacement < HELD_BOX_DISPLACEMENT
    assert r.rotation < HELD_BOX_ROTATION
    assert r.sim_time == pytest.approx(envs.TrialConfig().duration, abs=0.01)
    assert r.fingers_at_lift == 4
    assert r.n_hulls >= 1 and not r.fallback
    assert r.force_limit == pytest.approx(15.0)  # max(15 N, 4 m g) with m = 0.216 kg
    assert r.mass == pytest.approx(0.06 * 0.06 * 0.12 * 500.0, rel=1e-6)


@pytest.mark.slow
def test_box_pinch_follows_the_hand_up(pinch_result: envs.TrialResult) -> None:
    # the box ends about lift_height above where it started (the hand's target is back at rest)
    assert pinch_result.final_pose[2] == pytest.approx(envs.TrialConfig().lift_height, abs=0.01)


@pytest.mark.slow
def test_four_fingers_on_one_face_drop_the_box(box, config) -> None:
    contacts, normals = examples.box_one_face()
    r = envs.run_trial(box, contacts, normals, mu=GRIPPY_MU, seed=0, config=config)
    assert not r.success and not r.lifted
    assert r.reason in ("no_contact", "slipped_on_lift")


@pytest.mark.slow
def test_slippery_pinch_drops_the_box(box, config) -> None:
    contacts, normals = examples.box_pinch()
    r = envs.run_trial(box, contacts, normals, mu=SLIPPERY_MU, seed=0, config=config)
    assert not r.success and not r.lifted
    assert r.reason == "slipped_on_lift"


@pytest.mark.slow
def test_same_seed_same_outcome_and_pose(box, config, pinch_result) -> None:
    contacts, normals = examples.box_pinch()
    again = envs.run_trial(box, contacts, normals, mu=GRIPPY_MU, seed=0, config=config)
    assert again.reason == pinch_result.reason
    np.testing.assert_allclose(again.final_pose, pinch_result.final_pose, atol=SAME_SEED_POSE)
    assert again.displacement == pytest.approx(pinch_result.displacement, abs=SAME_SEED_POSE)


@pytest.mark.slow
def test_other_seed_shakes_differently_but_still_holds(box, config, pinch_result) -> None:
    contacts, normals = examples.box_pinch()
    other = envs.run_trial(box, contacts, normals, mu=GRIPPY_MU, seed=1, config=config)
    assert other.success
    assert not np.allclose(other.final_pose, pinch_result.final_pose, atol=1e-7)


@pytest.mark.parametrize("grasp", ["box", "mug"])
@pytest.mark.slow
def test_no_fingertip_starts_in_penetration(grasp: str, config) -> None:
    if grasp == "box":
        mesh = examples.box()
        contacts, normals = examples.box_pinch()
    else:
        mesh = handlegrasp.load_mesh(bundled_path("mug"))
        contacts, normals = examples.mug_handle_grasp(mesh)
    env = envs.GraspEnv(mesh, contacts, normals, mu=GRIPPY_MU, config=config)
    env.reset()
    assert (env.penetrations() == 0).all()
    assert not env.fingers_in_contact().any()
    centres = env.data.geom_xpos[env.scene.tip_geoms]
    outside = signed_distance(mesh, centres)  # > 0 outside
    assert (outside >= env.scene.hand.radii + config.standoff - START_CLEARANCE_SLACK).all()


def _inside_the_loop(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    # a contact on the mug's wall inside the handle's loop, pointing at the handle
    point, _, face = closest_point(mesh, np.array([[examples.MUG_RADIUS, 0, 0]]))
    return point, mesh.face_normals[face]


@pytest.mark.slow
def test_fingertip_that_cannot_start_clear_is_reported(config) -> None:
    # a finger of the nominal 1 cm that may not be made thinner cannot fit in the loop
    mesh = examples.mug()
    rigid = config.replace(adapt_radius=False)
    r = envs.run_trial(mesh, *_inside_the_loop(mesh), mu=GRIPPY_MU, config=rigid)
    assert r.reason == "penetration_at_start" and not r.success and r.sim_time == 0.0


def test_reachable_agrees_with_the_trial(config) -> None:
    mesh = examples.mug()
    loop, loop_normal = _inside_the_loop(mesh)
    pinch, pinch_normals = examples.mug_handle_grasp(mesh)
    rigid = config.replace(adapt_radius=False)
    assert envs.reachable(mesh, pinch, pinch_normals, rigid).all()
    assert not envs.reachable(mesh, loop, loop_normal, rigid).any()  # penetration_at_start
    assert envs.reachable(mesh, loop, loop_normal, config).all()  # with a thinner finger


@pytest.mark.slow
def test_finger_is_made_thinner_where_the_nominal_one_does_not_fit(config) -> None:
    mesh = examples.mug()
    contacts, normals = _inside_the_loop(mesh)
    pinch, pinch_normals = examples.mug_handle_grasp(mesh)
    env = envs.GraspEnv(mesh, np.r_[contacts, pinch], np.r_[normals, pinch_normals],
                        mu=GRIPPY_MU, config=config)
    env.reset()
    radii = env.scene.hand.radii
    assert radii[0] < env.scene.hand.radius  # the finger in the loop
    assert radii[0] >= config.radius_range[0] - 1e-12
    np.testing.assert_allclose(radii[1:], env.scene.hand.radius)  # the others keep theirs
    assert (env.penetrations() == 0).all()
    r = envs.run_trial(mesh, np.r_[contacts, pinch], np.r_[normals, pinch_normals],
                       mu=GRIPPY_MU, config=config)
    np.testing.assert_allclose(r.fingertip_radii, radii)  # recorded in the result
    assert r.fingertip_radius == pytest.approx(env.scene.hand.radius)
    assert r.thinned_fingers == 1  # the finger in the loop, and only it


@pytest.mark.parametrize("mu", [GRIPPY_MU, PLANNER_MU])
@pytest.mark.slow
def test_mug_held_by_its_handle(mu: float, config) -> None:
    mesh = handlegrasp.load_mesh(bundled_path("mug"))
    contacts, normals = examples.mug_handle_grasp(mesh)
    # the computed contacts really are on the handle, pinching it from both sides
    assert (contacts[:, 0] > examples.MUG_RADIUS + 0.01).all()
    assert np.allclose(np.abs(normals[:, 1]), 1.0, atol=0.1)
    r = envs.run_trial(mesh, contacts, normals, mu=mu, seed=0, config=config)
    assert r.success and r.reason == "held", r
    assert r.displacement < HELD_MUG_DISPLACEMENT
    assert r.rotation < HELD_MUG_ROTATION
    assert r.n_hulls >= 2  # CoACD split body and handle


@pytest.mark.slow
def test_mug_pinched_near_the_handle_root_drops_in_the_shake(config) -> None:
    # the same pinch with its contacts 20 degrees apart instead of 50 cannot resist the mug's
    # swing about the handle at mu 0.5: it lifts, then the shake throws it
    mesh = handlegrasp.load_mesh(bundled_path("mug"))
    contacts, normals = examples.mug_handle_grasp(mesh, angle=np.radians(20.0))
    r = envs.run_trial(mesh, contacts, normals, mu=PLANNER_MU, seed=0, config=config)
    assert r.lifted and not r.success and r.reason == "dropped_on_shake"


@pytest.fixture(scope="module")
def starved(tmp_path_factory: pytest.TempPathFactory) -> envs.TrialConfig:
    """A config whose CoACD attempt cannot finish: the harness falls back to one hull."""
    return envs.TrialConfig(cache_dir=str(tmp_path_factory.mktemp("coacd-starved")),
                            coacd_timeout=NO_TIME_FOR_COACD, coacd_attempts=1)


@pytest.mark.slow
def test_fallback_warns_and_is_recorded(box, starved) -> None:
    contacts, normals = examples.box_pinch()
    with pytest.warns(envs.DecompositionFallbackWarning) as caught:
        r = envs.run_trial(box, contacts, normals, mu=GRIPPY_MU, seed=0, config=starved)
    assert r.fallback and r.n_hulls == 1
    assert r.decomposition["method"] == "convex_hull" and r.decomposition["fallback"]
    assert r.to_dict()["fallback"] is True
    fell = [w for w in caught if issubclass(w.category, envs.DecompositionFallbackWarning)]
    assert len(fell) == 1  # one scene, one warning
    text = str(fell[0].message)
    assert "ONE convex hull of the whole mesh stands in for the object" in text  # what it means
    assert "timed out" in text  # why: CoACD's recorded error
    assert r.decomposition["errors"] and r.decomposition["errors"][0] in text
    assert r.decomposition["key"] in text  # which mesh (an in-memory mesh has no path)
    assert fell[0].filename == __file__  # it points at the caller, not at envs' internals


@pytest.mark.slow
def test_fallback_warning_names_the_mesh_file(starved) -> None:
    path = bundled_path("mug")
    contacts, normals = examples.mug_handle_grasp(handlegrasp.load_mesh(path))
    with pytest.warns(envs.DecompositionFallbackWarning, match=re.escape(str(path))):
        r = envs.run_trial(path, contacts, normals, mu=GRIPPY_MU, seed=0, config=starved)
    assert r.fallback


@pytest.mark.slow
def test_fallback_warning_is_one_family_and_can_be_escalated(box, starved) -> None:
    assert issubclass(envs.DecompositionFallbackWarning, HandleGraspWarning)
    assert issubclass(envs.DecompositionFallbackWarning, UserWarning)
    contacts, normals = examples.box_pinch()
    with warnings.catch_warnings():
        warnings.simplefilter("error", HandleGraspWarning)
        with pytest.raises(envs.DecompositionFallbackWarning):
            envs.run_trial(box, contacts, normals, mu=GRIPPY_MU, seed=0, config=starved)


@pytest.mark.slow
def test_clean_decomposition_does_not_warn(box, config) -> None:
    contacts, normals = examples.box_pinch()
    with warnings.catch_warnings():
        warnings.simplefilter("error", HandleGraspWarning)
        r = envs.run_trial(box, contacts, normals, mu=GRIPPY_MU, seed=0, config=config)
    assert not r.fallback and r.decomposition["method"] == "coacd"


@pytest.mark.slow
def test_failed_refinement_is_recorded_not_replaced_by_another_hull(starved) -> None:
    # the single fallback hull fills the mug's loop, so the finger in it is blocked by the hull
    # though not by the mesh: the harness asks CoACD for a finer decomposition, which times out
    # too. That failure is recorded, and the finer try never substitutes a hull of its own.
    mesh = examples.mug()
    contacts, normals = _inside_the_loop(mesh)
    assert envs.reachable(mesh, contacts, normals, starved).all()
    with pytest.warns(envs.DecompositionFallbackWarning):
        r = envs.run_trial(mesh, contacts, normals, mu=GRIPPY_MU, config=starved)
    assert r.fallback and r.decomposition["threshold"] == starved.coacd_threshold
    (error,) = r.decomposition["refine_errors"]
    assert f"threshold {starved.coacd_threshold / 2:g}" in error and "timed out" in error
