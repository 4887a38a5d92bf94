"""``random``: random contacts on the whole surface, no force-closure check (the floor)."""

from __future__ import annotations

import time

import numpy as np
import trimesh

from handlegrasp.synthesis.sampled import SampledSets

from .base import PlannedGrasp, Planner

__all__ = ["RandomPlanner"]


class RandomPlanner(Planner):
    """The first random set of ``fingers`` area-weighted surface points, unchecked: the floor
    every other planner must beat."""

    name = "random"
    description = "random whole-surface contacts, no force-closure check"

    def plan(self, mesh: trimesh.Trimesh, *, fingers: int, mu: float, gravity: np.ndarray,
             rng: np.random.Generator, seed: int,
             fingertip_radius: float | None = None) -> PlannedGrasp:
        search = SampledSets(1, "unchecked")
        t0 = time.perf_counter()
        grasp = search.rank(*search.draw(mesh, fingers, rng), mu).candidates[0]
        return PlannedGrasp(grasp.contacts, grasp.normals, {"sample": time.perf_counter() - t0},
                            {"sets_tried": 1})
