"""The benchmark runner on real parts: two synthetic objects, the `random` planner, the MuJoCo
harness. Outputs, resume after a kill, refusal to mix settings, the CLI and replay listing."""

from __future__ import annotations

import json
import os
import shutil
from ctypes.util import find_library
from pathlib import Path

import numpy as np
import pytest

from benchmarks.errors import BenchError
from benchmarks.report import list_replays
from benchmarks.runner import TRIALS_FILE, BenchConfig, read_records, run_bench
from handlegrasp.cli import main

OBJECTS = 2  # synthetic objects per run: enough for two categories, cheap (CoACD is cached)
TRIALS = 1
# Every output the issue asks for, by file name.
OUTPUTS = ("trials.jsonl", "summary.json", "report.md", "objects.json", "success_by_planner.png",
           "success_by_category.png", "plan_time.png")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _config(out: Path, **kw: object) -> BenchConfig:
    base = dict(corpora=("synthetic",), planners=("random",), trials=TRIALS, limit=OBJECTS,
                out=str(out), executor="local", workers=1, gallery=1)
    base.update(kw)
    return BenchConfig(**base)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("bench") / "run"
    return out, run_bench(_config(out), progress=False, log=lambda _: None)


@pytest.mark.slow
def test_outputs_written(run) -> None:
    out, result = run
    for name in OUTPUTS:
        assert (out / name).is_file(), name
    for name in OUTPUTS:
        if name.endswith(".png"):
            assert (out / name).read_bytes()[:8] == PNG_MAGIC
    lines = (out / TRIALS_FILE).read_text().splitlines()
    assert len(lines) == OBJECTS * TRIALS == len(result.records) == result.ran
    records = [json.loads(line) for line in lines]
    assert {r["status"] for r in records} == {"ok"}  # random always plans; the sim ran
    objects = json.loads((out / "objects.json").read_text())
    assert len(objects) == OBJECTS and all(o["decomposition"]["ok"] for o in objects)
    assert all(r["planner"] == "random" and r["labelled"] for r in records)
    # the random planner's contacts are somewhere on the object: a rate in [0, 1] per trial
    assert all(0.0 <= r["handle_contact_rate"] <= 1.0 for r in records)
    # the realistic mass model (the default): the synthetic mug and cup are ceramic shells, and
    # the mass simulated is the one recorded
    assert all(r["mass_source"].startswith("shell ") and "ceramic" in r["mass_source"]
               for r in records)
    assert all(r["mass"] == r["sim"]["mass"] > 0 for r in records)
    summary = json.loads((out / "summary.json").read_text())
    assert {m["mass"] for m in summary["masses"].values()} == {r["mass"] for r in records}
    assert "## Masses" in (out / "report.md").read_text()


@pytest.mark.skipif(find_library("OSMesa") is None and not os.environ.get("DISPLAY"),
                    reason="no OpenGL here for MuJoCo's off-screen renderer")
@pytest.mark.slow
def test_snapshot_gallery(run) -> None:
    out, result = run
    shots = sorted((out / "snapshots").glob("*.png"))
    assert len(shots) == 1  # gallery=1
    assert shots[0].read_bytes()[:8] == PNG_MAGIC == (out / "gallery.png").read_bytes()[:8]
    assert result.files["gallery"] == "gallery.png"


@pytest.mark.slow
def test_summary_matches_records(run) -> None:
    out, result = run
    summary = json.loads((out / "summary.json").read_text())
    block = summary["planners"]["random"]
    held = sum(r["success"] for r in result.records)
    assert block["trials"] == OBJECTS * TRIALS and block["successes"] == held
    assert block["success_rate"] == pytest.approx(held / (OBJECTS * TRIALS))
    lo, hi = block["success_ci"]
    assert 0.0 <= lo <= block["success_rate"] <= hi <= 1.0
    assert set(summary["corpora"]) == {"synthetic"}
    assert len(summary["categories"]) == OBJECTS  # one template per object
    assert summary["machine"]["cores"] >= 1 and summary["config"]["trials"] == TRIALS
    assert "lift_rate" in block and block["plan_time_median"] > 0
    # CPU seconds of the planning process, recorded beside the wall time of every planned trial
    planned = [r for r in result.records if r["plan_time"] is not None]
    assert planned and all(r["plan_cpu"] is not None and r["plan_cpu"] >= 0 for r in planned)
    assert block["plan_cpu_median"] == pytest.approx(
        float(np.median([r["plan_cpu"] for r in planned if r["planner"] == "random"])))
    report = (out / "report.md").read_text()
    assert "| random |" in report and "Wilson" in report


@pytest.mark.slow
def test_replays_per_trial_and_cli_lists_them(run, capsys: pytest.CaptureFixture) -> None:
    out, result = run
    replays = list_replays(out)
    assert len(replays) == OBJECTS * TRIALS
    assert {Path(r["rrd"]) for r in result.records} == set(replays)
    assert main(["replay", str(out)]) == 0
    printed = capsys.readouterr().out.split()
    assert [Path(p) for p in printed] == replays


