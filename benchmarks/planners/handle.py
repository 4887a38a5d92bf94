"""``handle``: ours. ``handlegrasp.plan_grasp``: the handle part, the paper's sufficient test."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import trimesh

from .base import Budget, PlannedGrasp, Planner

__all__ = ["HandlePlanner"]


class HandlePlanner(Planner):
    """The whole handlegrasp chain: segment, fit superquadrics, pick the handle with the
    network, then n-finger force-closure contacts on the handle by the sufficient condition,
    resisting the given gravity. Uses ``plan_grasp``'s own synthesis budget (each try tests a
    seed set against a pool of candidates for the last finger at once); ``info`` records it.
    ``options`` changes plan_grasp's settings (:mod:`benchmarks.plan_options`, ``bench
    --planner-option``); ``info["options"]`` then records the changed fields as the plan held
    them."""

    name = "handle"
    description = "handlegrasp.plan_grasp: contacts on the handle, sufficient force-closure test"
    takes_options = True

    def __init__(self, budget: Budget | None = None,
                 options: Mapping[str, Any] | None = None) -> None:
        from benchmarks.plan_options import plan_options

        super().__init__(budget, options)
        #: plan_grasp's keyword options built from ``options`` (checked here: BenchError)
        self.plan_kwargs: dict[str, Any] = plan_options(self.options)

    def plan(self, mesh: trimesh.Trimesh, *, fingers: int, mu: float, gravity: np.ndarray,
             rng: np.random.Generator, seed: int,
             fingertip_radius: float | None = None) -> PlannedGrasp:
        from handlegrasp.pipeline import plan_grasp

        plan = plan_grasp(mesh, fingers=fingers, mu=mu, seed=seed,
                          gravity=np.asarray(gravity, dtype=float),
                          edges=self.budget.edges, **self.plan_kwargs,
                          **({} if fingertip_radius is None
                             else {"fingertip_radius": float(fingertip_radius)}))
        handle = plan.parts[plan.handle]
        info: dict[str, Any] = {
            "handle": int(plan.handle), "grasp_part": int(plan.grasp_part),
            "parts": len(plan.parts), "handle_faces": int(len(handle.faces)),
            "strategy": plan.strategy,
            "force_closure": {k: (float(v) if k == "epsilon" else bool(v))
                              for k, v in plan.force_closure.items()},
        }
        if not isinstance(mesh, trimesh.Trimesh):  # a single view: which contacts were seen
            info["observed"] = [bool(v) for v in plan.observed]
        if self.options:  # the changed settings as the plan holds them
            from benchmarks.plan_options import applied

            info["options"] = applied(plan.config, self.options)
        if plan.notes:
            info["notes"] = list(plan.notes)
        return PlannedGrasp(plan.contacts, plan.normals,
                            {k: float(v) for k, v in plan.timings.items()}, info,
                            observed=plan.observed)
