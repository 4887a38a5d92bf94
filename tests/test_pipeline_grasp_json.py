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


# Keys the plan's JSON had before it carried a schema: they keep their meaning.
V1_KEYS = {"contacts", "normals", "handle", "grasp_part", "parts", "force_closure", "timings",
           "mu", "fingers", "seed", "notes", "frame"}
V1_PART_KEYS = {"n_faces", "area", "superquadric", "shape_class", "code", "score"}


def test_plan_json_names_its_numbers_and_says_its_schema(mug) -> None:
    import handlegrasp
    from handlegrasp import plan_grasp
    from handlegrasp.coding import CODE_NAMES
    from handlegrasp.plan import PLAN_SCHEMA
    from handlegrasp.superquadric.model import PARAM_NAMES

    data = grasp_json(mug, "--seed", "0", "--gravity", "0", "0", "-9.81")
    assert V1_KEYS <= set(data)
    assert data["schema"] == PLAN_SCHEMA and data["handlegrasp_version"] == handlegrasp.__version__
    assert "own units" in data["units"]["length"]
    assert data["names"]["superquadric"] == list(PARAM_NAMES) and len(PARAM_NAMES) == 15
    assert data["names"]["code"] == list(CODE_NAMES) and len(CODE_NAMES) == 8
    for part in data["parts"]:
        assert V1_PART_KEYS <= set(part)
        assert list(part["code_by_name"].values()) == part["code"]
        if part["superquadric"] is None:
            assert part["superquadric_by_name"] is None and part["fit_error"]
        else:
            assert list(part["superquadric_by_name"]) == list(PARAM_NAMES)
            assert list(part["superquadric_by_name"].values()) == part["superquadric"]
            assert part["fit_error"] is None
    assert data["gravity"] == [0.0, 0.0, -1.0]  # the unit direction used
    assert data["input_path"] == mug
    plan = plan_grasp(mug, seed=0, gravity=(0, 0, -9.81))  # what the library returns
    assert data["handle_faces"] == plan.parts[plan.handle].faces.tolist()
    assert data["grasp_part_faces"] == plan.parts[plan.grasp_part].faces.tolist()
    assert len(data["handle_faces"]) == data["parts"][data["handle"]]["n_faces"]
    assert data["body"]["count"] == 1
    assert data["handle_found"] is True and data["no_handle_reason"] is None
    no_gravity = grasp_json(mug, "--seed", "0")
    assert no_gravity["gravity"] is None


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")  # the sheet has no volume
def test_plan_json_says_why_a_part_has_no_superquadric(tmp_path) -> None:
    import trimesh

    path = tmp_path / "sheet.stl"
    # too thin for a 3-D spread of points: no fit (a 0.1 mm sheet is fitted by a thin slab)
    trimesh.creation.box((0.2, 0.05, 1e-8)).export(path)
    data = grasp_json(str(path))
    (part,) = data["parts"]
    assert part["superquadric"] is None and "coplanar" in part["fit_error"]
    assert data["input_path"] == str(path)
