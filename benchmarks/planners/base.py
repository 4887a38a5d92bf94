"""The planner interface of the benchmark: one abstract base, one concrete class per file.

A planner turns an object's mesh into ``n`` contacts with outward normals. Every planner of a
run gets the same :class:`Budget` (how many contact sets it may draw), the same number of
fingers, the same friction coefficient and the scene's gravity direction in the mesh's
coordinates, and the runner times :meth:`Planner.plan` from the outside, so the numbers are
comparable whatever a planner reports about itself.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import trimesh

from benchmarks.errors import BenchError
from handlegrasp.errors import HandleGraspError

__all__ = ["Budget", "PlannedGrasp", "Planner", "sample_surface", "sample_sets",
           "first_hull_closure"]


@dataclass(frozen=True)
class Budget:
    """What every planner of a run may spend.

    Attributes
    ----------
    sets : int
        Contact sets a sampling planner may draw (``hull-random`` stops at the first that passes
        the hull test, ``hull-best`` scores all of them); passed on to ``plan_grasp`` as its
        sampling budget where it takes one.
    edges : int
        Sides of the linearised friction cone in every force-closure test.
    """

    sets: int = 200
    edges: int = 8

    def __post_init__(self) -> None:
        if not (isinstance(self.sets, int) and self.sets >= 1):
            raise BenchError(f"Budget.sets must be an integer >= 1, got {self.sets!r}")
        if not (isinstance(self.edges, int) and self.edges >= 3):
            raise BenchError(f"Budget.edges must be an integer >= 3, got {self.edges!r}")

    def to_dict(self) -> dict[str, int]:
        return {"sets": self.sets, "edges": self.edges}


@dataclass(frozen=True)
class PlannedGrasp:
    """A planner's answer.

    Attributes
    ----------
    contacts : (n, 3) float
        Contact points in the mesh's coordinates.
    normals : (n, 3) float
        Outward unit normals at the contacts.
    timings : dict[str, float]
        Seconds per stage, as the planner reports them.
    info : dict[str, Any]
        JSON-ready facts (sets drawn, epsilon, handle part...), recorded in the trial's line.
    """

    contacts: np.ndarray
    normals: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        c = np.asarray(self.contacts, dtype=float)
        n = np.asarray(self.normals, dtype=float)
        if c.ndim != 2 or c.shape[1] != 3 or c.shape[0] < 1 or n.shape != c.shape:
            raise BenchError(
                f"a planned grasp needs contacts and normals of the same shape (n, 3), got "
                f"{c.shape} and {n.shape}"
            )
        if not (np.isfinite(c).all() and np.isfinite(n).all()):
            raise BenchError("a planned grasp has non-finite contacts or normals")
        length = np.linalg.norm(n, axis=1, keepdims=True)
        if np.any(length < 1e-12):
            raise BenchError("a planned grasp has a zero normal")
        object.__setattr__(self, "contacts", c)
        object.__setattr__(self, "normals", n / length)


class Planner(ABC):
    """Base of every benchmark planner.

    Subclasses set :attr:`name` (the registry key, used on the command line) and
    :attr:`description`, and implement :meth:`plan`. A planner holds no state between calls and
    must be picklable (the runner ships it to worker processes and Ray tasks).
    """

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""

    def __init__(self, budget: Budget | None = None) -> None:
        self.budget = budget if budget is not None else Budget()

    @abstractmethod
    def plan(
        self,
        mesh: trimesh.Trimesh,
        *,
        fingers: int,
        mu: float,
        gravity: np.ndarray,
        rng: np.random.Generator,
        seed: int,
        fingertip_radius: float | None = None,
    ) -> PlannedGrasp:
        """Plan a grasp of ``mesh``.

        Parameters
        ----------
        mesh : trimesh.Trimesh
            The object, in metres.
        fingers : int
            Number of contacts to return.
        mu : float
            Friction coefficient of the scene.
        gravity : (3,) float
            Unit direction of gravity in the mesh's coordinates.
        rng : numpy.random.Generator
            The only source of randomness.
        seed : int
            The trial's seed (for planners that take a seed rather than a generator).
        fingertip_radius : float or None
            Radius of the hand's fingertips in mesh units (a planner that models its hand may
            use it; the point-contact baselines ignore it).

        Raises
        ------
        handlegrasp.errors.HandleGraspError
            The planner found no grasp (recorded as a planning failure, not a crash).
        """

    def __repr__(self) -> str:
        return f"{type(self).__name__}(budget={self.budget})"


def sample_surface(
    mesh: trimesh.Trimesh, count: int, rng: np.random.Generator, faces: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Area-weighted uniform samples on the surface of a mesh (or on some of its faces).

    Parameters
    ----------
    mesh : trimesh.Trimesh
    count : int
    rng : numpy.random.Generator
    faces : (m,) int or None
        Sample only these faces (a part); None: the whole surface.

    Returns
    -------
    points : (count, 3) float
    normals : (count, 3) float
        The outward face normal at each point.
    faces : (count,) int
        The face each point lies on.
    """
    pool = np.arange(len(mesh.faces)) if faces is None else np.asarray(faces, dtype=np.int64)
    area = np.asarray(mesh.area_faces, dtype=float)[pool]
    total = float(area.sum())
    if not math.isfinite(total) or total <= 0:
        raise BenchError("cannot sample a surface of zero area")
    picked = pool[rng.choice(len(pool), size=count, p=area / total)]
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    tri = np.asarray(mesh.triangles)[picked]
    points = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
    normals = np.asarray(mesh.face_normals)[picked]
    return points, normals, picked


def sample_sets(
    mesh: trimesh.Trimesh, sets: int, fingers: int, rng: np.random.Generator,
    faces: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """``sets`` independent sets of ``fingers`` surface samples (on ``faces`` when given).

    Returns (sets, fingers, 3) points and (sets, fingers, 3) outward normals.
    """
    points, normals, _ = sample_surface(mesh, sets * fingers, rng, faces)
    return points.reshape(sets, fingers, 3), normals.reshape(sets, fingers, 3)


def first_hull_closure(points: np.ndarray, normals: np.ndarray, mu: float,
                       edges: int) -> tuple[int | None, int]:
    """Index of the first of (sets, n, 3) contact sets that is force-closure by the exact
    convex-hull (qhull) test, or None; and how many sets the solver could not decide."""
    from handlegrasp import forceclosure as fc

    solver_errors = 0
    for k in range(len(points)):  # early exit: each test is one qhull call
        try:
            if fc.is_force_closure(points[k], normals[k], mu, edges=edges, method="hull"):
                return k, solver_errors
        except HandleGraspError:
            solver_errors += 1
    return None, solver_errors
