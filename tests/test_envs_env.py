"""GraspEnv is a well-behaved dm_env.Environment (dm_control's suite checks, on our scene)."""

from __future__ import annotations

import dm_env
import numpy as np
import pytest

import envs
from envs import examples
from handlegrasp.errors import TrialError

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


def test_closing_fingers_squeeze_with_their_preload(env: envs.GraspEnv) -> None:
    ts = _squeeze(env)
    force = ts.observation["fingertip_force"]
    np.testing.assert_allclose(force, SQUEEZE_FORCE, atol=SQUEEZE_FORCE_TOL)
    assert ts.reward == 1.0
    assert ts.observation["gravity"] == 1.0  # past config.phases.gravity_on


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


def test_object_is_held_in_place_until_gravity_comes_on(env: envs.GraspEnv) -> None:
    env.reset()
    start = env.data.xpos[env.scene.object_body].copy()
    for _ in range(10):  # push with one finger only, hard: the fixture keeps the box put
        action = np.zeros(env.scene.n_fingers + 6)
        action[0] = env.scene.hand.travel[0]
        env.step(action)
    assert np.linalg.norm(env.data.xpos[env.scene.object_body] - start) < 1e-3
    assert env.data.eq_active[env.scene.hold] == 1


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


def test_reset_restores_the_same_start(env: envs.GraspEnv) -> None:
    first = env.reset().observation
    for _ in range(10):
        env.step(np.r_[env.scene.finger_targets, 0.01, 0.0, 0.0, 0.0, 0.0, 0.1])
    again = env.reset().observation
    for k in first:
        np.testing.assert_array_equal(first[k], again[k])
    assert env.time == 0.0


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
