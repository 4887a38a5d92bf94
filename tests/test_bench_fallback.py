"""No silent fallback in the bench: an object whose CoACD decomposition fails is simulated on
one convex hull, and the run says so everywhere (stderr once per object, trials.jsonl,
summary.json, report.md, the gates). Real parts: a synthetic object, the `random` planner and
the MuJoCo harness with too little time for CoACD's child process, so it really falls back."""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import pytest

import envs
from benchmarks.gates import GATES_FILE, check_gates, load_gates
from benchmarks.runner import TRIALS_FILE, BenchConfig, run_bench
from handlegrasp.errors import HandleGraspWarning

pytestmark = pytest.mark.slow  # every test here runs the bench's trials in MuJoCo

# CoACD runs in a child Python process, which takes far longer than this to start: every
# decomposition of the run times out and falls back to one convex hull.
NO_TIME_FOR_COACD = 0.01  # s
TRIALS = 2  # per object: the per-object count must count trials, not objects


def _config(out: Path, cache: Path, **kw: object) -> BenchConfig:
    base = dict(corpora=("synthetic",), planners=("random",), trials=TRIALS, limit=1,
                out=str(out), executor="local", workers=1, gallery=0, replays=False,
                harness={"coacd_timeout": NO_TIME_FOR_COACD, "coacd_attempts": 1,
                         "cache_dir": str(cache)})
    base.update(kw)
    return BenchConfig(**base)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def starved(tmp_path_factory: pytest.TempPathFactory):
    root = tmp_path_factory.mktemp("bench-fallback")
    lines: list[str] = []
    with warnings.catch_warnings():
        warnings.simplefilter("error", HandleGraspWarning)  # none may escape the bench
        result = run_bench(_config(root / "run", root / "coacd"), progress=False,
                           log=lines.append)
    return root / "run", result, lines


def test_every_trial_record_says_it_fell_back(starved) -> None:
    out, result, _ = starved
    records = [json.loads(line) for line in (out / TRIALS_FILE).read_text().splitlines()]
    assert len(records) == TRIALS and {r["status"] for r in records} == {"ok"}
    for r in records:
        assert r["fallback"] is True and r["sim"]["fallback"] is True and r["sim"]["n_hulls"] == 1
        assert r["sim"]["decomposition"]["method"] == "convex_hull"
        assert "timed out" in r["sim"]["decomposition"]["errors"][0]
        # a thinner finger is recorded too (TrialConfig.adapt_radius), one radius per finger
        radii = r["sim"]["fingertip_radii"]
        assert len(radii) == 4 and 0 <= r["sim"]["thinned_fingers"] <= len(radii)
        (w,) = r["warnings"]  # kept in the record, not printed by the worker
        assert w["category"] == envs.DecompositionFallbackWarning.__name__
        assert "ONE convex hull" in w["message"]


def test_fallback_is_printed_once_when_it_happens_and_in_the_closing_summary(starved) -> None:
    _, result, lines = starved
    uid = f"synthetic/{result.records[0]['object']}"
    now = [line for line in lines if line.startswith(f"bench: WARNING {uid}: CoACD failed")]
    assert len(now) == 1 and "timed out" in now[0]  # at the decomposition, not once per trial
    assert lines.index(now[0]) < lines.index(next(x for x in lines if "fallbacks:" in x))
    assert f"  {uid}: {TRIALS} of {TRIALS} simulated trials" in lines


def test_summary_and_report_count_fallbacks_per_object(starved) -> None:
    out, result, _ = starved
    uid = f"synthetic/{result.records[0]['object']}"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["fallbacks"] == {uid: TRIALS} and summary["fallbacks_total"] == TRIALS
    report = (out / "report.md").read_text()
    assert f"**Decomposition fallbacks: {TRIALS} trial(s) of 1 object(s)" in report
    section = report.split("## Decomposition fallbacks", 1)[1]
    assert re.search(rf"\| {re.escape(uid)} \| {TRIALS} \| [^|]*timed out", section)


def test_gates_fail_on_a_fallback_and_name_the_object(starved) -> None:
    _, result, _ = starved
    uid = f"synthetic/{result.records[0]['object']}"
    for section in ("ci", "full"):
        failures = check_gates(result.summary, load_gates(GATES_FILE, section))
        fell = [f for f in failures if f.startswith("decomposition fell back")]
        assert len(fell) == 1 and f"{uid} ({TRIALS} trials)" in fell[0], failures


def test_progress_bar_lines_are_whole(tmp_path: Path, capfd: pytest.CaptureFixture) -> None:
    # with the progress bar on and no log, the warning is written above the bar on stderr
    run_bench(_config(tmp_path / "run", tmp_path / "coacd", trials=1), progress=True)
    err = capfd.readouterr().err
    pieces = re.split(r"[\r\n]", err)
    assert any(p.startswith("bench: WARNING synthetic/") and "timed out" in p
               for p in pieces), err
    assert "DecompositionFallbackWarning" not in err  # no raw warning from a worker


def test_caught_warnings_passes_other_warnings_on_even_when_the_block_raises() -> None:
    import warnings

    from benchmarks.trial import caught_warnings
    from handlegrasp.errors import HandleGraspWarning

    into: list[dict[str, str]] = []
    with warnings.catch_warnings(record=True) as outside:
        warnings.simplefilter("always")
        with pytest.raises(RuntimeError), caught_warnings(into):
            warnings.warn("ours", HandleGraspWarning, stacklevel=1)
            warnings.warn("someone else's", DeprecationWarning, stacklevel=1)
            raise RuntimeError("the trial crashed")
    assert into == [{"category": "HandleGraspWarning", "message": "ours"}]
    assert [(w.category, str(w.message)) for w in outside] == [
        (DeprecationWarning, "someone else's")]
