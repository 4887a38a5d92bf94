"""A contact on a fitted unseen side is a guess (issue 15): the harness starts its finger as far
out as ``TrialConfig.guess_search`` and the finger closes until it touches the true surface;
observed contacts keep the old start search (``start_search``)."""

from __future__ import annotations

import numpy as np
import pytest

import envs
from envs import examples
from envs.errors import TrialError
from envs.hand import GAP_STEP
from envs.policy import ScriptedPolicy
from handlegrasp.errors import InputError
from handlegrasp.grasp import Grasp

# The guessed contact of the box pinch lies this far inside the box, on its normal's line: the
# fit of an unseen side was too shallow (single views measured 9-60 mm; 4 cm > the 3 cm search).
GUESS_DEPTH = 0.04  # m
# The start gap is found on a grid of GAP_STEP; the hulls may bulge a little off the box's faces.
START_GAP_TOL = GAP_STEP + 0.5e-3  # m
# A fit too deep: the guess lies this far outside the face; the finger closes past the guess
# (up to TrialConfig.guess_search) until it touches.
TOO_DEEP_FIT = 0.015  # m
# At the end of the closing phase the finger rests on the face: its joint has travelled the start
# gap less the guess's depth, to the fingertip's sink into the soft contact and the 2.4 mm
# squeeze it was latched with (a finger that stopped short would be centimetres off).
TOUCH_TOL = 3e-3  # m


@pytest.fixture(scope="module")
def config(tmp_path_factory: pytest.TempPathFactory) -> envs.TrialConfig:
    return envs.TrialConfig(cache_dir=str(tmp_path_factory.mktemp("coacd")))


def _guessed_pinch(depth: float = GUESS_DEPTH) -> Grasp:
    """The box pinch with its first contact moved ``depth`` inside the box (< 0: outside) and
    flagged a guess."""
    contacts, normals = examples.box_pinch()
    contacts = contacts.copy()
    contacts[0] -= depth * normals[0]
    return Grasp(contacts, normals, observed=np.array([False, True, True, True]))


def test_a_grasp_says_which_contacts_are_guesses() -> None:
    contacts, normals = examples.box_pinch()
    assert Grasp(contacts, normals).observed.all()  # a mesh's contacts: all seen
    g = _guessed_pinch()
    np.testing.assert_array_equal(g.guessed, [True, False, False, False])
    with pytest.raises(InputError, match="observed must be a"):
        Grasp(contacts, normals, observed=np.array([True, False]))
    with pytest.raises(InputError, match="observed must be a"):
        Grasp(contacts, normals, observed=np.ones(4))  # floats are not flags


def test_a_guess_deep_inside_starts_clear_on_its_line(config) -> None:
    g = _guessed_pinch()
    box = examples.box()
    assert envs.reachable(box, g, config=config).all()
    as_seen = Grasp(g.contacts, g.normals)  # the same point flagged observed: no clear start
    np.testing.assert_array_equal(envs.reachable(box, as_seen, config=config),
                                  [False, True, True, True])
    scene = envs.GraspEnv(box, g, mu=0.8, config=config).scene
    assert scene.meta["clear"].all()
    gap = scene.meta["gap"]
    assert gap[0] == pytest.approx(GUESS_DEPTH + config.standoff, abs=START_GAP_TOL)
    np.testing.assert_array_equal(scene.meta["far_start"], [True, False, False, False])


def test_observed_contacts_keep_their_start(config) -> None:
    contacts, normals = examples.box_pinch()
    box = examples.box()
    plain = envs.GraspEnv(box, contacts, normals, mu=0.8, config=config).scene
    guessed = envs.GraspEnv(box, _guessed_pinch(), mu=0.8, config=config).scene
    np.testing.assert_array_equal(guessed.meta["gap"][1:], plain.meta["gap"][1:])
    np.testing.assert_array_equal(guessed.hand.starts[1:] + guessed.hand_start,
                                  plain.hand.starts[1:] + plain.hand_start)


def test_a_guess_far_off_the_surface_is_run_and_its_finger_may_close_past_it(config) -> None:
    contacts, normals = examples.box_pinch()
    contacts = contacts.copy()
    contacts[0] += (config.guess_search + 0.01) * normals[0]
    far = Grasp(contacts, normals, observed=np.array([False, True, True, True]))
    scene = envs.GraspEnv(examples.box(), far, mu=0.8, config=config).scene
    gap = scene.meta["gap"]
    # the guessed finger may travel guess_search past its contact, the seen ones overtravel
    np.testing.assert_allclose(scene.hand.travel, gap + np.array(
        [config.guess_search, config.overtravel, config.overtravel, config.overtravel]))
    with pytest.raises(TrialError, match=r"contacts \[0\]"):  # the same point seen: refused
        envs.GraspEnv(examples.box(), Grasp(contacts, normals), mu=0.8, config=config)


@pytest.mark.slow
@pytest.mark.parametrize("depth", [GUESS_DEPTH, -TOO_DEEP_FIT])
def test_the_guessed_finger_closes_onto_the_true_surface_in_time(depth: float, config) -> None:
    env = envs.GraspEnv(examples.box(), _guessed_pinch(depth), mu=0.8, config=config)
    env.reset()
    assert not (env.penetrations() > config.penetration_tolerance).any()
    policy = ScriptedPolicy.from_env(env, seed=0)
    dt = config.steps_per_control * config.timestep
    while env.time < config.phases.close[1] - 1e-9:
        assert env.advance(policy(env.time + dt, env))
    assert env.fingers_in_contact().all()
    q = env.data.qpos[env.scene.joint_qpos]
    gap = env.scene.meta["gap"]
    # the guessed finger stopped on the face: 4 cm short of a contact inside the box, or
    # 1.5 cm past one outside it (it started 4 mm from the guess, 19 mm from the face)
    assert q[0] == pytest.approx(gap[0] - depth, abs=TOUCH_TOL)
    assert (q[1:] < gap[1:] + TOUCH_TOL).all()  # the seen fingers: on their faces as always


@pytest.mark.slow
def test_a_guessed_pinch_holds_and_the_same_contact_seen_is_refused(config) -> None:
    box, g = examples.box(), _guessed_pinch()
    assert envs.run_trial(box, g, mu=0.8, seed=0, config=config).reason == "held"
    with pytest.raises(TrialError, match="within 0.01 of it"):  # 2 cm from the nearest face
        envs.run_trial(box, Grasp(g.contacts, g.normals), mu=0.8, seed=0, config=config)


def test_the_misplaced_hand_puts_seen_contacts_on_the_surface_but_not_guesses() -> None:
    from benchmarks.placement import perturb_hand
    from handlegrasp.geometry import closest_point

    box = examples.box()
    g = _guessed_pinch()  # contact 0: 4 cm inside the box
    moved, _ = perturb_hand(box, g.contacts, g.normals, 0.002, np.random.default_rng(3),
                            observed=g.observed)
    rigid, _ = perturb_hand(box, g.contacts, g.normals, 0.002, np.random.default_rng(3),
                            observed=np.zeros(4, dtype=bool))  # nothing put on the surface
    _, dist, _ = closest_point(box, moved)
    assert dist[1:].max() < 1e-9  # seen contacts: on the true surface
    # the guess moved with the hand only: the harness knows no better where the unseen side is
    np.testing.assert_allclose(moved[0], rigid[0], atol=1e-12)
    assert dist[0] > 0.01  # 4 cm along its line, 2 cm from the nearest face of the box
