"""Numbers from trial records: success rates with Wilson intervals, per planner, corpus and
category; handle-contact rates; planning time per stage; the issue's targets.

A trial counts in the denominator whatever happened to it: a planner that finds no grasp, a
trial that crashed or timed out, all count as failures (their numbers are listed separately).
The combined score, *held on the handle*, is the share of trials that held AND had every
planned contact on the true handle, over the trials of objects whose handle faces are known
(``labelled``); a plan that failed on such an object counts in its denominator.
Trials simulated on the single-hull decomposition fallback are counted per object
(``fallbacks``): they stay in the rates, but the rates of those objects do not measure the
planned grasps.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = ["wilson", "rate_block", "held_on_handle", "summarize", "check_targets",
           "object_masses", "fallback_counts", "fell_back", "TARGETS", "Z95"]

Z95 = 1.959963984540054  # two-sided 95% normal quantile

#: the issue's targets for the full default bench
TARGETS = {
    "handle_success": 0.90,  # lift-and-shake success of `handle`
    "lift_over_hull_random": 0.15,  # points above `hull-random`
    "handle_contacts": 0.95,  # contacts on the true handle, where labels exist
    "held_on_handle": 0.85,  # held AND every contact on the true handle, where labels exist
    "plan_time_median": 1.0,  # seconds per object
}


def wilson(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion: ``(low, high)``; ``(0, 1)`` for no trials.

    scipy's (``binomtest(k, n).proportion_ci(method="wilson")``) at the confidence level whose
    two-sided normal quantile is ``z`` (:data:`Z95`: 95%). It is exactly 0 below at ``k = 0``
    and exactly 1 above at ``k = n``.
    """
    if trials <= 0:
        return 0.0, 1.0
    from scipy.stats import binomtest

    level = math.erf(z / math.sqrt(2.0))  # 0.95 exactly for Z95
    ci = binomtest(int(successes), int(trials)).proportion_ci(confidence_level=level,
                                                             method="wilson")
    return float(ci.low), float(ci.high)


def _median(values: Sequence[float]) -> float | None:
    return float(np.median(values)) if len(values) else None


def _quantile(values: Sequence[float], q: float) -> float | None:
    return float(np.quantile(values, q)) if len(values) else None


def held_on_handle(record: dict[str, Any]) -> bool:
    """Whether a trial held (lift-and-shake success) with every planned contact on the true
    handle (False when the object's handle is unknown or no grasp was planned)."""
    rate = record.get("handle_contact_rate")
    return bool(record.get("success")) and rate is not None and float(rate) >= 1.0


