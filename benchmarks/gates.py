"""Success-rate gates: minimum rates per planner, checked in a file (``benchmarks/gates.toml``).

A gate file has one section per bench it gates: ``[full]`` for the default full run
(``handlegrasp bench --gates``, ``make bench``) and ``[ci]`` for the small bench the test suite
runs (its settings live beside its gates). Each section maps a metric (``success_rate``,
``lift_rate``) to ``{planner = minimum}``; the numbers are measured rates minus a stated margin.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from handlegrasp.errors import BenchError

__all__ = ["GATES_FILE", "METRICS", "load_gates", "check_gates"]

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
    for metric in METRICS:
        for planner, value in table.get(metric, {}).items():
            if not (isinstance(value, int | float) and 0.0 <= value <= 1.0):
                raise BenchError(f"{p} [{section}.{metric}] {planner} = {value!r}: "
                                 "a gate is a rate in [0, 1]")
    return table


def check_gates(summary: dict[str, Any], gates: dict[str, Any]) -> list[str]:
    """Every gate the summary falls below, as one line each (empty: all passed). A gated
    planner missing from the summary fails its gate."""
    failures = []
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
