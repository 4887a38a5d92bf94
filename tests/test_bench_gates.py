"""CI gates: the small bench of ``benchmarks/gates.toml`` [ci] (a few synthetic and YCB objects,
`handle` and `hull-random`, one trial) must not fall below its checked-in success rates."""

from __future__ import annotations

from pathlib import Path

import pytest

from benchmarks.corpora import get_corpus
from benchmarks.errors import BenchError
from benchmarks.gates import GATES_FILE, check_gates, load_gates
from benchmarks.runner import BenchConfig, run_bench

GATED = {"handle", "hull-random"}  # the issue: the CI bench gates ours and the hull baseline


def test_gate_file_is_valid_and_gates_both_planners() -> None:
    gates = load_gates(GATES_FILE, "ci")
    assert GATED <= set(gates["success_rate"])
    assert set(gates["run"]["planners"]) == GATED
    assert max(gates["success_rate"].values()) > 0.0  # some gate can fail
    full = load_gates(GATES_FILE, "full")["success_rate"]
    assert GATED <= set(full) and all(0.0 < v < 1.0 for v in full.values())


def test_check_gates_reports_each_shortfall(tmp_path: Path) -> None:
    summary = {"planners": {"handle": {"trials": 10, "success_rate": 0.7, "lift_rate": 0.9}}}
    gates = {"success_rate": {"handle": 0.8, "hull-random": 0.1}, "lift_rate": {"handle": 0.9}}
    failures = check_gates(summary, gates)
    assert len(failures) == 2
    assert "handle: success_rate 0.700 < gate 0.800" in failures[0]
    assert "hull-random: not in this run" in failures[1]
    assert check_gates(summary, {"success_rate": {"handle": 0.7}}) == []
    bad = tmp_path / "gates.toml"
    bad.write_text("[full.success_rate]\nhandle = 1.5\n")
    with pytest.raises(BenchError, match="a rate in"):
        load_gates(bad, "full")
    with pytest.raises(BenchError, match="no \\[ci\\] section"):
        load_gates(bad, "ci")


def test_gates_fail_on_fallbacks_of_the_gated_corpora_only(tmp_path: Path) -> None:
    # the summary's fallback counts (summary.json["fallbacks"]): trials on one convex hull
    block = {"trials": 10, "success_rate": 0.9}
    summary = {"planners": {"handle": block},
               "fallbacks": {"ycb/025_mug": 3, "ycb/019_pitcher_base": 1, "mine/teapot": 2}}
    rates = {"success_rate": {"handle": 0.5}}
    (failure,) = check_gates(summary, rates)  # default: the bench's default corpora
    assert failure.startswith("decomposition fell back to ONE convex hull for 2 object(s)")
    assert "ycb/025_mug (3 trials)" in failure and "ycb/019_pitcher_base (1 trial)" in failure
    assert "mine/teapot" not in failure  # a folder corpus outside the gated ones
    (failure,) = check_gates(summary, {**rates, "no_fallback": ["mine"]})
    assert "mine/teapot (2 trials)" in failure and "ycb/" not in failure
    assert check_gates(summary, {**rates, "no_fallback": []}) == []  # explicitly off
    assert check_gates({**summary, "fallbacks": {}}, rates) == []
    for section in ("ci", "full"):  # the checked-in gates cover the default corpora
        assert set(load_gates(GATES_FILE, section)["no_fallback"]) == {"synthetic", "ycb"}
    bad = tmp_path / "gates.toml"
    bad.write_text('[full]\nno_fallback = "ycb"\n')
    with pytest.raises(BenchError, match="no_fallback"):
        load_gates(bad, "full")


@pytest.mark.slow
def test_ci_bench_meets_its_gates(tmp_path: Path) -> None:
    gates = load_gates(GATES_FILE, "ci")
    run = dict(gates["run"])
    for name in run["corpora"]:
        try:
            get_corpus(name)
        except BenchError as exc:
            pytest.skip(f"the CI bench needs corpus {name!r}: {exc}")
    config = BenchConfig(corpora=tuple(run.pop("corpora")), planners=tuple(run.pop("planners")),
                         objects=tuple(run.pop("objects", ())), out=str(tmp_path), replays=False,
                         gallery=0, **run)
    result = run_bench(config, progress=False, log=lambda _: None)
    assert result.ran == len(result.records) > 0
    for name in GATED:  # every gated trial ran to its end: a crash is a bug, not a failure
        statuses = result.summary["planners"][name]["statuses"]
        assert set(statuses) <= {"ok", "plan_failed"}, (name, statuses)
    failures = check_gates(result.summary, gates)
    assert not failures, "\n".join(failures)