def rate_block(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Success, lift, planning-time and handle-contact figures of a group of trials, and the
    combined score (``held_on_handle*``: over the trials of labelled objects)."""
    n = len(records)
    k = sum(bool(r.get("success")) for r in records)
    lifted = sum(bool(r.get("lifted")) for r in records)
    times = [float(r["plan_time"]) for r in records if r.get("plan_time") is not None]
    cpu = [float(r["plan_cpu"]) for r in records if r.get("plan_cpu") is not None]
    rates = [float(r["handle_contact_rate"]) for r in records
             if r.get("handle_contact_rate") is not None]
    lo, hi = wilson(k, n)
    llo, lhi = wilson(lifted, n)
    labelled = [r for r in records if r.get("labelled")]
    both = sum(held_on_handle(r) for r in labelled)
    blo, bhi = wilson(both, len(labelled))
    return {
        "trials": n, "successes": k, "success_rate": k / n if n else None,
        "success_ci": [lo, hi], "lifted": lifted, "lift_rate": lifted / n if n else None,
        "lift_ci": [llo, lhi],
        "plan_time_median": _median(times), "plan_time_p90": _quantile(times, 0.9),
        "plan_cpu_median": _median(cpu), "plan_cpu_p90": _quantile(cpu, 0.9),
        "handle_contact_rate": float(np.mean(rates)) if rates else None,
        "all_on_handle_rate": float(np.mean([r >= 1.0 for r in rates])) if rates else None,
        "labelled_trials": len(rates),
        "held_on_handle": both, "held_on_handle_trials": len(labelled),
        "held_on_handle_rate": both / len(labelled) if labelled else None,
        "held_on_handle_ci": [blo, bhi],
        "statuses": dict(Counter(str(r.get("status")) for r in records)),
        "reasons": dict(Counter(str(r.get("reason")) for r in records)),
    }


def _stages(records: Iterable[dict[str, Any]]) -> dict[str, float]:
    by: dict[str, list[float]] = {}
    for r in records:
        for stage, seconds in (r.get("timings") or {}).items():
            by.setdefault(stage, []).append(float(seconds))
    return {stage: float(np.median(v)) for stage, v in by.items()}


def _group(records: Iterable[dict[str, Any]], *keys: str) -> dict[tuple[Any, ...], list[dict]]:
    out: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for r in records:
        out.setdefault(tuple(r.get(k) for k in keys), []).append(r)
    return out


def fell_back(record: dict[str, Any]) -> bool:
    """Whether a trial was simulated on the single-hull decomposition fallback (records written
    before the top-level ``fallback`` field existed say so in ``sim.fallback``)."""
    sim = record.get("sim") or {}
    return bool(sim) and bool(record.get("fallback", sim.get("fallback")))


def fallback_counts(records: Iterable[dict[str, Any]]) -> dict[str, int]:
    """``corpus/name -> trials simulated on the single-hull decomposition fallback``, for every
    object with one or more, sorted (``summary.json["fallbacks"]``; see :func:`fell_back`)."""
    out: dict[str, int] = {}
    for r in records:
        if fell_back(r):
            uid = f"{r['corpus']}/{r['object']}"
            out[uid] = out.get(uid, 0) + 1
    return dict(sorted(out.items()))


def object_masses(records: Iterable[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """``corpus/name -> {category, mass, source}`` of every object whose trials recorded a
    mass (``benchmarks.mass``; the last such trial's), sorted."""
    out: dict[str, dict[str, Any]] = {}
    for r in records:
        if r.get("mass") is not None:
            out[f"{r['corpus']}/{r['object']}"] = {"category": r.get("category"),
                                                    "mass": float(r["mass"]),
                                                    "source": r.get("mass_source")}
    return dict(sorted(out.items()))


def summarize(records: Sequence[dict[str, Any]], planners: Sequence[str]) -> dict[str, Any]:
    """The ``planners``, ``corpora``, ``categories``, ``handled``, ``stages``, ``masses``,
    ``targets``, ``strategies`` (``{strategy: {planner: rates}}`` over the trials whose plan
    says how it fits the handle, ``plan_info["strategy"]``; absent when none does),
    ``fallbacks`` (``{corpus/name: trials on the single-hull fallback}``) and
    ``fallbacks_total`` blocks of ``summary.json`` (planners in the given order; unknown ones
    appended)."""
    order = list(planners) + sorted({r["planner"] for r in records} - set(planners))
    by_planner = _group(records, "planner")
    out: dict[str, Any] = {"planners": {}, "corpora": {}, "categories": {}, "handled": {},
                           "stages": {}}
    for name in order:
        group = by_planner.get((name,), [])
        out["planners"][name] = rate_block(group)
        out["stages"][name] = _stages(group)
    for (corpus, name), group in sorted(_group(records, "corpus", "planner").items(),
                                        key=lambda kv: (kv[0][0], order.index(kv[0][1]))):
        out["corpora"].setdefault(corpus, {})[name] = rate_block(group)
    for (corpus, cat, name), group in sorted(
            _group(records, "corpus", "category", "planner").items(),
            key=lambda kv: (kv[0][0], kv[0][1], order.index(kv[0][2]))):
        out["categories"].setdefault(f"{corpus}/{cat}", {})[name] = rate_block(group)
    for (handled, name), group in _group(records, "has_handle", "planner").items():
        label = {True: "with handle", False: "without handle"}.get(handled, "unknown")
        out["handled"].setdefault(label, {})[name] = rate_block(group)
    strategies = [r for r in records if (r.get("plan_info") or {}).get("strategy")]
    for (name,), group in sorted(_group(strategies, "planner").items(),
                                 key=lambda kv: order.index(kv[0][0])):
        for strategy in sorted({r["plan_info"]["strategy"] for r in group}):
            out.setdefault("strategies", {}).setdefault(strategy, {})[name] = rate_block(
                [r for r in group if r["plan_info"]["strategy"] == strategy])
    out["masses"] = object_masses(records)
    out["targets"] = check_targets(out["planners"])
    out["fallbacks"] = fallback_counts(records)
    out["fallbacks_total"] = sum(out["fallbacks"].values())
    return out


def check_targets(planners: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """The issue's targets against the measured numbers: a list of ``{name, target, value,
    met}`` (``met`` None where the planners needed were not run)."""
    ours, base = planners.get("handle"), planners.get("hull-random")
    rows = []

    def row(name: str, target: str, value: float | None, met: bool | None) -> None:
        rows.append({"name": name, "target": target, "value": value, "met": met})

    if ours and ours["trials"]:
        s = ours["success_rate"]
        row("handle lift-and-shake success", ">= 90%", s, s >= TARGETS["handle_success"])
        if base and base["trials"]:
            gap = s - base["success_rate"]
            row("handle minus hull-random", ">= 15 points", gap,
                gap >= TARGETS["lift_over_hull_random"] - 1e-12)
        h = ours["handle_contact_rate"]
        row("handle contacts on the true handle", ">= 95%", h,
            None if h is None else h >= TARGETS["handle_contacts"])
        b = ours["held_on_handle_rate"]
        row("handle held on the handle", ">= 85%", b,
            None if b is None else b >= TARGETS["held_on_handle"])
        t = ours["plan_time_median"]
        row("handle median planning time", "<= 1 s", t,
            None if t is None else t <= TARGETS["plan_time_median"])
    return rows
