"""GraspEnv is a well-behaved dm_env.Environment (dm_control's suite checks, on our scene)."""

from __future__ import annotations

import tempfile
import unittest

import dm_env
import numpy as np
import pytest
from dm_env import test_utils

import envs
from envs import examples
from envs.errors import TrialError

# Steps of a short episode: enough to close the fingers and switch gravity on.
SHORT_STEPS = 80
# Closing on the box pinch, each finger presses with its spring preload: the force limit (15 N)
# times squeeze_depth / finger_stiffness_gap (0.6), i.e. 9 N; contact softness (the fingertip
# sinks ~0.2 mm) and the hand's soft weld take a few percent of it.
SQUEEZE_FORCE = 15.0 * 0.0024 / 0.004  # N
SQUEEZE_FORCE_TOL = 0.1 * SQUEEZE_FORCE
# A 5 kg box: the force limit grows to 4 m g (196 N) and the fingers' gains with it; they must
# stay stable (no MuJoCo warning) and squeeze with the same 60 % preload.
HEAVY_MASS = 5.0  # kg
# A timeline of 0.12 s (15 control steps of 8 ms): episodes end within a short action sequence.
SHORT_TIMELINE = {"close_time": 0.05, "squeeze_time": 0.02, "settle_time": 0.0,
                  "lift_time": 0.05, "shake_time": 0.0, "shake_ramp": 0.0, "hold_time": 0.0}
SHORT_EPISODE_STEPS = 15  # = 0.12 s / 8 ms
# Same scene, same actions: MuJoCo is deterministic on one machine, so observations agree exactly.
DETERMINISM_ATOL = 0.0


@pytest.fixture(scope="module")
def env(tmp_path_factory: pytest.TempPathFactory) -> envs.GraspEnv:
    config = envs.TrialConfig(cache_dir=str(tmp_path_factory.mktemp("coacd")))
    contacts, normals = examples.box_pinch()
    return envs.GraspEnv(examples.box(), contacts, normals, mu=0.8, config=config)


def _check_against_spec(obs: dict, spec: dict) -> None:
    assert set(obs) == set(spec)
    for k, s in spec.items():
        s.validate(obs[k])
        assert np.isfinite(obs[k]).all(), k


@pytest.mark.slow
def test_reset_and_step_follow_the_specs(env: envs.GraspEnv) -> None:
    ts = env.reset()
    assert ts.first() and ts.reward is None
    _check_against_spec(ts.observation, env.observation_spec())
    spec = env.action_spec()
    assert spec.shape == (env.scene.n_fingers + 6,)
    action = np.zeros(spec.shape)
    for _ in range(SHORT_STEPS):
        ts = env.step(action)
        assert ts.mid()
        _check_against_spec(ts.observation, env.observation_spec())
        assert ts.reward in (0.0, 1.0) and ts.discount == 1.0


def _squeeze(env: envs.GraspEnv) -> dm_env.TimeStep:
    env.reset()
    policy = envs.ScriptedPolicy.from_env(env, seed=0)
    for _ in range(SHORT_STEPS):
        ts = env.step(policy(env.time + env.config.control_dt, env))
    return ts


@pytest.mark.slow
def test_closing_fingers_squeeze_with_their_preload(env: envs.GraspEnv) -> None:
    ts = _squeeze(env)
    force = ts.observation["fingertip_force"]
    np.testing.assert_allclose(force, SQUEEZE_FORCE, atol=SQUEEZE_FORCE_TOL)
    assert ts.reward == 1.0
    assert ts.observation["gravity"] == 1.0  # past config.phases.gravity_on


