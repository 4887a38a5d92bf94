"""``hull-random``: random whole-surface contacts, the first set that passes the hull test."""

from __future__ import annotations

import time

import numpy as np
import trimesh

from handlegrasp.errors import GraspError

from .base import PlannedGrasp, Planner, first_hull_closure, sample_sets

__all__ = ["HullRandomPlanner"]


class HullRandomPlanner(Planner):
    """Draw up to ``budget.sets`` sets of ``fingers`` area-weighted surface points; return the
    first that is force-closure by the exact convex-hull (qhull) test.

    The classic sampling planner without any notion of parts: it knows nothing of handles, and
    gravity does not change its answer (a force-closure grasp resists every wrench, the weight
    included).
    """

    name = "hull-random"
    description = "first random whole-surface contact set passing the convex-hull test"

    def plan(self, mesh: trimesh.Trimesh, *, fingers: int, mu: float, gravity: np.ndarray,
             rng: np.random.Generator, seed: int,
             fingertip_radius: float | None = None) -> PlannedGrasp:
        t0 = time.perf_counter()
        points, normals = sample_sets(mesh, self.budget.sets, fingers, rng)
        t1 = time.perf_counter()
        k, solver_errors = first_hull_closure(points, normals, mu, self.budget.edges)
        t2 = time.perf_counter()
        if k is None:
            raise GraspError(
                f"hull-random: none of {self.budget.sets} random contact sets is force-closure "
                f"(mu={mu}, {fingers} fingers; {solver_errors} undecided by qhull)"
            )
        return PlannedGrasp(points[k], normals[k], {"sample": t1 - t0, "hull_test": t2 - t1},
                            {"sets_tried": k + 1, "solver_errors": solver_errors})
