"""PNG plots of a run (matplotlib, Agg backend, imported only here): success by planner and by
category with 95% Wilson intervals, and planning-time distributions."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_plots"]


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _bars(ax: Any, groups: dict[str, dict[str, Any]], planners: Sequence[str]) -> None:
    """Grouped bars: one group per row of ``groups``, one bar per planner, Wilson error bars."""
    width = 0.8 / max(len(planners), 1)
    x = np.arange(len(groups))
    for j, name in enumerate(planners):
        rate, low, high = [], [], []
        for by in groups.values():
            b = by.get(name)
            r = b["success_rate"] if b and b["trials"] else np.nan
            lo, hi = b["success_ci"] if b and b["trials"] else (np.nan, np.nan)
            rate.append(r)
            low.append(max(0.0, r - lo))  # rounding can put r a hair outside its interval
            high.append(max(0.0, hi - r))
        ax.bar(x + (j - (len(planners) - 1) / 2) * width, rate, width, label=name,
               yerr=[low, high], capsize=2, error_kw={"lw": 0.8})
    ax.set_xticks(x)
    ax.set_xticklabels(list(groups), rotation=45 if len(groups) > 4 else 0, ha="right"
                       if len(groups) > 4 else "center", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("lift-and-shake success")
    ax.grid(axis="y", alpha=0.3)


def write_plots(out: Path, summary: dict[str, Any],
                records: Sequence[dict[str, Any]]) -> dict[str, str]:
    """Write ``success_by_planner.png``, ``success_by_category.png`` and ``plan_time.png``.

    Returns label -> file name (relative to ``out``).
    """
    plt = _pyplot()
    planners = list(summary["planners"])
    files: dict[str, str] = {}
    if not planners:
        return files

    groups = {"all": summary["planners"], **summary["corpora"]}
    fig, ax = plt.subplots(figsize=(2 + 1.2 * len(groups) * max(1, len(planners)) / 3, 4))
    _bars(ax, {k: v if k != "all" else {p: v[p] for p in planners} for k, v in groups.items()},
          planners)
    ax.set_title("Success by planner and corpus (95% Wilson intervals)")
    ax.legend(fontsize=8, ncol=min(len(planners), 5))
    _save(plt, fig, out / "success_by_planner.png")
    files["plot: success by planner"] = "success_by_planner.png"

    cats = summary["categories"]
    if cats:
        fig, ax = plt.subplots(figsize=(max(6.0, 0.35 * len(cats) * len(planners)), 4.5))
        _bars(ax, cats, planners)
        ax.set_title("Success by category (95% Wilson intervals)")
        ax.legend(fontsize=7, ncol=min(len(planners), 5))
        _save(plt, fig, out / "success_by_category.png")
        files["plot: success by category"] = "success_by_category.png"

    times = [[float(r["plan_time"]) for r in records
              if r.get("planner") == p and r.get("plan_time") is not None] for p in planners]
    if any(times):
        fig, ax = plt.subplots(figsize=(1.5 + 1.2 * len(planners), 4))
        keep = [(p, t) for p, t in zip(planners, times, strict=True) if t]
        ax.boxplot([t for _, t in keep], showfliers=True)
        ax.set_xticks(range(1, len(keep) + 1))
        ax.set_xticklabels([p for p, _ in keep], fontsize=8)
        ax.set_yscale("log")
        ax.set_ylabel("planning time per trial (s)")
        ax.axhline(1.0, color="grey", ls="--", lw=0.8)
        ax.set_title("Planning time (target: median <= 1 s)")
        ax.grid(axis="y", alpha=0.3, which="both")
        _save(plt, fig, out / "plan_time.png")
        files["plot: planning time"] = "plan_time.png"
    return files


def _save(plt: Any, fig: Any, path: Path) -> None:
    """Lay out, write (PNG, 110 dpi) and close one figure."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
