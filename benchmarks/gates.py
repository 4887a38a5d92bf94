"""Success-rate gates: minimum rates per planner, checked in a file (``benchmarks/gates.toml``).

A gate file has one section per bench it gates: ``[full]`` for the default full run
(``handlegrasp bench --gates``, ``make bench``) and ``[ci]`` for the small bench the test suite
runs (its settings live beside its gates). Each section maps a metric (``success_rate``,
``lift_rate``) to ``{planner = minimum}``; the numbers are measured rates minus a stated margin.

Every section also gates decomposition fallbacks: a trial simulated on one convex hull because
CoACD failed does not test its grasp, so any object of the corpora listed in ``no_fallback``
(default :data:`~benchmarks.runner.DEFAULT_CORPORA`; ``no_fallback = []`` turns it off) that
fell back fails the gates, naming the objects.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from benchmarks.errors import BenchError

__all__ = ["GATES_FILE", "METRICS", "load_gates", "check_gates", "fallback_corpora"]

GATES_FILE = Path(__file__).resolve().with_name("gates.toml")
METRICS = ("success_rate", "lift_rate", "handle_contact_rate")


def _toml() -> Any:
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        try:
            import tomli as tomllib  # type: ignore[no-redef]
        except ModuleNotFoundError as exc:
            raise BenchError("reading gates on Python 3.10 needs tomli: pip install tomli") from exc
    return tomllib


def load_gates(path: str | os.PathLike[str] | None = None, section: str = "full") -> dict[str, Any]:
    """The ``section`` table of a gates file (default :data:`GATES_FILE`).

    Raises
    ------
    BenchError
        The file or the section is missing, or a gate is not a rate in [0, 1].
    """
    p = Path(path) if path else GATES_FILE
    if not p.is_file():
        raise BenchError(f"{p}: no gates file")
    with p.open("rb") as fh:
        data = _toml().load(fh)
    if section not in data:
        raise BenchError(f"{p} has no [{section}] section; sections: {', '.join(data) or 'none'}")
    table = data[section]
    corpora = table.get("no_fallback", [])
    if not (isinstance(corpora, list) and all(isinstance(c, str) for c in corpora)):
        raise BenchError(f"{p} [{section}] no_fallback = {corpora!r}: a list of corpus names")
    for metric in METRICS:
        for planner, value in table.get(metric, {}).items():
            if not (isinstance(value, int | float) and 0.0 <= value <= 1.0):
                raise BenchError(f"{p} [{section}.{metric}] {planner} = {value!r}: "
                                 "a gate is a rate in [0, 1]")
    return table


def fallback_corpora(gates: dict[str, Any]) -> tuple[str, ...]:
    """The corpora whose objects may not fall back (``no_fallback``, default the bench's
    default corpora)."""
    if "no_fallback" in gates:
        return tuple(gates["no_fallback"])
    from .runner import DEFAULT_CORPORA

    return DEFAULT_CORPORA


def check_gates(summary: dict[str, Any], gates: dict[str, Any]) -> list[str]:
    """Every gate the summary falls below, as one line each (empty: all passed). A gated
    planner missing from the summary fails its gate; an object of a :func:`fallback_corpora`
    corpus simulated on the single-hull decomposition fallback fails the fallback gate."""
    failures = []
    corpora = fallback_corpora(gates)
    fell = {uid: k for uid, k in (summary.get("fallbacks") or {}).items()
            if uid.split("/", 1)[0] in corpora}
    if fell:
        names = ", ".join(f"{uid} ({k} trial{'s' * (k != 1)})" for uid, k in fell.items())
        failures.append(f"decomposition fell back to ONE convex hull for {len(fell)} object(s) "
                        f"of {', '.join(corpora)} (their trials do not test the planned "
                        f"grasps): {names}")
    for metric in METRICS:
        for planner, minimum in gates.get(metric, {}).items():
            block = summary.get("planners", {}).get(planner)
            if not block or not block.get("trials"):
                failures.append(f"{planner}: not in this run (gate {metric} >= {minimum:.2f})")
                continue
            value = block.get(metric)
            if value is None:  # e.g. no labelled object in the run: the gate cannot be checked
                failures.append(f"{planner}: no {metric} in this run (gate >= {minimum:.2f})")
            elif value < minimum:
                failures.append(f"{planner}: {metric} {value:.3f} < gate {minimum:.3f} "
                                f"({block['trials']} trials)")
    return failures