@pytest.mark.slow
def test_heavy_object_gets_strong_and_stable_fingers(tmp_path) -> None:
    config = envs.TrialConfig(cache_dir=str(tmp_path), mass=HEAVY_MASS)
    contacts, normals = examples.box_pinch()
    env = envs.GraspEnv(examples.box(), contacts, normals, mu=0.8, config=config)
    limit = 4 * HEAVY_MASS * 9.81
    assert env.scene.hand.force_limit == pytest.approx(limit)
    ts = _squeeze(env)
    assert not env.unstable and ts.mid()
    np.testing.assert_allclose(
        ts.observation["fingertip_force"], SQUEEZE_FORCE * limit / 15.0,
        rtol=SQUEEZE_FORCE_TOL / SQUEEZE_FORCE,
    )


@pytest.mark.slow
def test_same_actions_give_the_same_episode(env: envs.GraspEnv) -> None:
    runs = []
    for _ in range(2):
        env.reset()
        policy = envs.ScriptedPolicy.from_env(env, seed=3)
        obs = [env.step(policy(env.time + env.config.control_dt, env)).observation
               for _ in range(SHORT_STEPS)]
        runs.append(obs)
    for a, b in zip(*runs, strict=True):
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])


@pytest.mark.slow
def test_object_is_held_in_place_until_gravity_comes_on(env: envs.GraspEnv) -> None:
    env.reset()
    start = env.data.xpos[env.scene.object_body].copy()
    for _ in range(10):  # push with one finger only, hard: the fixture keeps the box put
        action = np.zeros(env.scene.n_fingers + 6)
        action[0] = env.scene.hand.travel[0]
        env.step(action)
    assert np.linalg.norm(env.data.xpos[env.scene.object_body] - start) < 1e-3
    assert env.data.eq_active[env.scene.hold] == 1


@pytest.mark.slow
def test_episode_ends_at_the_trial_duration(env: envs.GraspEnv) -> None:
    ts = env.reset()
    policy = envs.ScriptedPolicy.from_env(env, seed=0)
    steps = 0
    while not ts.last():
        ts = env.step(policy(env.time + env.config.control_dt))
        steps += 1
    assert ts.discount == 1.0  # a time limit, not a failure
    assert env.time == pytest.approx(env.config.duration, abs=env.config.control_dt)
    assert steps == pytest.approx(env.config.duration / env.config.control_dt, abs=1)


@pytest.mark.slow
def test_reset_restores_the_same_start(env: envs.GraspEnv) -> None:
    first = env.reset().observation
    for _ in range(10):
        env.step(np.r_[env.scene.finger_targets, 0.01, 0.0, 0.0, 0.0, 0.0, 0.1])
    again = env.reset().observation
    for k in first:
        np.testing.assert_array_equal(first[k], again[k])
    assert env.time == 0.0


def _short_env(cache_dir: str) -> envs.GraspEnv:
    config = envs.TrialConfig(cache_dir=cache_dir, **SHORT_TIMELINE)
    contacts, normals = examples.box_pinch()
    return envs.GraspEnv(examples.box(), contacts, normals, mu=0.8, config=config)


@pytest.mark.slow
class GraspEnvContract(test_utils.EnvironmentTestMixin, unittest.TestCase):
    """dm_env's own contract tests (reset, step on a fresh environment, FIRST after LAST...),
    on a box pinch whose short timeline ends an episode within the action sequence."""

    @classmethod
    def setUpClass(cls) -> None:
        cls._cache = tempfile.TemporaryDirectory()  # the box is decomposed once for the class

    @classmethod
    def tearDownClass(cls) -> None:
        cls._cache.cleanup()

    def make_object_under_test(self) -> envs.GraspEnv:
        return _short_env(self._cache.name)

    def make_action_sequence(self):
        for _ in range(3 * SHORT_EPISODE_STEPS):  # crosses two episode ends
            yield self.make_action()


