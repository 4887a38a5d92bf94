"""One benchmark trial, as a pure function of a picklable :class:`TrialTask`.

plan (timed from outside, with the task's seed) -> handle-contact rate against the true labels
-> a small rigid misplacement of the whole hand (so a success is not luck of exact placement)
-> the physics trial. Every failure is caught and becomes a record: a planner that finds no grasp
(``status="plan_failed"``), an unexpected exception anywhere (``"error"``, with the stage and the
traceback's tail) or a trial past its time limit (``"timeout"``). The function never raises.
"""

from __future__ import annotations

import math
import os
import platform
import signal
import time
import traceback
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import trimesh

from handlegrasp.errors import HandleGraspError, HandleGraspWarning
from handlegrasp.grasp import Grasp

from .corpora.base import BenchObject
from .errors import BenchError
from .mass import trial_mass
from .placement import handle_contact_rate, perturb_hand
from .planners.base import Planner

__all__ = ["TrialTask", "TrialTimeout", "run_task", "prepare_object",
           "prepare_pair", "fingertip_radius",
           "trial_seed", "STATUSES", "caught_warnings"]

STATUSES = ("ok", "plan_failed", "error", "timeout")

#: the scene's gravity in the mesh's coordinates: objects stand with +z up (TrialConfig.up)
GRAVITY_DIRECTION = (0.0, 0.0, -1.0)


class TrialTimeout(Exception):
    """A trial ran past its time limit."""


@dataclass(frozen=True)
class TrialTask:
    """Everything a worker needs to run one trial (picklable)."""

    key: str
    obj: BenchObject
    planner: Planner
    trial: int
    seed: int
    fingers: int = 4
    mu: float = 0.5
    perturbation: float = 0.002
    timeout: float = 300.0
    trial_config: Any = None  # envs.TrialConfig or None for the default
    rrd: str | None = None
    simulator: Callable[..., Any] | None = None  # (mesh, Grasp, **kw); default envs.run_trial
    mass_model: str = "realistic"  # benchmarks.mass.MASS_MODELS
    extra: dict[str, Any] = field(default_factory=dict)


@contextmanager
def caught_warnings(into: list[dict[str, str]]) -> Iterator[None]:
    """Collect the :class:`~handlegrasp.errors.HandleGraspWarning` family issued inside the
    block into ``into`` (``{"category", "message"}`` each) instead of printing them: in a
    worker process a printed warning would garble the bench's progress bar and repeat once per
    trial; the runner prints each once, and the record keeps them. Other warnings pass on."""
    others: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", HandleGraspWarning)
            try:
                yield
            finally:
                for w in caught:
                    if issubclass(w.category, HandleGraspWarning):
                        item = {"category": w.category.__name__, "message": str(w.message)}
                        if item not in into:
                            into.append(item)
                    else:
                        others.append(w)
    finally:  # outside the block, even when it raised: through the caller's own filters
        for w in others:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


def trial_seed(base: int, uid: str, trial: int) -> int:
    """The seed of trial ``trial`` of object ``uid``: the same for every planner (common random
    numbers make the planners' comparison paired), different across trials and objects."""
    import zlib

    state = np.random.SeedSequence([int(base), zlib.crc32(uid.encode()), int(trial)])
    return int(state.generate_state(1, dtype=np.uint32)[0] & 0x7FFFFFFF)


