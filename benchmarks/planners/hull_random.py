"""``hull-random``: random whole-surface contacts, the first set that passes the hull test."""

from __future__ import annotations

import time

import numpy as np
import trimesh

from handlegrasp.errors import GraspError
from handlegrasp.synthesis.sampled import SampledSets

from .base import PlannedGrasp, Planner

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
        search = SampledSets(self.budget.sets, "first-closure", self.budget.edges)
        t0 = time.perf_counter()
        points, normals = search.draw(mesh, fingers, rng)
        t1 = time.perf_counter()
        found = search.rank(points, normals, mu)
        t2 = time.perf_counter()
        if not found.candidates:
            raise GraspError(
                f"hull-random: none of {self.budget.sets} random contact sets is force-closure "
                f"(mu={mu}, {fingers} fingers; {found.undecided} undecided by qhull)"
            )
        grasp = found.candidates[0]
        return PlannedGrasp(grasp.contacts, grasp.normals,
                            {"sample": t1 - t0, "hull_test": t2 - t1},
                            {"sets_tried": found.tries, "solver_errors": found.undecided})
