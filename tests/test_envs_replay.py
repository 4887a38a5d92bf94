"""Replays: a trial's rerun recording reads back with the expected entities; snapshots; opening."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import envs
from envs import examples
from envs.replay import rerun_executable, snapshot

# Entities every trial recording must hold (envs/replay.py's docstring lists them).
EXPECTED_ENTITIES = (
    "/world/object", "/world/object/hull_0", "/world/object/planned", "/world/hand",
    "/world/target", "/world/fingertips", "/world/contacts", "/world/forces",
    "/plots/finger_force", "/outcome", "/phase",
)
# A PNG of the scene is not blank: the object and fingertips cover some of the pixels.
MIN_NONBLACK_FRACTION = 0.01
CLI_TIMEOUT = 60  # s, for `rerun rrd ...` on a small file


def _rerun(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, RERUN_ANALYTICS="0")
    return subprocess.run(
        [*rerun_executable(), *args], capture_output=True, text=True, timeout=CLI_TIMEOUT,
        env=env, check=False,
    )


@pytest.fixture(scope="module")
def config(tmp_path_factory: pytest.TempPathFactory) -> envs.TrialConfig:
    _rerun("analytics", "disable")  # no usage statistics from tests
    return envs.TrialConfig(cache_dir=str(tmp_path_factory.mktemp("coacd")))


@pytest.fixture(scope="module")
def recorded(tmp_path_factory, config) -> tuple[Path, envs.TrialResult]:
    path = tmp_path_factory.mktemp("rrd") / "box_pinch.rrd"
    contacts, normals = examples.box_pinch()
    result = envs.run_trial(examples.box(), contacts, normals, mu=0.8, config=config, rrd=path)
    return path, result


@pytest.mark.slow
def test_replay_file_is_written_and_verifies(recorded) -> None:
    path, result = recorded
    assert path.is_file() and path.stat().st_size > 0
    assert result.rrd == str(path) and result.success
    proc = _rerun("rrd", "verify", str(path))
    assert proc.returncode == 0, proc.stderr


@pytest.mark.slow
def test_replay_holds_the_expected_entities(recorded) -> None:
    path, _ = recorded
    proc = _rerun("rrd", "print", "-vv", str(path))
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout + proc.stderr
    missing = [e for e in EXPECTED_ENTITIES if e not in text]
    assert not missing, f"entities missing from the recording: {missing}"
    assert "sim_time" in text


@pytest.mark.slow
def test_replay_of_a_dropped_object_records_the_failure(tmp_path, config) -> None:
    path = tmp_path / "slippery.rrd"
    contacts, normals = examples.box_pinch()
    r = envs.run_trial(examples.box(), contacts, normals, mu=0.02, config=config, rrd=path)
    assert not r.success
    proc = _rerun("rrd", "print", "-vvv", str(path))  # with the data: the outcome's text
    assert proc.returncode == 0
    assert "slipped_on_lift" in proc.stdout + proc.stderr


def test_open_replay_prints_the_command_without_a_display(recorded, tmp_path) -> None:
    path, _ = recorded
    launch = envs.open_replay(path, spawn=False)
    assert not launch.spawned and launch.files == (path,)
    assert str(path) in launch.command and "rerun" in launch.command
    assert "run:" in launch.message
    folder = envs.open_replay(path.parent, spawn=False)
    assert path in folder.files


def test_open_replay_refuses_what_is_not_a_recording(tmp_path) -> None:
    with pytest.raises(ValueError, match="does not exist"):
        envs.open_replay(tmp_path / "missing.rrd", spawn=False)
    with pytest.raises(ValueError, match=r"no \.rrd"):
        envs.open_replay(tmp_path, spawn=False)
    other = tmp_path / "notes.txt"
    other.write_text("x")
    with pytest.raises(ValueError, match="not a rerun recording"):
        envs.open_replay(other, spawn=False)


def test_importing_envs_loads_nothing_heavy() -> None:
    code = ("import sys, envs; print(sorted(m for m in ('rerun', 'mujoco', 'dm_control') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.slow
def test_png_snapshot(tmp_path, config) -> None:
    contacts, normals = examples.box_pinch()
    env = envs.GraspEnv(examples.box(), contacts, normals, mu=0.8, config=config)
    env.reset()
    out = snapshot(env, tmp_path / "frame.png", width=160, height=120)
    if out is None:
        pytest.skip("no OpenGL context here (set MUJOCO_GL=osmesa and install libosmesa6)")
    from PIL import Image

    pixels = np.asarray(Image.open(out))
    assert pixels.shape[:2] == (120, 160)
    assert (pixels[..., :3].sum(axis=-1) > 0).mean() > MIN_NONBLACK_FRACTION