@contextmanager
def _time_limit(seconds: float) -> Iterator[None]:
    """Raise :class:`TrialTimeout` in this thread after ``seconds`` (SIGALRM; a no-op where
    signals cannot be used: off the main thread or on Windows)."""
    usable = (seconds and math.isfinite(seconds) and hasattr(signal, "setitimer"))
    if usable:
        try:
            def _alarm(signum: int, frame: Any) -> None:
                raise TrialTimeout(f"trial exceeded its time limit of {seconds:g} s")

            previous = signal.signal(signal.SIGALRM, _alarm)
        except ValueError:  # not the main thread
            usable = False
    if not usable:
        yield
        return
    signal.setitimer(signal.ITIMER_REAL, float(seconds))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def prepare_object(obj: BenchObject, trial_config: Any = None) -> dict[str, Any]:
    """Decompose the object once (the harness caches it on disk) before its trials run, so
    parallel trials of one object do not all run CoACD. Returns the decomposition's facts."""
    start = time.perf_counter()
    caught: list[dict[str, str]] = []
    try:
        import envs
        from envs.decompose import decompose  # not envs.decompose: that name is also a module
        from handlegrasp.mesh import load_mesh

        config = trial_config if trial_config is not None else envs.TrialConfig()
        with caught_warnings(caught):
            dec = decompose(load_mesh(obj.mesh()), config)
        info = dict(dec.info())
        info["ok"] = True
    except Exception as exc:  # recorded; the trials will meet (and record) the same problem
        info = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
    info["warnings"] = caught
    info["object"] = obj.uid
    info["wall_time"] = time.perf_counter() - start
    return info


def fingertip_radius(mesh: trimesh.Trimesh, trial_config: Any = None) -> float:
    """The harness's fingertip radius for ``mesh``, in mesh units (as ``envs.build_scene``
    computes it: :func:`handlegrasp.fingertip.hand_radius` with the config's rule)."""
    import envs
    from handlegrasp.fingertip import hand_radius

    config = trial_config if trial_config is not None else envs.TrialConfig()
    return hand_radius(float(np.max(mesh.extents)), config, scale=config.scale)


def prepare_pair(pair: tuple[BenchObject, Any]) -> dict[str, Any]:
    """:func:`prepare_object` on an ``(object, trial_config)`` pair (for executors' ``map``)."""
    return prepare_object(*pair)


def _json_array(a: Any) -> list[list[float]]:
    return np.round(np.asarray(a, dtype=float), 6).tolist()


#: what a record keeps of the harness's decomposition (``TrialResult.decomposition``)
DECOMPOSITION_FIELDS = ("method", "n_hulls", "fallback", "errors", "cached", "threshold",
                        "refine_errors")


