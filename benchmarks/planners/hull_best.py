"""``hull-best``: the best Ferrari-Canny epsilon among ``budget.sets`` random contact sets."""

from __future__ import annotations

import time

import numpy as np
import trimesh

from handlegrasp.errors import GraspError, HandleGraspError

from .base import PlannedGrasp, Planner, sample_sets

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
        from handlegrasp import forceclosure as fc

        t0 = time.perf_counter()
        points, normals = sample_sets(mesh, self.budget.sets, fingers, rng)
        t1 = time.perf_counter()
        eps = np.zeros(self.budget.sets)
        solver_errors = 0
        for k in range(self.budget.sets):  # one qhull call per set
            try:
                eps[k] = fc.epsilon_quality(points[k], normals[k], mu, edges=self.budget.edges)
            except HandleGraspError:
                solver_errors += 1
        t2 = time.perf_counter()
        best = int(np.argmax(eps))
        if not eps[best] > 0.0:
            raise GraspError(
                f"hull-best: none of {self.budget.sets} random contact sets is force-closure "
                f"(mu={mu}, {fingers} fingers)"
            )
        return PlannedGrasp(
            points[best], normals[best], {"sample": t1 - t0, "epsilon": t2 - t1},
            {"sets_tried": self.budget.sets, "epsilon": float(eps[best]),
             "force_closure_sets": int(np.count_nonzero(eps > 0)),
             "solver_errors": solver_errors},
        )
