"""``bench --planner-option FIELD=VALUE``: plan_grasp's settings changed for one run, checked,
recorded, and carried by the planner instance to a spawned worker process."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import numpy as np
import pytest

from benchmarks.errors import BenchError
from benchmarks.plan_options import option_fields, plan_options
from benchmarks.planners import get_planner
from benchmarks.report import changed_settings
from benchmarks.runner import RUN_FILE, TRIALS_FILE, BenchConfig, make_tasks, run_bench
from handlegrasp.cli import main
from handlegrasp.mesh import load_mesh
from handlegrasp.synthesis.config import SynthesisConfig

MUG = Path(__file__).resolve().parents[1] / "handlegrasp" / "assets" / "mug.off"
#: a brace threshold no grasp's gravity score reaches: the plan must then try the braced
#: strategy, and its note says against which threshold
ALWAYS_BRACE = 100.0


def test_unknown_field_is_one_error_line_listing_the_valid_ones(capsys, tmp_path) -> None:
    code = main(["bench", "--planner-option", "synthesis.no_such=1", "--out", str(tmp_path)])
    err = capsys.readouterr().err.splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("error: ")
    assert "synthesis.no_such" in err[0] and "synthesis.brace_below" in err[0]
    assert not any(tmp_path.iterdir())  # refused before anything ran


def test_fields_and_values_are_checked() -> None:
    fields = option_fields()
    assert "synthesis.spin" in fields and "fit_points" in fields
    assert "edges" not in fields and "fingertip_radius" not in fields  # the bench sets them
    with pytest.raises(BenchError, match="spin"):
        plan_options({"synthesis.spin": -1})
    with pytest.raises(BenchError, match="no planner|none of the planners"):
        BenchConfig(planners=("hull-best",), planner_options={"synthesis.spin": 0})
    opts = plan_options({"synthesis.spin": 0, "synthesis.brace_below": 0, "fit_points": 900})
    assert opts == {"fit_points": 900,
                    "synthesis": SynthesisConfig(spin=0.0, brace_below=0.0)}


def test_recorded_in_the_run_identity_and_the_report_line() -> None:
    plain = BenchConfig(planners=("handle",))
    changed = BenchConfig(planners=("handle",), planner_options={"synthesis.spin": 0})
    assert "planner_options" not in plain.identity()  # earlier runs' folders still resume
    assert changed.identity()["planner_options"] == {"synthesis.spin": 0}
    cfg = {**changed.to_dict(), "harness": {**changed.harness, "arm_inertia": 0}}
    assert changed_settings(cfg) == ["harness arm_inertia=0", "planner option synthesis.spin=0"]
    assert changed_settings(plain.to_dict()) == []


def test_only_the_planners_that_run_plan_grasp_get_them(tmp_path) -> None:
    config = BenchConfig(corpora=("synthetic",), planners=("handle", "hull-best"), limit=1,
                         trials=1, out=str(tmp_path), planner_options={"synthesis.spin": 0})
    from benchmarks.corpora import get_corpus

    tasks = make_tasks(config, get_corpus("synthetic").objects(1), tmp_path)
    by_name = {t.planner.name: t.planner for t in tasks}
    assert by_name["handle"].options == {"synthesis.spin": 0}
    assert by_name["hull-best"].options == {}


def test_the_option_travels_in_the_pickled_planner_and_changes_the_plan() -> None:
    planner = get_planner("handle", options={"synthesis.brace_below": ALWAYS_BRACE})
    shipped = pickle.loads(pickle.dumps(planner))  # what a worker process receives
    mesh = load_mesh(MUG)
    got = shipped.plan(mesh, fingers=4, mu=0.5, gravity=np.array([0.0, 0.0, -1.0]),
                       rng=np.random.default_rng(0), seed=0)
    assert got.info["options"] == {"synthesis.brace_below": ALWAYS_BRACE}
    assert any(f"(below {ALWAYS_BRACE:g})" in n for n in got.info.get("notes", []))
    default = get_planner("handle").plan(mesh, fingers=4, mu=0.5,
                                         gravity=np.array([0.0, 0.0, -1.0]),
                                         rng=np.random.default_rng(0), seed=0)
    assert "options" not in default.info


@pytest.mark.slow
def test_a_spawned_worker_plans_with_the_option(tmp_path) -> None:
    """A 1-object, 1-trial run on a pool of 2 spawned processes: the trial's plan was made with
    the changed setting, and run.json and the report say what the run changed."""
    out = tmp_path / "run"
    config = BenchConfig(corpora=("synthetic",), planners=("handle",), limit=1, trials=1,
                         out=str(out), workers=2, replays=False, gallery=0,
                         planner_options={"synthesis.brace_below": ALWAYS_BRACE})
    run_bench(config, progress=False, log=lambda _: None)
    (record,) = [json.loads(line) for line in (out / TRIALS_FILE).read_text().splitlines()]
    assert record["status"] == "ok", record.get("error")
    assert record["plan_info"]["options"] == {"synthesis.brace_below": ALWAYS_BRACE}
    assert any(f"(below {ALWAYS_BRACE:g})" in n for n in record["plan_info"].get("notes", []))
    run = json.loads((out / RUN_FILE).read_text())
    assert run["config"]["planner_options"] == {"synthesis.brace_below": ALWAYS_BRACE}
    assert "`planner option synthesis.brace_below=100.0`" in (out / "report.md").read_text()