def _sim_fields(result: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name in ("displacement", "rotation", "sim_time", "wall_time", "n_hulls", "fallback",
                 "mass", "force_limit", "fingers_at_lift"):
        value = getattr(result, name, None)
        if isinstance(value, (bool, np.bool_)):
            out[name] = bool(value)
        elif isinstance(value, (int, float, np.integer, np.floating)):
            out[name] = float(value) if isinstance(value, (float, np.floating)) else int(value)
    radii = getattr(result, "fingertip_radii", None)
    if radii:  # a finger made thinner to start clear (TrialConfig.adapt_radius) tested less
        out["fingertip_radii"] = [round(float(r), 6) for r in radii]
        out["thinned_fingers"] = int(getattr(result, "thinned_fingers", 0))
    dec = getattr(result, "decomposition", None)
    if isinstance(dec, dict) and dec:
        out["decomposition"] = {k: dec[k] for k in DECOMPOSITION_FIELDS if k in dec}
    return out


def run_task(task: TrialTask) -> dict[str, Any]:
    """Run one trial and return its JSON-ready record (never raises).

    Besides the outcome, the record says whether the simulated object was the single-hull
    decomposition fallback (``fallback``, top level: False when nothing was simulated) and keeps
    the handlegrasp warnings the trial issued (``warnings``), which are not printed here.
    """
    start = time.perf_counter()
    obj = task.obj
    record: dict[str, Any] = {
        "key": task.key, "corpus": obj.corpus, "object": obj.name, "category": obj.category,
        "has_handle": obj.has_handle, "labelled": obj.labelled, "planner": task.planner.name,
        "trial": task.trial, "seed": task.seed, "status": "error", "success": False,
        "lifted": False, "reason": None, "error": None, "stage": "mass",
        "mass": None, "mass_source": None,
        "plan_time": None, "plan_cpu": None, "timings": {}, "plan_info": {},
        "handle_contact_rate": None,
        "contacts": None, "normals": None, "executed_contacts": None,
        "executed_normals": None, "sim": {}, "fallback": False, "warnings": [], "rrd": None,
        "host": platform.node(), "pid": os.getpid(),
    }
    try:
        with _time_limit(task.timeout), caught_warnings(record["warnings"]):
            mesh = obj.mesh()
            trial_config, weighed = trial_mass(obj, mesh, task.trial_config, task.mass_model)
            record.update(mass=weighed.mass, mass_source=weighed.source, stage="plan")
            rng = np.random.default_rng(task.seed)
            radius = fingertip_radius(mesh, task.trial_config)
            view = task.extra.get("view", "full")
            seen = mesh
            if view != "full":  # the planner sees one depth view; the trial runs on the object
                from .view_mode import planner_label, planning_mesh

                record["planner"] = planner_label(task.planner.name, view)
                try:
                    seen, record["view"] = planning_mesh(mesh, task.planner.name, task.seed)
                except HandleGraspError as exc:  # the view shows too little to plan on
                    record.update(status="plan_failed", reason="plan_failed",
                                  error=f"{type(exc).__name__}: {exc}")
                    return record
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                grasp = task.planner.plan(seen, fingers=task.fingers, mu=task.mu,
                                          gravity=np.array(GRAVITY_DIRECTION), rng=rng,
                                          seed=task.seed, fingertip_radius=radius)
            except HandleGraspError as exc:
                record.update(status="plan_failed", reason="plan_failed",
                              error=f"{type(exc).__name__}: {exc}",
                              plan_time=time.perf_counter() - t0,
                              plan_cpu=time.process_time() - c0)
                return record
            record["plan_time"] = time.perf_counter() - t0
            record["plan_cpu"] = time.process_time() - c0
            record["timings"] = {k: float(v) for k, v in grasp.timings.items()}
            record["plan_info"] = grasp.info
            record["contacts"] = _json_array(grasp.contacts)
            record["normals"] = _json_array(grasp.normals)
            record["stage"] = "evaluate"
            record["handle_contact_rate"] = handle_contact_rate(obj, mesh, grasp.contacts)
            prng = np.random.default_rng([task.seed, 1])
            observed = grasp.grasp.observed
            if view != "full":  # a hull baseline's contacts off the visible points are guesses
                from .view_mode import seen_on_hull

                on_view = seen_on_hull(seen, grasp.contacts)
                if on_view is not None:
                    observed = observed & on_view
                    record["plan_info"] = {**grasp.info, "guessed": int((~observed).sum())}
            contacts, normals = perturb_hand(mesh, grasp.contacts, grasp.normals,
                                             task.perturbation, prng, observed=observed)
            record["executed_contacts"] = _json_array(contacts)
            record["executed_normals"] = _json_array(normals)
            # the misplaced hand's grasp: a new Grasp, its normals divided by their length as
            # the harness divided the arrays it was passed before (a trial's last bits stay)
            # with the plan's flags: a contact on a fitted unseen side is a guess, whose finger
            # the harness starts farther out and closes farther (TrialConfig.guess_search)
            executed = Grasp.normalised(contacts, normals, error=BenchError, observed=observed)
            record["stage"] = "simulate"
            simulate = task.simulator
            if simulate is None:
                import envs

                simulate = envs.run_trial
            if task.rrd:
                os.makedirs(os.path.dirname(task.rrd) or ".", exist_ok=True)
            result = simulate(mesh, executed, mu=task.mu, seed=task.seed,
                              config=trial_config, rrd=task.rrd)
            record.update(status="ok", success=bool(result.success),
                          lifted=bool(result.lifted), reason=str(result.reason),
                          sim=_sim_fields(result), stage="done",
                          fallback=bool(getattr(result, "fallback", False)))
            if record["sim"].get("mass") is not None:  # what was simulated (the volume model's
                record["mass"] = record["sim"]["mass"]  # hulls may be refined in the trial)
            record["rrd"] = task.rrd if task.rrd and os.path.exists(task.rrd) else None
    except TrialTimeout as exc:
        record.update(status="timeout", reason="timeout", error=str(exc))
    except Exception as exc:  # isolation: the run goes on, the record says what happened
        tail = traceback.format_exc().strip().splitlines()[-6:]
        record.update(status="error", reason="error", error=f"{type(exc).__name__}: {exc}",
                      traceback=tail)
    finally:
        record["wall_time"] = time.perf_counter() - start
    return record
