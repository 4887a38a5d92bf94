"""The run's outputs: ``summary.json``, ``report.md`` (tables), plots and the snapshot gallery,
and :func:`list_replays` for ``handlegrasp replay OUT``."""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .summary import fell_back, summarize

__all__ = ["write_outputs", "machine_info", "summary_table", "render_report", "list_replays",
           "fallback_section", "mass_section", "SUMMARY_FILE", "REPORT_FILE"]

SUMMARY_FILE = "summary.json"
REPORT_FILE = "report.md"


def machine_info(executor: dict[str, Any] | None = None) -> dict[str, Any]:
    """Where the numbers were measured: host, CPU, Python and library versions, executor."""
    from importlib.metadata import PackageNotFoundError, version

    versions = {}
    for pkg in ("handlegrasp", "numpy", "scipy", "trimesh", "mujoco", "coacd", "torch", "ray"):
        try:
            versions[pkg] = version(pkg)
        except PackageNotFoundError:
            versions[pkg] = None
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")),
                       cpu)
    except OSError:
        pass
    return {"host": platform.node(), "platform": platform.platform(), "cpu": cpu,
            "cores": os.cpu_count(), "python": platform.python_version(), "versions": versions,
            **(executor or {})}


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f}%"


def _ci(block: dict[str, Any]) -> str:
    lo, hi = block["success_ci"]
    return f"{_pct(block['success_rate'])} [{100 * lo:.0f}-{100 * hi:.0f}]"


def _ci_of(block: dict[str, Any], key: str) -> str:
    """``rate [lo-hi]`` of ``block[key + "_rate"]`` and ``block[key + "_ci"]`` ("-": none)."""
    rate = block.get(f"{key}_rate")
    if rate is None:
        return "-"
    lo, hi = block[f"{key}_ci"]
    return f"{_pct(rate)} [{100 * lo:.0f}-{100 * hi:.0f}]"


def _secs(x: float | None) -> str:
    if x is None:
        return "-"
    return f"{x * 1000:.0f} ms" if x < 1 else f"{x:.2f} s"


