"""`handlegrasp grasp` on the bundled mug, read back from `--json -`: the fingertip radius it
planned for and its source, the option's checks."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from handlegrasp.assets import bundled_path
from handlegrasp.fingertip import fingertip_radius
from handlegrasp.mesh import load_mesh

REPO = Path(__file__).resolve().parents[1]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "handlegrasp", *args], capture_output=True,
                          text=True, timeout=300, cwd=REPO)


def grasp_json(*args: str) -> dict:
    out = run("grasp", *args, "--json", "-")
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def mug() -> str:
    return str(bundled_path("mug"))


@pytest.fixture(scope="module")
def mug_plan(mug) -> dict:
    return grasp_json(mug, "--seed", "0")


def test_grasp_plans_for_the_default_fingertip_and_says_so(mug, mug_plan) -> None:
    extent = float(np.max(load_mesh(mug).extents))
    assert mug_plan["fingertip_radius"] == fingertip_radius(extent)
    assert mug_plan["fingertip_radius_source"] == "default rule"
    text = run("grasp", mug)
    assert text.returncode == 0 and "(default rule)" in text.stdout


def test_grasp_takes_a_fingertip_radius(mug) -> None:
    data = grasp_json(mug, "--fingertip-radius", "0.005")
    assert data["fingertip_radius"] == 0.005 and data["fingertip_radius_source"] == "given"


@pytest.mark.parametrize("value", ["0", "-0.01", "nan", "inf", "big"])
def test_a_bad_fingertip_radius_exits_2_naming_the_option(mug, value) -> None:
    out = run("grasp", mug, f"--fingertip-radius={value}")
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), out.stderr
    assert "--fingertip-radius" in lines[0]


def test_grasp_says_which_of_several_bodies_it_planned_on(mug, tmp_path) -> None:
    import trimesh

    one = load_mesh(mug)
    other = one.copy()
    other.apply_translation([2.0 * one.extents[0], 0.0, 0.0])
    path = tmp_path / "two_mugs.stl"
    trimesh.util.concatenate([one, other]).export(path)
    text = run("grasp", str(path))
    assert text.returncode == 0, text.stderr
    assert any(line.startswith("note") and "2 separate bodies" in line
               for line in text.stdout.splitlines())
    data = grasp_json(str(path))
    assert data["body"]["count"] == 2 and data["body"]["ignored_bodies"] == 1
    assert any("2 separate bodies" in note for note in data["notes"])
