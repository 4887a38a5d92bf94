"""The per-strategy rates (``plan_info["strategy"]``) on hand-made trial records with a known
answer: which trials each strategy counts, and the report's table of them."""

from __future__ import annotations

from typing import Any

from benchmarks.report import render_report
from benchmarks.summary import summarize


def _record(planner: str, strategy: str | None, success: bool) -> dict[str, Any]:
    info = {} if strategy is None else {"strategy": strategy}
    return {"key": f"{planner}|{id(object())}", "corpus": "synthetic", "object": "o",
            "category": "c", "has_handle": True, "labelled": True, "planner": planner,
            "trial": 0, "status": "ok", "success": success, "lifted": success,
            "reason": "held" if success else "dropped_on_shake", "plan_time": 0.1,
            "timings": {}, "plan_info": info, "handle_contact_rate": 1.0, "sim": {},
            "fallback": False}


def _records() -> list[dict[str, Any]]:
    """handle: loop 1 of 3, bar 2 of 2, body 0 of 1; hull-best reports no strategy."""
    return ([_record("handle", "loop", s) for s in (True, False, False)]
            + [_record("handle", "bar", True) for _ in range(2)]
            + [_record("handle", "body", False)]
            + [_record("hull-best", None, True) for _ in range(3)])


def test_each_strategy_counts_its_own_trials() -> None:
    strategies = summarize(_records(), ["handle", "hull-best"])["strategies"]
    counts = {k: (v["handle"]["successes"], v["handle"]["trials"]) for k, v in strategies.items()}
    assert counts == {"bar": (2, 2), "body": (0, 1), "loop": (1, 3)}
    assert all("hull-best" not in v for v in strategies.values())


def test_no_strategy_block_when_no_plan_reports_one() -> None:
    summary = summarize([_record("hull-best", None, True)], ["hull-best"])
    assert "strategies" not in summary
    assert "## Per grasp strategy" not in render_report({**summary, **_report_fields()})


def test_the_report_tabulates_the_strategies() -> None:
    summary = summarize(_records(), ["handle", "hull-best"])
    text = render_report({**summary, **_report_fields()})
    section = text.split("## Per grasp strategy", 1)[1].split("\n## ", 1)[0]
    assert "| strategy | handle |" in section  # only the planners that report one
    assert "| loop | 1/3 " in section and "| bar | 2/2 " in section


def _report_fields() -> dict[str, Any]:
    """What render_report reads beyond the summary (the runner adds these)."""
    return {"config": {"corpora": ["synthetic"], "planners": ["handle", "hull-best"],
                       "trials": 1, "fingers": 4, "mu": 0.5, "sets": 200, "seed": 0},
            "machine": {"cpu": "test", "cores": 1, "executor": "local", "workers": 1},
            "wall_time": 1.0, "objects": 1}
