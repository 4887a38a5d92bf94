"""The combined score (held AND every contact on the true handle) on hand-made trial records
with a known answer: its counts, its denominator (labelled objects only, failed plans in it),
its Wilson interval, and where the report and the summary show it."""

from __future__ import annotations

from typing import Any

from benchmarks.report import render_report, summary_table
from benchmarks.summary import held_on_handle, summarize, wilson

#: the summary's rates are plain ratios of small counts
EXACT = 1e-12


def _record(corpus: str, planner: str, *, labelled: bool, success: bool,
            rate: float | None, status: str = "ok") -> dict[str, Any]:
    return {"key": f"{corpus}|{planner}|{id(object())}", "corpus": corpus, "object": "o",
            "category": "c", "has_handle": True, "labelled": labelled, "planner": planner,
            "trial": 0, "status": status, "success": success, "lifted": success,
            "reason": "held" if success else "dropped_on_shake", "plan_time": 0.1,
            "timings": {}, "handle_contact_rate": rate, "sim": {}, "fallback": False}


def _records() -> list[dict[str, Any]]:
    """handle on synthetic (labelled): 3 held all on the handle, 1 held with 3 of 4 on it, 1
    dropped with all on it, 1 plan failure -> 3 of 6. On ycb (not labelled): 4 held, none
    counted. hull-best on synthetic: 1 of 2 (one held on the body)."""
    syn = [_record("synthetic", "handle", labelled=True, success=True, rate=1.0)
           for _ in range(3)]
    syn += [_record("synthetic", "handle", labelled=True, success=True, rate=0.75),
            _record("synthetic", "handle", labelled=True, success=False, rate=1.0),
            _record("synthetic", "handle", labelled=True, success=False, rate=None,
                    status="plan_failed")]
    ycb = [_record("ycb", "handle", labelled=False, success=True, rate=None) for _ in range(4)]
    best = [_record("synthetic", "hull-best", labelled=True, success=True, rate=1.0),
            _record("synthetic", "hull-best", labelled=True, success=True, rate=0.5)]
    return syn + ycb + best


def test_held_on_handle_of_one_record() -> None:
    assert held_on_handle(_record("s", "p", labelled=True, success=True, rate=1.0))
    assert not held_on_handle(_record("s", "p", labelled=True, success=True, rate=0.75))
    assert not held_on_handle(_record("s", "p", labelled=True, success=False, rate=1.0))
    assert not held_on_handle(_record("s", "p", labelled=False, success=True, rate=None))


def test_known_answer_per_planner_and_corpus() -> None:
    summary = summarize(_records(), ["handle", "hull-best"])
    ours = summary["planners"]["handle"]
    assert (ours["held_on_handle"], ours["held_on_handle_trials"]) == (3, 6)
    assert abs(ours["held_on_handle_rate"] - 0.5) <= EXACT
    assert ours["held_on_handle_ci"] == list(wilson(3, 6))
    assert ours["labelled_trials"] == 5  # the contact rate's own count leaves out the failure
    assert ours["successes"] == 8  # success counts every corpus
    syn = summary["corpora"]["synthetic"]["handle"]
    assert (syn["held_on_handle"], syn["held_on_handle_trials"]) == (3, 6)
    ycb = summary["corpora"]["ycb"]["handle"]
    assert ycb["held_on_handle_trials"] == 0 and ycb["held_on_handle_rate"] is None
    best = summary["planners"]["hull-best"]
    assert (best["held_on_handle"], best["held_on_handle_trials"]) == (1, 2)
    target = next(t for t in summary["targets"] if t["name"] == "handle held on the handle")
    assert target["met"] is False and abs(target["value"] - 0.5) <= EXACT


def test_report_shows_it_in_the_main_table_and_per_corpus() -> None:
    summary = summarize(_records(), ["handle", "hull-best"])
    lo, hi = wilson(3, 6)
    cell = f"50.0% [{100 * lo:.0f}-{100 * hi:.0f}]"
    table = summary_table(summary)
    assert "held on the handle" in table.splitlines()[0]
    assert cell in next(ln for ln in table.splitlines() if ln.startswith("| handle |"))
    summary.update(config={"corpora": ["synthetic", "ycb"], "trials": 1, "fingers": 4,
                           "mu": 0.5, "sets": 200, "seed": 0},
                   machine={"cores": 2}, objects=2, wall_time=1.0)
    report = render_report(summary)
    section = report.split("## Held on the handle, per corpus")[1].split("\n## ")[0]
    assert f"| synthetic | 3/6 {cell} |" in section
    assert "| ycb |" not in section  # no labelled trial there