def summary_table(summary: dict[str, Any]) -> str:
    """The headline markdown table: one row per planner."""
    lines = ["| planner | lift-and-shake success [95% CI] | lift | trials | handle contacts | "
             "held on the handle [95% CI] | plan time median (p90) | plan CPU median | "
             "plan failed | errors |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, b in summary["planners"].items():
        st = b["statuses"]
        errors = st.get("error", 0) + st.get("timeout", 0)
        lines.append(f"| {name} | {_ci(b)} | {_pct(b['lift_rate'])} | {b['trials']} | "
                     f"{_pct(b['handle_contact_rate'])} | {_ci_of(b, 'held_on_handle')} | "
                     f"{_secs(b['plan_time_median'])} "
                     f"({_secs(b['plan_time_p90'])}) | {_secs(b.get('plan_cpu_median'))} | "
                     f"{st.get('plan_failed', 0)} | {errors} |")
    return "\n".join(lines)


def _grid(blocks: dict[str, dict[str, Any]], planners: Sequence[str], head: str,
          key: str = "success") -> list[str]:
    """Rows x planners of ``k/n rate [CI]``: lift-and-shake success, or with
    ``key="held_on_handle"`` the combined score (rows without labelled trials left out)."""
    lines = [f"| {head} | " + " | ".join(planners) + " |",
             "|---|" + "---|" * len(planners)]
    for row, by in blocks.items():
        cells = []
        for p in planners:
            b = by.get(p)
            if not b:
                cells.append("-")
            elif key == "success":
                cells.append(f"{b['successes']}/{b['trials']} {_ci(b)}")
            else:
                cells.append(f"{b[key]}/{b[key + '_trials']} {_ci_of(b, key)}")
        if key == "success" or any(by.get(p, {}).get(key + "_trials") for p in planners):
            lines.append(f"| {row} | " + " | ".join(cells) + " |")
    return lines


def fallback_section(summary: dict[str, Any]) -> list[str]:
    """``## Decomposition fallbacks``: the objects simulated on one convex hull (CoACD failed),
    with their trial counts and CoACD's errors; always present, so its absence is not a doubt."""
    dec = summary.get("decompositions") or {}
    counts = summary.get("fallbacks") or {}
    hulls = [v["n_hulls"] for v in dec.values() if v.get("n_hulls")]
    out = ["", "## Decomposition fallbacks", ""]
    if dec:
        out.append(f"{len(dec)} objects simulated, {int(np.median(hulls)) if hulls else 0} "
                   "hulls per object (median).")
    if not counts:
        return out + ["", "No decomposition fell back to a single convex hull."]
    out += ["", f"{summary.get('fallbacks_total', sum(counts.values()))} trial(s) of "
            f"{len(counts)} object(s) were simulated on ONE convex hull of the whole mesh, "
            "because CoACD failed or timed out: their concavities (a mug's handle loop) were "
            "filled, so those trials do not test the planned grasps (they still count in every "
            "rate above).", "", "| object | trials on one hull | CoACD errors |", "|---|---|---|"]
    for uid, k in counts.items():
        errors = "; ".join(str(e) for e in (dec.get(uid) or {}).get("errors") or []) or "-"
        out.append(f"| {uid} | {k} | {errors.replace('|', '/')} |")
    return out


def mass_section(summary: dict[str, Any]) -> list[str]:
    """``## Masses``: each object's simulated mass and where it came from (the run's mass
    model, ``benchmarks.mass``)."""
    masses = summary.get("masses") or {}
    model = (summary.get("config") or {}).get("mass_model", "?")
    out = ["", "## Masses", "", f"Mass model `{model}` (benchmarks/mass.py).", ""]
    if not masses:
        return out + ["No trial recorded a mass."]
    out += ["| object | category | mass | source |", "|---|---|---|---|"]
    for uid, m in masses.items():
        out.append(f"| {uid} | {m.get('category')} | {1000 * m['mass']:.0f} g | "
                   f"{str(m.get('source')).replace('|', '/')} |")
    return out


def changed_settings(cfg: dict[str, Any]) -> list[str]:
    """``FIELD=VALUE`` of each setting a run changed from the bench's defaults: its harness
    overrides (``--harness``) and ``plan_grasp`` options (``--planner-option``)."""
    from .runner import HARNESS_DEFAULTS

    harness = {k: v for k, v in (cfg.get("harness") or {}).items()
               if k not in HARNESS_DEFAULTS or HARNESS_DEFAULTS[k] != v}
    return ([f"harness {k}={json.dumps(v)}" for k, v in harness.items()]
            + [f"planner option {k}={json.dumps(v)}"
               for k, v in (cfg.get("planner_options") or {}).items()])


def render_report(summary: dict[str, Any]) -> str:
    """``report.md``: headline, per corpus, per category, handle contacts, stages, failures."""
    planners = list(summary["planners"])
    cfg, m = summary["config"], summary["machine"]
    out = ["# handlegrasp benchmark", "",
           f"Corpora {', '.join(summary.get('corpora_run') or cfg['corpora'])}; "
           f"planners {', '.join(planners)}; "
           f"{cfg['trials']} trial(s) per object and planner; {cfg['fingers']} fingers, "
           f"mu {cfg['mu']}, budget {cfg['sets']} sets; seed {cfg['seed']}. "
           f"{summary['objects']} objects, wall time {summary['wall_time']:.0f} s on "
           f"{m.get('cores')} cores ({m.get('cpu')}; executor {m.get('executor')}, "
           f"{m.get('workers')} workers).", "",
           *([f"Changed from the defaults: {', '.join(f'`{c}`' for c in changed)}.", ""]
             if (changed := changed_settings(cfg)) else []),
           *([f"**Incomplete run: {summary['trials_done']} of {summary['trials_expected']} "
              "trials done** (run the same command again to finish it).", ""]
             if summary.get("trials_done", 0) < summary.get("trials_expected", 0) else []),
           *([f"**Decomposition fallbacks: {summary['fallbacks_total']} trial(s) of "
              f"{len(summary['fallbacks'])} object(s) were simulated on ONE convex hull** "
              "(CoACD failed): those trials do not test the planned grasps; see "
              "[Decomposition fallbacks](#decomposition-fallbacks).", ""]
             if summary.get("fallbacks") else []),
           "Success is lift-and-shake (held within 3 cm and 30 degrees to the end); every "
           "trial counts, a planner that found no grasp or a trial that failed counts as a "
           "failure. Intervals are 95% Wilson score intervals. Plan time is wall time, which "
           "grows with the machine's load; plan CPU is the CPU seconds the planning process "
           "spent, comparable between runs.", "",
           "## Summary", "", summary_table(summary), "",
           "## Targets", "", "| target | wanted | measured | met |", "|---|---|---|---|"]
    if not summary["targets"]:
        out.append("| (the targets are about the `handle` planner, not in this run) | | | |")
    for t in summary["targets"]:
        v = t["value"]
        shown = "-" if v is None else (_secs(v) if "time" in t["name"] else
                                       f"{100 * v:+.1f} points" if "minus" in t["name"]
                                       else _pct(v))
        out.append(f"| {t['name']} | {t['target']} | {shown} | "
                   f"{ {True: 'yes', False: 'no', None: '-'}[t['met']] } |")
    out += ["", "## Per corpus", ""] + _grid(summary["corpora"], planners, "corpus")
    for corpus, blocks in summary["corpora"].items():
        out += ["", f"### Corpus {corpus}", "", summary_table({"planners": blocks})]
    for why in (summary.get("skipped_corpora") or {}).values():
        out += ["", f"- {why}"]
    out += ["", "## Held on the handle, per corpus", "",
            "Trials that held AND had every contact on the true handle, over the trials of "
            "objects whose handle faces are known (a plan that failed counts as a miss).", ""]
    out += _grid(summary["corpora"], planners, "corpus", key="held_on_handle")
    out += ["", "## Objects with and without a handle", ""]
    out += _grid(summary["handled"], planners, "objects")
    if summary.get("strategies"):
        out += ["", "## Per grasp strategy", "",
                "How the plan fits the handle (`GraspPlan.strategy`: `bar`, attached at one end; "
                "`loop`, attached at both; `braced`, a handle too weak to hold the object alone, "
                "a pinch on it and the rest of the contacts on the body; `body`, no handle; "
                "`other-part`, no grasp closed on the handle), for the planners that say.", ""]
        out += _grid(summary["strategies"],
                     [p for p in planners if any(p in b for b in summary["strategies"].values())],
                     "strategy")
    out += ["", "## Per category", ""] + _grid(summary["categories"], planners, "category")
    out += ["", "## Handle contacts (objects with true handle labels)", "",
            "| planner | mean fraction of contacts on the handle | trials with every contact "
            "on it | labelled trials planned | held on the handle [95% CI] |",
            "|---|---|---|---|---|"]
    for name, b in summary["planners"].items():
        out.append(f"| {name} | {_pct(b['handle_contact_rate'])} | "
                   f"{_pct(b['all_on_handle_rate'])} | {b['labelled_trials']} | "
                   f"{b['held_on_handle']}/{b['held_on_handle_trials']} "
                   f"{_ci_of(b, 'held_on_handle')} |")
    out += mass_section(summary)
    stages = sorted({s for v in summary["stages"].values() for s in v})
    out += ["", "## Planning time per stage (median seconds over trials)", "",
            "| planner | measured from outside | " + " | ".join(stages) + " |",
            "|---|---|" + "---|" * len(stages)]
    for name, by in summary["stages"].items():
        cells = [_secs(by.get(s)) for s in stages]
        out.append(f"| {name} | {_secs(summary['planners'][name]['plan_time_median'])} | "
                   + " | ".join(cells) + " |")
    reasons = sorted({r for b in summary["planners"].values() for r in b["reasons"]})
    out += ["", "## Outcomes", "", "| planner | " + " | ".join(reasons) + " |",
            "|---|" + "---|" * len(reasons)]
    for name, b in summary["planners"].items():
        out.append(f"| {name} | " + " | ".join(str(b["reasons"].get(r, 0)) for r in reasons)
                   + " |")
    out += fallback_section(summary)
    if summary.get("files"):
        out += ["", "## Files", ""]
        if summary.get("gallery_skipped"):
            out.append(f"- gallery: not written: {summary['gallery_skipped']}")
        for label, path in summary["files"].items():
            out.append(f"- {label}: `{path}`" + (f"\n\n  ![{label}]({path})"
                                                 if path.endswith(".png") else ""))
        if summary.get("replays"):
            out.append(f"\n{summary['replays']} rerun replays (one per simulated trial) under "
                       "`replays/`: list them with `handlegrasp replay OUT`, open the K-th with "
                       "`handlegrasp replay OUT --open K`.")
    return "\n".join(out) + "\n"


def _decompositions(records: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """``corpus/name -> {n_hulls, fallback, errors}`` of the simulated objects: the last
    simulated trial's hulls, and whether (and why, CoACD's errors) any trial fell back."""
    out: dict[str, dict[str, Any]] = {}
    for r in records:
        sim = r.get("sim")
        if not sim:
            continue
        entry = out.setdefault(f"{r['corpus']}/{r['object']}",
                               {"n_hulls": None, "fallback": False, "errors": []})
        entry["n_hulls"] = sim.get("n_hulls")
        if fell_back(r):
            entry["fallback"] = True
            entry["errors"] = list((sim.get("decomposition") or {}).get("errors") or [])
    return out


def write_outputs(out: Path, config: Any, records: Sequence[dict[str, Any]],
                  objects: Sequence[dict[str, Any]], executor: dict[str, Any], wall: float,
                  tasks: Sequence[Any] = (),
                  skipped: dict[str, str] | None = None) -> tuple[dict[str, str], dict[str, Any]]:
    """Write ``summary.json``, ``report.md``, ``objects.json``, the plots and the gallery.

    ``skipped`` holds the optional corpora left out (name -> why), said in the report.
    Returns the files written (label -> path relative to ``out``) and the summary.
    """
    from .plots import write_plots

    summary: dict[str, Any] = summarize(records, config.planner_list)
    summary.update(config=config.to_dict(), machine=machine_info(executor), wall_time=wall,
                   trials_done=len(records), trials_expected=len(tasks) or len(records),
                   objects=len(objects), generated=time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                                 time.gmtime()))
    summary["decompositions"] = _decompositions(records)
    summary["skipped_corpora"] = dict(skipped or {})
    summary["corpora_run"] = list(dict.fromkeys(o["corpus"] for o in objects))
    files: dict[str, str] = {"trials": "trials.jsonl", "summary": SUMMARY_FILE,
                             "report": REPORT_FILE, "objects": "objects.json"}
    (out / "objects.json").write_text(json.dumps(list(objects), indent=1, default=str) + "\n")
    files.update(write_plots(out, summary, records))
    if config.gallery and tasks:
        from .gallery import write_gallery

        gallery = write_gallery(out, records, tasks, config.gallery)
        if gallery:
            files["gallery"] = gallery
        else:  # said in the report, not only in the log
            summary["gallery_skipped"] = (
                f"{config.gallery} snapshot(s) asked for, none rendered: no OpenGL context (set "
                "MUJOCO_GL=osmesa or egl) or every snapshot failed (the log says why)")
    replays = list_replays(out)
    if replays:
        files["replays"] = "replays"
        summary["replays"] = len(replays)
    summary["files"] = files
    (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=2, default=str) + "\n")
    (out / REPORT_FILE).write_text(render_report(summary))
    return files, summary


def list_replays(out: str | os.PathLike[str]) -> list[Path]:
    """The ``.rrd`` replays under a run's folder, sorted."""
    return sorted(Path(out).rglob("*.rrd"))