@pytest.mark.slow
def test_resume_skips_done_and_survives_torn_line(run, tmp_path: Path) -> None:
    out, first = run
    copy = tmp_path / "resumed"
    shutil.copytree(out, copy)
    lines = (copy / TRIALS_FILE).read_text().splitlines(keepends=True)
    # a run killed while writing its second line: one whole record and half of the next
    (copy / TRIALS_FILE).write_text(lines[0] + lines[1][: len(lines[1]) // 2])
    assert len(read_records(copy / TRIALS_FILE)) == 1
    partial = run_bench(_config(copy, report_only=True, gallery=0), progress=False,
                        log=lambda _: None)
    assert partial.ran == 0 and partial.summary["trials_done"] == 1
    assert partial.summary["trials_expected"] == OBJECTS * TRIALS
    assert f"Incomplete run: 1 of {OBJECTS * TRIALS}" in (copy / "report.md").read_text()
    again = run_bench(_config(copy), progress=False, log=lambda _: None)
    assert again.ran == OBJECTS * TRIALS - 1 and again.skipped == 1
    assert len(read_records(copy / TRIALS_FILE)) == OBJECTS * TRIALS
    redo = {r["key"]: r for r in again.records}
    for r in first.records:  # the same seed gives the same trial, resumed or not
        assert redo[r["key"]]["success"] == r["success"]
        assert redo[r["key"]]["reason"] == r["reason"]
    third = run_bench(_config(copy), progress=False, log=lambda _: None)
    assert third.ran == 0 and third.skipped == OBJECTS * TRIALS
    assert third.summary["wall_time"] >= again.summary["wall_time"]  # time of all the runs


@pytest.mark.slow
def test_report_only_reads_the_runs_own_selection(run, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture) -> None:
    out, first = run
    copy = tmp_path / "reported"
    shutil.copytree(out, copy)
    # no corpus, planner or limit on the command line: the run's own (run.json), not the
    # bench's defaults (every planner over synthetic and YCB, no limit)
    assert main(["bench", "--report-only", "--quiet", "--gallery", "0", "--out", str(copy)]) == 0
    recorded = json.loads((copy / "run.json").read_text())["config"]
    assert recorded["corpora"] == ["synthetic"] and recorded["planners"] == ["random"]
    assert recorded["limit"] == OBJECTS
    summary = json.loads((copy / "summary.json").read_text())
    assert summary["trials_done"] == summary["trials_expected"] == len(first.records)
    assert f"{len(first.records)} trials (0 run now" in capsys.readouterr().out


@pytest.mark.slow
def test_resume_refuses_other_settings(run, tmp_path: Path) -> None:
    out, _ = run
    copy = tmp_path / "other"
    shutil.copytree(out, copy)
    with pytest.raises(BenchError, match="mu"):
        run_bench(_config(copy, mu=0.3), progress=False, log=lambda _: None)
    with pytest.raises(BenchError, match="mass_model"):  # masses change outcomes too
        run_bench(_config(copy, mass_model="volume"), progress=False, log=lambda _: None)
    # trials of an older protocol (its run.json has no protocol version) are refused too
    old = json.loads((copy / "run.json").read_text())
    old["identity"].pop("protocol")
    (copy / "run.json").write_text(json.dumps(old))
    with pytest.raises(BenchError, match="protocol"):
        run_bench(_config(copy), progress=False, log=lambda _: None)


def test_cli_bad_input_is_one_error_line(capsys: pytest.CaptureFixture, tmp_path: Path) -> None:
    assert main(["bench", "--corpus", str(tmp_path / "nowhere"), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: unknown corpus") and "synthetic" in err[0]
    assert main(["bench", "--planner", "nope", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown planner 'nope'" in err and "hull-random" in err
    assert main(["bench", "--up", "sideways", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown up axis 'sideways'" in err[0] and "'-y'" in err[0]
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--help"])
    assert exc.value.code == 0


def test_a_bad_harness_override_is_one_error_line_before_anything_runs(capsys, tmp_path) -> None:
    from handlegrasp.cli import main

    for override, named in (("no_such=3", "no_such"), ("shake_frequency=-1", "shake_frequency")):
        code = main(["bench", "--harness", override, "--planner", "random", "--limit", "1",
                     "--trials", "1", "--out", str(tmp_path)])
        err = capsys.readouterr().err.splitlines()
        assert code == 2 and len(err) == 1 and err[0].startswith("error: ") and named in err[0]
    with pytest.raises(BenchError, match="valid: .*shake_frequency"):
        BenchConfig(harness={"no_such": 3})
    assert not any(tmp_path.iterdir())  # refused before anything ran
