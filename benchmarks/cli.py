"""``handlegrasp bench``: the benchmark's subcommand, registered by ``handlegrasp.cli``.

    handlegrasp bench [--corpus NAME|DIR]... [--corpus-if-present NAME|DIR]... [--planner NAME]...
                      [--trials N] [--limit N] [--corpus-limit NAME=N]...
                      [--seed S] [--out DIR] [--executor local|ray] [--address ADDR]
                      [--mass-model realistic|volume] [--harness FIELD=VALUE]...
                      [--planner-option FIELD=VALUE]...
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

__all__ = ["register", "config_from_args", "cmd_bench"]


def _field_pair(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected FIELD=VALUE, got {text!r}")
    key, value = text.split("=", 1)
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


def _corpus_limit(text: str) -> tuple[str, int]:
    name, _, count = text.rpartition("=")
    if not name or not count.isdigit() or int(count) < 1:
        raise argparse.ArgumentTypeError(f"expected NAME=N with N >= 1, got {text!r}")
    return name, int(count)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``bench`` subcommand to the ``handlegrasp`` parser."""
    from handlegrasp.cli import int_at_least, non_negative_float, positive_float

    from .corpora import corpus_names
    from .executors import EXECUTORS
    from .mass import DEFAULT_MASS_MODEL, MASS_MODELS
    from .planners import planner_names

    p = subparsers.add_parser(
        "bench", help="run grasp planners over corpora in the physics harness and report",
        description="Run every planner over the corpora, execute each grasp in MuJoCo "
        "(lift and shake) and write trials.jsonl, summary.json, report.md, plots and "
        "replays to --out. A second run over the same --out resumes.")
    p.add_argument("--corpus", action="append", metavar="NAME|DIR",
                   help=f"a corpus ({', '.join(corpus_names())}) or a folder of meshes; "
                   "repeatable (default: synthetic and ycb)")
    p.add_argument("--planner", action="append", metavar="NAME",
                   help=f"a planner ({', '.join(planner_names())}); repeatable (default: all)")
    p.add_argument("--trials", type=int_at_least(1), default=3,
                   help="trials per object and planner (3)")
    p.add_argument("--corpus-if-present", action="append", metavar="NAME|DIR",
                   help="a corpus run where its data is on this machine, else skipped with a "
                   "line saying so (make bench: psb-seg); repeatable")
    p.add_argument("--limit", type=int_at_least(1), help="at most N objects per corpus")
    p.add_argument("--corpus-limit", action="append", type=_corpus_limit, metavar="NAME=N",
                   help="at most N objects of corpus NAME (over --limit); repeatable")
    p.add_argument("--object", action="append", metavar="PATTERN",
                   help="only objects whose corpus/name matches (shell pattern, repeatable)")
    p.add_argument("--seed", type=int_at_least(0), default=0, help="base seed of every trial (0)")
    p.add_argument("--out", default="results/bench", metavar="DIR",
                   help="output folder (results/bench)")
    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="local: a process pool over every core; ray: Ray tasks")
    p.add_argument("--address", metavar="ADDR",
                   help="with --executor ray: the cluster to join ('auto' or host:port)")
    p.add_argument("--workers", type=int_at_least(1), metavar="N",
                   help="worker processes (default: every core; 1 runs in this process)")
    p.add_argument("--fingers", type=int_at_least(4), default=4, help="contacts per grasp (4)")
    p.add_argument("--mu", type=positive_float, default=0.5, help="friction coefficient (0.5)")
    p.add_argument("--sets", type=int_at_least(1), default=200,
                   help="sampling budget of every planner, in contact sets (200)")
    p.add_argument("--timeout", type=positive_float, default=600.0,
                   help="seconds a trial may take before it is recorded as timed out (600)")
    p.add_argument("--perturbation", type=non_negative_float, default=0.002,
                   help="std (m) per axis of the rigid misplacement of the hand (0.002; plus a "
                   "2-degree rotation)")
    p.add_argument("--harness", action="append", type=_field_pair, metavar="FIELD=VALUE",
                   help="override a TrialConfig field, e.g. --harness shake_frequency=3 "
                   "(the bench's own defaults: coacd_timeout=120 coacd_attempts=1)")
    p.add_argument("--planner-option", action="append", type=_field_pair,
                   metavar="FIELD=VALUE",
                   help="change a plan_grasp setting of the handle planner: a PlanConfig "
                   "field or synthesis.FIELD of SynthesisConfig, e.g. --planner-option "
                   "synthesis.brace_below=0 (no braced grasps); repeatable, recorded in "
                   "run.json and the report")
    p.add_argument("--mass-model", choices=MASS_MODELS, default=DEFAULT_MASS_MODEL,
                   help="realistic: YCB's published masses, containers as empty shells, other "
                   "objects density x volume by category (benchmarks/mass.py); volume: the old "
                   "500 kg/m3 x closed volume (default realistic)")
    p.add_argument("--no-replays", action="store_true", help="do not write .rrd replays")
    p.add_argument("--gallery", type=int_at_least(0), default=6, metavar="N",
                   help="trials rendered to the PNG snapshot gallery (6; 0: none)")
    p.add_argument("--retry-errors", action="store_true",
                   help="re-run trials recorded as crashed or timed out")
    p.add_argument("--report-only", action="store_true",
                   help="write the report from the trials already in --out; run nothing (the "
                   "run's corpora, planners, limits, trials and view come from --out/run.json "
                   "unless --corpus, --corpus-if-present, --planner, --limit, --corpus-limit "
                   "or --object is given)")
    p.add_argument("--gates", nargs="?", const="", metavar="TOML",
                   help="check the success-rate gates (default: benchmarks/gates.toml, "
                   "section [full]) and exit 1 when one fails")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--view", choices=["full", "single", "both"], default="full",
                   help="plan on the whole mesh (full, default), on one noisy depth view of it "
                        "(single; the trial still runs on the whole object), or both side by "
                        "side with the same trial seeds")
    p.add_argument("--up", metavar="AXIS",
                   help="the up axis of the meshes of every folder corpus (--corpus DIR): "
                        "x, y, z, -x, -y or -z, turned to the table's normal (default: as "
                        "stored; +y for most OBJ and glTF exports)")
    p.set_defaults(handler=cmd_bench)


