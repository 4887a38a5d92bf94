"""``hull-best``: the best Ferrari-Canny epsilon among ``budget.sets`` random contact sets."""

from __future__ import annotations

import time

import numpy as np
import trimesh

from handlegrasp.errors import GraspError
from handlegrasp.synthesis.sampled import SampledSets

from .base import PlannedGrasp, Planner

__all__ = ["HullBestPlanner"]


class HullBestPlanner(Planner):
    """Score ``budget.sets`` random whole-surface contact sets by the Ferrari-Canny L1 epsilon
    (the radius of the largest ball about the origin inside the hull of the primitive wrenches)
    and return the best: the classic quality-driven planner.
    """

    name = "hull-best"
    description = "best Ferrari-Canny epsilon of random whole-surface contact sets"

    def plan(self, mesh: trimesh.Trimesh, *, fingers: int, mu: float, gravity: np.ndarray,
             rng: np.random.Generator, seed: int,
             fingertip_radius: float | None = None) -> PlannedGrasp:
        search = SampledSets(self.budget.sets, "best-epsilon", self.budget.edges)
        t0 = time.perf_counter()
        points, normals = search.draw(mesh, fingers, rng)
        t1 = time.perf_counter()
        found = search.rank(points, normals, mu)
        t2 = time.perf_counter()
        if not found.candidates:
            raise GraspError(
                f"hull-best: none of {self.budget.sets} random contact sets is force-closure "
                f"(mu={mu}, {fingers} fingers)"
            )
        best = found.candidates[0]
        return PlannedGrasp(
            best.contacts, best.normals, {"sample": t1 - t0, "epsilon": t2 - t1},
            {"sets_tried": found.tries, "epsilon": best.quality,
             "force_closure_sets": found.closing, "solver_errors": found.undecided},
        )
