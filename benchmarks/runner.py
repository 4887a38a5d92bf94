"""The benchmark runner: corpora x planners x trials, resumable, isolated, with a progress bar.

Every finished trial is one JSON line appended (and flushed) to ``OUT/trials.jsonl``, so a
killed run loses nothing and a second run over the same ``OUT`` skips what is done. The run's
settings are kept in ``OUT/run.json``; resuming with settings that would change the numbers
(seed, fingers, mu, budget, perturbation, harness) is refused rather than mixed. The objects are
decomposed once (CoACD, cached on disk by the harness) before their trials, then the trials run
on the executor; a trial that raises, times out or kills its worker is recorded and the run goes
on. At the end the report (:mod:`benchmarks.report`), plots and snapshot gallery are written.

Nothing weaker is substituted silently: an object whose decomposition fell back to one convex
hull (CoACD failed) gets one line on stderr when it happens (above the progress bar, which is
redrawn under it) and again in the closing summary, and the trials, the summary and the report
count it (the gates fail on it: :mod:`benchmarks.gates`).
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from fnmatch import fnmatch
from pathlib import Path
from typing import Any

from benchmarks.errors import BenchError
from handlegrasp.errors import choices

from .corpora import BenchObject, get_corpus, psb_seg_dir, up_axis
from .executors import WorkerCrash, make_executor
from .mass import DEFAULT_MASS_MODEL, MASS_MODELS
from .planners import PLANNERS, Budget, get_planner, planner_names
from .trial import TrialTask, prepare_pair, run_task, trial_seed
from .view_mode import planner_label, views_of

__all__ = ["BenchConfig", "RunResult", "run_bench", "read_records", "append_record",
           "make_tasks", "drop_torn_tail", "HARNESS_DEFAULTS", "TRIALS_FILE", "RUN_FILE",
           "DEFAULT_CORPORA", "fallback_lines", "resolve_corpora"]

TRIALS_FILE = "trials.jsonl"
RUN_FILE = "run.json"
DEFAULT_CORPORA = ("synthetic", "ycb")
#: harness settings of every bench unless overridden (``--harness``): one CoACD attempt of at
#: most 2 minutes. The harness decomposes again, more finely, inside a trial whose fingertips
#: the hulls block; its defaults (2 attempts of 5 minutes) on a mesh CoACD cannot finish (YCB's
#: mug, pitcher, apple here) would outlast the trial's time limit every time, never cached.
HARNESS_DEFAULTS: dict[str, Any] = {"coacd_timeout": 120.0, "coacd_attempts": 1}
#: settings that change a trial's outcome: a resumed run must use the same ones
IDENTITY = ("seed", "fingers", "mu", "sets", "edges", "perturbation", "harness", "mass_model",
            "folder_up")
#: version of the trial protocol, part of a run's identity (a folder of older trials is refused):
#: 2 = the hand's placement is perturbed rigidly (1 moved each contact independently) and the
#: harness simulates objects of at least 20 g; 3 = the hand's base carries an arm's inertia
#: (``TrialConfig.arm_inertia``), so it follows the shake alike whatever it holds.
PROTOCOL = 3


@dataclass(frozen=True)
class BenchConfig:
    """Settings of one benchmark run (recorded in ``run.json`` and ``summary.json``).

    ``limit`` is per corpus; ``objects`` keeps, among those, the objects whose ``corpus/name``
    matches one of these shell patterns (``"ycb/048_*"``); ``harness`` holds
    :class:`envs.TrialConfig` overrides; ``workers`` defaults to every core; ``replays`` writes
    one ``.rrd`` per trial; ``gallery`` is the number of trials rendered to PNG snapshots at the
    end (0: none).
    """

    corpora: tuple[str, ...] = DEFAULT_CORPORA
    optional_corpora: tuple[str, ...] = ()  # run where their data is present, else skipped
    corpus_limits: dict[str, int] = field(default_factory=dict)  # per corpus, over `limit`
    planners: tuple[str, ...] = ()  # empty: every registered planner
    trials: int = 3
    limit: int | None = None
    objects: tuple[str, ...] = ()  # keep only objects whose corpus/name matches a pattern
    seed: int = 0
    out: str = "results/bench"
    executor: str = "local"
    address: str | None = None
    workers: int | None = None
    fingers: int = 4
    mu: float = 0.5
    sets: int = 200
    edges: int = 8
    perturbation: float = 0.002
    timeout: float = 600.0
    replays: bool = True
    gallery: int = 6
    retry_errors: bool = False
    report_only: bool = False  # write the report from the trials already done, run nothing
    mass_model: str = DEFAULT_MASS_MODEL  # benchmarks.mass: "realistic" or "volume"
    view: str = "full"  # "full", "single" (one noisy depth view) or "both" (benchmarks.view_mode)
    folder_up: str | None = None  # the up axis of folder corpora (corpora.UP_AXES); None: as stored
    harness: dict[str, Any] = field(default_factory=lambda: dict(HARNESS_DEFAULTS))
    #: plan_grasp's settings changed, {field: value} (benchmarks.plan_options), for the
    #: planners that run it (``Planner.takes_options``)
    planner_options: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.trials < 1:
            raise BenchError(f"trials must be >= 1, got {self.trials}")
        if self.limit is not None and self.limit < 1:
            raise BenchError(f"limit must be >= 1 (or omitted for every object), got {self.limit}")
        if not self.corpora and not self.optional_corpora:
            raise BenchError("give at least one corpus")
        for name, n in self.corpus_limits.items():
            if not (isinstance(n, int) and n >= 1):
                raise BenchError(f"the limit of corpus {name!r} must be an integer >= 1, "
                                 f"got {n!r}")
        if self.fingers < 4:
            raise BenchError(f"fingers must be >= 4, got {self.fingers}")
        if not self.mu > 0:
            raise BenchError(f"mu must be > 0, got {self.mu}")
        if not self.timeout > 0:
            raise BenchError(f"timeout must be > 0 seconds, got {self.timeout}")
        for name in self.planners:
            get_planner(name)  # BenchError listing the valid names
        if self.planner_options:
            takers = [n for n in self.planner_list if PLANNERS[n].takes_options]
            if not takers:
                raise BenchError(f"planner options {sorted(self.planner_options)} change "
                                 "plan_grasp, which none of the planners "
                                 f"{self.planner_list} runs")
            get_planner(takers[0], options=self.planner_options)  # BenchError: a bad field
        if self.mass_model not in MASS_MODELS:
            raise BenchError(f"unknown mass model {self.mass_model!r}: one of "
                             f"{choices(MASS_MODELS)}")
        views_of(self.view)  # BenchError listing the valid modes
        up_axis(self.folder_up)  # BenchError listing the valid axes
        self._check_harness()

    def _check_harness(self) -> None:
        """The ``harness`` overrides name TrialConfig fields with values it accepts: a
        BenchError up front (listing the valid fields), not a TypeError in the first trial."""
        from envs.config import TrialConfig

        valid = [f.name for f in dataclasses.fields(TrialConfig)]
        unknown = sorted(set(self.harness) - set(valid))
        if unknown:
            raise BenchError(f"unknown harness field(s) {unknown}; valid: {', '.join(valid)}")
        try:
            TrialConfig(**self.harness)
        except (ValueError, TypeError) as exc:
            raise BenchError(f"harness: {exc}") from exc

    @property
    def planner_list(self) -> list[str]:
        return list(self.planners) or planner_names()

    def trial_config(self) -> Any:
        import envs

        return envs.TrialConfig(**self.harness)

    def identity(self) -> dict[str, Any]:
        # planner options only when given, so the folders of earlier runs still resume
        changed = {"planner_options": self.planner_options} if self.planner_options else {}
        return {**{k: getattr(self, k) for k in IDENTITY}, **changed, "protocol": PROTOCOL}

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        out["corpora"], out["planners"] = list(self.corpora), self.planner_list
        out["optional_corpora"] = list(self.optional_corpora)
        out["objects"] = list(self.objects)
        return out


@dataclass
class RunResult:
    """What a run produced: every record of the requested trials and the files written."""

    records: list[dict[str, Any]]
    objects: list[dict[str, Any]]
    ran: int
    skipped: int
    files: dict[str, str]
    summary: dict[str, Any]


def read_records(path: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """Key -> record of a trials file; the last line of a key wins; a torn last line (a run
    killed mid-write) is ignored."""
    out: dict[str, dict[str, Any]] = {}
    p = Path(path)
    if not p.is_file():
        return out
    with p.open() as fh:
        for line in fh:
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(record, dict) and "key" in record:
                out[record["key"]] = record
    return out


def drop_torn_tail(path: str | os.PathLike[str]) -> int:
    """Cut a trials file after its last complete line (a run killed mid-write leaves half a
    line, which the next append would corrupt). Returns the bytes removed."""
    p = Path(path)
    if not p.is_file():
        return 0
    with p.open("rb+") as fh:
        data = fh.read()
        if not data or data.endswith(b"\n"):
            return 0
        keep = data.rfind(b"\n") + 1
        fh.truncate(keep)
    return len(data) - keep


def append_record(fh: Any, record: dict[str, Any]) -> None:
    """Write one record as a JSON line and push it to disk."""
    fh.write(json.dumps(record, default=str) + "\n")
    fh.flush()
    os.fsync(fh.fileno())


def _check_resume(out: Path, config: BenchConfig) -> None:
    path = out / RUN_FILE
    if path.is_file():
        old = json.loads(path.read_text()).get("identity", {})
        new = json.loads(json.dumps(config.identity()))
        diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        if diff and (out / TRIALS_FILE).is_file():
            raise BenchError(
                f"{out} holds trials run with other settings ({', '.join(diff)} differ: "
                f"{ {k: old.get(k) for k in diff} }); use another --out or delete it"
            )
    path.write_text(json.dumps({"identity": config.identity(), "config": config.to_dict()},
                               indent=2, default=str) + "\n")


def make_tasks(config: BenchConfig, objects: Iterable[BenchObject], out: Path) -> list[TrialTask]:
    """Every (object, planner, trial) of the run, in a fixed order: trial-major, so a run cut
    short has every object and planner at least once."""
    budget = Budget(sets=config.sets, edges=config.edges)
    planners = [get_planner(name, budget, config.planner_options)
                for name in config.planner_list]
    harness = config.trial_config()
    objects = list(objects)
    tasks = []
    for trial in range(config.trials):
        for obj in objects:
            seed = trial_seed(config.seed, obj.uid, trial)
            for view in views_of(config.view):
                for planner in planners:
                    label = planner_label(planner.name, view)
                    key = f"{obj.uid}|{label}|{trial}"
                    rrd = None
                    if config.replays:
                        rrd = str(out / "replays" / obj.corpus / obj.name.replace("/", "_")
                                  / f"{label}-{trial}.rrd")
                    tasks.append(TrialTask(key=key, obj=obj, planner=planner, trial=trial,
                                           seed=seed, fingers=config.fingers, mu=config.mu,
                                           perturbation=config.perturbation,
                                           timeout=config.timeout, trial_config=harness, rrd=rrd,
                                           mass_model=config.mass_model,
                                           extra={"view": view}))
    return tasks


def _crash_record(task: TrialTask, exc: BaseException) -> dict[str, Any]:
    obj = task.obj
    return {"key": task.key, "corpus": obj.corpus, "object": obj.name, "category": obj.category,
            "has_handle": obj.has_handle, "labelled": obj.labelled,
            "planner": planner_label(task.planner.name, task.extra.get("view", "full")),
            "trial": task.trial, "seed": task.seed, "status": "error", "success": False,
            "lifted": False, "reason": "crash", "error": f"{type(exc).__name__}: {exc}",
            "stage": "worker", "mass": None, "mass_source": None, "plan_time": None,
            "timings": {}, "handle_contact_rate": None, "sim": {}, "fallback": False,
            "warnings": []}


def _write_above_bars(msg: str) -> None:
    """Print a line to stderr above any progress bar (tqdm clears and redraws it)."""
    from tqdm import tqdm

    tqdm.write(msg, file=sys.stderr)


def _fallback_line(uid: str, errors: Any) -> str:
    why = "; ".join(str(e) for e in errors or []) or "no error recorded"
    return (f"bench: WARNING {uid}: CoACD failed, ONE convex hull stands in for the object "
            f"(its concavities filled: its trials do not test the planned grasps): {why}")


def fallback_lines(records: Iterable[dict[str, Any]]) -> list[str]:
    """The closing summary's lines about decomposition fallbacks (one per object)."""
    from .summary import fallback_counts

    records = list(records)
    counts = fallback_counts(records)
    if not counts:
        return ["bench: no decomposition fell back to a single convex hull"]
    simulated = Counter(f"{r['corpus']}/{r['object']}" for r in records if r.get("sim"))
    lines = [f"bench: WARNING decomposition fallbacks: {len(counts)} object(s), "
             f"{sum(counts.values())} trial(s) simulated on ONE convex hull instead of CoACD's "
             "parts (see report.md):"]
    lines += [f"  {uid}: {k} of {simulated[uid]} simulated trials" for uid, k in counts.items()]
    return lines