@pytest.mark.slow
def test_first_mid_last_first_sequence(tmp_path) -> None:
    env = _short_env(str(tmp_path))
    action = np.zeros(env.action_spec().shape)
    ts = env.step(action)  # a fresh environment: step starts the episode
    assert ts.first() and ts.reward is None and ts.discount is None and env.time == 0.0
    types = []
    while not ts.last():
        ts = env.step(action)
        types.append(ts.step_type)
    assert types[:-1] == [dm_env.StepType.MID] * (len(types) - 1)
    assert len(types) == SHORT_EPISODE_STEPS and ts.discount == 1.0
    after = env.step(np.full_like(action, 0.5))  # the action is ignored: a new episode
    assert after.first() and env.time == 0.0
    first = env.reset().observation
    for k in first:
        np.testing.assert_array_equal(after.observation[k], first[k])
    assert env.step(action).mid()


@pytest.mark.slow
def test_step_after_load_starts_a_new_episode(env: envs.GraspEnv) -> None:
    env.reset()
    env.step(np.zeros(env.action_spec().shape))
    env.load(examples.box(), *examples.box_pinch(), mu=0.8, decomposition=env.scene.decomposition)
    assert env.step(np.zeros(env.action_spec().shape)).first()


@pytest.mark.slow
def test_two_envs_with_the_same_seeded_actions_agree(tmp_path) -> None:
    envs_ = [_short_env(str(tmp_path)) for _ in range(2)]
    spec = envs_[0].action_spec()
    runs = []
    for e in envs_:
        rng = np.random.default_rng(11)  # the same seed: the same action sequence
        obs = [e.reset().observation]
        for _ in range(SHORT_EPISODE_STEPS):
            obs.append(e.step(rng.uniform(spec.minimum, spec.maximum)).observation)
        runs.append(obs)
    for a, b in zip(*runs, strict=True):
        for k in a:
            np.testing.assert_allclose(a[k], b[k], rtol=0, atol=DETERMINISM_ATOL)


@pytest.mark.slow
def test_action_spec_is_bounded_and_out_of_range_actions_are_clipped(tmp_path) -> None:
    env = _short_env(str(tmp_path))
    spec = env.action_spec()
    assert isinstance(spec, dm_env.specs.BoundedArray)
    n = env.scene.n_fingers
    np.testing.assert_array_equal(spec.maximum[:n], env.scene.hand.travel)
    np.testing.assert_array_equal(spec.minimum[n:], np.r_[-np.ones(3), -np.full(3, np.pi)])
    rng = np.random.default_rng(5)
    wild = rng.uniform(-10.0, 10.0, size=(8, spec.shape[0]))  # far outside every bound
    runs = []
    for actions in (wild, np.clip(wild, spec.minimum, spec.maximum)):
        env.reset()
        runs.append([env.step(a).observation for a in actions])
    for a, b in zip(*runs, strict=True):
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])
    np.testing.assert_array_equal(env.data.mocap_pos[env.scene.mocap] - env.scene.hand_start,
                                  np.clip(wild[-1, n:n + 3], -1.0, 1.0))


@pytest.mark.slow
def test_bad_action_raises(env: envs.GraspEnv) -> None:
    env.reset()
    with pytest.raises(TrialError, match="action must be"):
        env.step(np.zeros(3))
    with pytest.raises(TrialError, match="finite"):
        env.step(np.full(env.scene.n_fingers + 6, np.nan))


def test_env_without_task_says_what_to_do() -> None:
    with pytest.raises(TrialError, match="reset"):
        envs.GraspEnv().reset()


def test_is_a_dm_env() -> None:
    assert issubclass(envs.GraspEnv, dm_env.Environment)


def test_star_import_is_clean() -> None:
    namespace: dict = {}
    exec("from envs import *", namespace)  # noqa: S102
    assert set(envs.__all__) <= set(namespace)
    assert callable(namespace["run_trial"]) and callable(namespace["GraspEnv"])


def test_decompose_is_the_module_whatever_was_imported_first() -> None:
    import subprocess
    import sys

    for first in ("envs.scene", "envs.reach", "envs.config"):
        code = (f"import {first}, envs, types; "
                "print(isinstance(envs.decompose, types.ModuleType), "
                "callable(envs.decompose.decompose))")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True)
        assert out.stdout.split() == ["True", "True"], first
