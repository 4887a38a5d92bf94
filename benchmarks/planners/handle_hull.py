"""``handle-hull``: our handle (the same analysis as ``handle``), then the classic sampling
planner on it: random contact sets on the handle, the first that passes the convex-hull test."""

from __future__ import annotations

import time

import numpy as np
import trimesh

from handlegrasp.errors import GraspError
from handlegrasp.synthesis.sampled import SampledSets

from .base import PlannedGrasp, Planner

__all__ = ["HandleHullPlanner"]


class HandleHullPlanner(Planner):
    """``handlegrasp.analysis.find_handle`` (segment, fit, code, the network's choice), then up to
    ``budget.sets`` random sets of ``fingers`` points on the handle's faces, the first that is
    force-closure by qhull; when none is, the next candidate parts by score, as ``plan_grasp``
    does. The pair with ``handle`` measures what the paper's synthesis (sufficient test,
    vectorised n-th finger, fingertip reach) adds over testing random sets on the same part."""

    name = "handle-hull"
    description = "our handle, random contact sets on it checked by the convex-hull test"

    def plan(self, mesh: trimesh.Trimesh, *, fingers: int, mu: float, gravity: np.ndarray,
             rng: np.random.Generator, seed: int,
             fingertip_radius: float | None = None) -> PlannedGrasp:
        from handlegrasp.analysis import find_handle
        from handlegrasp.timing import Clock

        clock = Clock()
        found = find_handle(mesh, rng, clock=clock)
        order = found.part_order()
        timings = dict(clock.timings)
        search = SampledSets(self.budget.sets, "first-closure", self.budget.edges)
        for part in order:
            t0 = time.perf_counter()
            points, normals = search.draw(found.mesh, fingers, rng, faces=found.part_faces[part])
            t1 = time.perf_counter()
            tested = search.rank(points, normals, mu)
            timings["sample"] = timings.get("sample", 0.0) + t1 - t0
            timings["hull_test"] = timings.get("hull_test", 0.0) + time.perf_counter() - t1
            if tested.candidates:
                grasp = tested.candidates[0]
                return PlannedGrasp(grasp.contacts, grasp.normals, timings, {
                    "handle": int(found.handle), "grasp_part": part, "parts": len(order),
                    "sets_tried": tested.tries, "solver_errors": tested.undecided})
        raise GraspError(f"handle-hull: no force-closure set among {self.budget.sets} random "
                         f"sets on each of {len(order)} candidate parts (mu={mu}, {fingers} "
                         "fingers)")