#: the run's selection, which ``--report-only`` reads from ``run.json`` when none is given
SELECTION = ("corpora", "optional_corpora", "corpus_limits", "planners", "trials", "limit",
             "objects", "view")


def _recorded_selection(args: argparse.Namespace) -> dict[str, Any]:
    """With ``--report-only`` and no selection on the command line, the selection the run in
    ``--out`` recorded (``run.json``), so its report is rebuilt from its own objects; else {}."""
    from .runner import RUN_FILE

    given = (args.corpus, args.corpus_if_present, args.planner, args.limit, args.corpus_limit,
             args.object)
    path = Path(args.out) / RUN_FILE
    if not args.report_only or any(v is not None for v in given) or not path.is_file():
        return {}
    recorded = json.loads(path.read_text()).get("config", {})
    out = {k: recorded[k] for k in SELECTION if k in recorded}
    for key in ("corpora", "optional_corpora", "planners", "objects"):
        if key in out:
            out[key] = tuple(out[key])
    return out


def config_from_args(args: argparse.Namespace) -> Any:
    """A :class:`~benchmarks.runner.BenchConfig` from parsed ``bench`` arguments."""
    import dataclasses

    from .runner import DEFAULT_CORPORA, HARNESS_DEFAULTS, BenchConfig

    config = BenchConfig(
        corpora=tuple(args.corpus or (() if args.corpus_if_present else DEFAULT_CORPORA)),
        optional_corpora=tuple(args.corpus_if_present or ()),
        corpus_limits=dict(args.corpus_limit or []), planners=tuple(args.planner or ()),
        trials=args.trials, limit=args.limit, objects=tuple(args.object or ()), seed=args.seed,
        out=args.out,
        executor=args.executor, address=args.address, workers=args.workers,
        fingers=args.fingers, mu=args.mu, sets=args.sets, timeout=args.timeout,
        perturbation=args.perturbation, harness={**HARNESS_DEFAULTS, **dict(args.harness or [])},
        replays=not args.no_replays, gallery=args.gallery, retry_errors=args.retry_errors,
        report_only=args.report_only, mass_model=args.mass_model, view=args.view,
        folder_up=args.up, planner_options=dict(args.planner_option or []),
    )
    recorded = _recorded_selection(args)
    return dataclasses.replace(config, **recorded) if recorded else config


def cmd_bench(args: argparse.Namespace) -> int:
    """Run the benchmark, print the summary table; with ``--gates``, exit 1 on a failed gate."""
    from .report import summary_table
    from .runner import run_bench

    config = config_from_args(args)
    result = run_bench(config, progress=not args.quiet)
    print(summary_table(result.summary))
    if config.view != "full":
        from .view_mode import side_by_side

        print("\n" + side_by_side(result.records))
    print(f"\n{len(result.records)} trials ({result.ran} run now, {result.skipped} resumed); "
          f"report: {config.out}/report.md")
    for t in result.summary["targets"]:
        met = {True: "met", False: "SHORT", None: "-"}[t["met"]]
        v = t["value"]
        shown = ("-" if v is None else f"{v:.2f} s" if "time" in t["name"]
                 else f"{100 * v:+.1f} points" if "minus" in t["name"] else f"{100 * v:.1f}%")
        print(f"target: {t['name']} {t['target']}: {shown} ({met})")
    if args.gates is not None:
        from .gates import check_gates, load_gates

        failures = check_gates(result.summary, load_gates(args.gates or None, "full"))
        for line in failures:
            print(f"gate failed: {line}", file=sys.stderr)
        if failures:
            return 1
        print("gates: all passed")
    return 0
