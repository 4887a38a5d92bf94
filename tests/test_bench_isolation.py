"""Crash and timeout isolation: a planner that aborts its process (as CoACD's C++ assertions do),
one that raises and one that hangs are recorded with their error, and the real trials of the same
run, in the same process pool, finish normally."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from benchmarks.planners import PLANNERS, PlannedGrasp, Planner, register
from benchmarks.runner import BenchConfig, read_records, run_bench

pytestmark = pytest.mark.slow  # every test here runs the bench's trials in MuJoCo

TIMEOUT = 30.0  # s: room for the real trial on a loaded 2-core CI machine (3 s timed out there)
HANG = 300.0  # s: the hanging planner sleeps far longer than the limit
WORKERS = 2
OBJECTS = 1  # each abort costs two pool restarts


class AbortPlanner(Planner):
    """Kills its own process with SIGABRT, like a failed C++ assertion."""

    name = "test-abort"

    def plan(self, mesh, **kw) -> PlannedGrasp:  # noqa: ANN001
        os.abort()


class RaisePlanner(Planner):
    """A bug: an exception that is not a planning failure."""

    name = "test-raise"

    def plan(self, mesh, **kw) -> PlannedGrasp:  # noqa: ANN001
        raise ZeroDivisionError("a bug in the planner")


class HangPlanner(Planner):
    """Never returns within the trial's time limit."""

    name = "test-hang"

    def plan(self, mesh, **kw) -> PlannedGrasp:  # noqa: ANN001
        time.sleep(HANG)
        return PlannedGrasp(np.zeros((4, 3)), np.ones((4, 3)))


FAULTY = (AbortPlanner, RaisePlanner, HangPlanner)


@pytest.fixture()
def faulty_planners():
    for cls in FAULTY:
        register(cls)
    yield [cls.name for cls in FAULTY]
    for cls in FAULTY:
        PLANNERS.pop(cls.name, None)


def test_faulty_trials_recorded_and_run_goes_on(faulty_planners, tmp_path) -> None:
    config = BenchConfig(corpora=("synthetic",), planners=("random", *faulty_planners),
                         trials=1, limit=OBJECTS, out=str(tmp_path), workers=WORKERS,
                         timeout=TIMEOUT, replays=False, gallery=0)
    result = run_bench(config, progress=False, log=lambda _: None)
    records = read_records(tmp_path / "trials.jsonl")
    assert len(records) == OBJECTS * 4 == len(result.records)
    by_planner: dict[str, list[dict]] = {}
    for r in records.values():
        by_planner.setdefault(r["planner"], []).append(r)
    for r in by_planner["test-abort"]:
        assert r["status"] == "error" and r["reason"] == "crash" and "died" in r["error"]
    for r in by_planner["test-raise"]:
        assert r["status"] == "error" and r["stage"] == "plan"
        assert r["error"].startswith("ZeroDivisionError") and r["traceback"]
    for r in by_planner["test-hang"]:
        assert r["status"] == "timeout" and f"{TIMEOUT:g} s" in r["error"]
        assert r["wall_time"] < HANG / 2
    for r in by_planner["random"]:  # the real trials ran to the end despite their neighbours
        assert r["status"] == "ok" and r["stage"] == "done" and r["reason"]
    assert result.summary["planners"]["test-abort"]["statuses"] == {"error": OBJECTS}
    assert result.summary["planners"]["test-abort"]["success_rate"] == 0.0