def _progress(total: int, desc: str, enabled: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="trial" if desc == "trials" else "object",
                disable=not enabled or total == 0, file=sys.stderr, dynamic_ncols=True,
                smoothing=0.1)


def resolve_corpora(config: BenchConfig) -> tuple[list[tuple[str, Any]], dict[str, str]]:
    """The run's ``(name, corpus)`` pairs, and ``{name: why skipped}`` of the optional corpora
    whose data is not on this machine (a required corpus that is missing raises
    :class:`BenchError`)."""
    out = [(name, get_corpus(name, config.folder_up)) for name in config.corpora]
    skipped: dict[str, str] = {}
    for name in config.optional_corpora:
        if name in config.corpora:
            continue
        try:
            out.append((name, get_corpus(name, config.folder_up)))
        except BenchError as exc:
            skipped[name] = f"corpus {name} skipped: {exc}"
            if name == "psb-seg":
                skipped[name] += f" (looked in {psb_seg_dir()}; set $HANDLEGRASP_PSB_SEG)"
    if not out:
        raise BenchError("no corpus to run: " + "; ".join(skipped.values()))
    return out, skipped


def run_bench(config: BenchConfig, *, progress: bool = True,
              log: Callable[[str], None] | None = None) -> RunResult:
    """Run (or resume) the benchmark described by ``config`` and write its report.

    Returns a :class:`RunResult`; raises :class:`BenchError` for bad settings (unknown corpus or
    planner, an ``out`` holding trials of other settings).
    """
    from .report import write_outputs

    say = log or _write_above_bars
    out = Path(config.out)
    out.mkdir(parents=True, exist_ok=True)
    _check_resume(out, config)
    corpora, skipped = resolve_corpora(config)
    for line in skipped.values():
        say(f"bench: {line}")
    objects = [obj for name, corpus in corpora
               for obj in corpus.objects(config.corpus_limits.get(name, config.limit))]
    if config.objects:
        objects = [o for o in objects if any(fnmatch(o.uid, pat) for pat in config.objects)]
        if not objects:
            raise BenchError(f"no object matches {list(config.objects)} (patterns on "
                             "corpus/name, among the first --limit of each corpus)")
    tasks = make_tasks(config, objects, out)
    drop_torn_tail(out / TRIALS_FILE)
    done = read_records(out / TRIALS_FILE)
    if config.retry_errors:
        done = {k: r for k, r in done.items() if r.get("status") not in ("error", "timeout")}
    todo = [] if config.report_only else [t for t in tasks if t.key not in done]
    say(f"bench: {len(objects)} objects x {len(config.planner_list)} planners x {config.trials} "
        f"trials = {len(tasks)} trials; {len(tasks) - len(todo)} already done in {out}")
    start = time.perf_counter()
    objects_info: dict[str, dict[str, Any]] = {o.uid: o.describe() for o in objects}
    with make_executor(config.executor, workers=config.workers, address=config.address) as ex:
        pending = list({t.obj.uid: t.obj for t in todo}.values())
        warned: set[str] = set()  # objects whose fallback was already printed
        harness = config.trial_config()
        with _progress(len(pending), "decompose", progress) as bar:
            for i, info in ex.map_unordered(prepare_pair, [(o, harness) for o in pending]):
                if isinstance(info, BaseException):
                    info = {"ok": False, "error": f"{type(info).__name__}: {info}"}
                uid = pending[i].uid
                objects_info[uid]["decomposition"] = info
                if not info.get("ok"):
                    say(f"bench: decomposing {uid} failed ({info.get('error')}); "
                        "its trials will record the same problem")
                elif info.get("fallback"):
                    say(_fallback_line(uid, info.get("errors")))
                    warned.add(uid)
                bar.update(1)
        successes = 0
        with (out / TRIALS_FILE).open("a") as fh, _progress(len(todo), "trials", progress) as bar:
            for i, record in ex.map_unordered(run_task, todo):
                if isinstance(record, WorkerCrash | BaseException):
                    record = _crash_record(todo[i], record)
                append_record(fh, record)
                done[record["key"]] = record
                uid = f"{record['corpus']}/{record['object']}"
                if record.get("fallback") and uid not in warned:  # not said when prepared
                    errors = (record.get("sim") or {}).get("decomposition", {}).get("errors")
                    say(_fallback_line(uid, errors))
                    warned.add(uid)
                successes += bool(record.get("success"))
                bar.update(1)
                bar.set_postfix_str(f"held {successes}/{bar.n}")
        machine = ex.describe()
    wall = time.perf_counter() - start
    previous = out / "summary.json"  # a resumed run adds its time to the earlier runs'
    if previous.is_file() and len(todo) < len(tasks):
        try:
            wall += float(json.loads(previous.read_text()).get("wall_time", 0.0))
        except (ValueError, TypeError):
            pass
    records = [done[t.key] for t in tasks if t.key in done]
    for line in fallback_lines(records):
        say(line)
    files, summary = write_outputs(out, config, records, list(objects_info.values()), machine,
                                   wall, tasks=tasks, skipped=skipped)
    return RunResult(records, list(objects_info.values()), len(todo), len(tasks) - len(todo),
                     files, summary)
