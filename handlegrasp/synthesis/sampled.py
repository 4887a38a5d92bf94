"""Random contact sets on a mesh's faces: the classic sampling planners' search, as a generator.

:class:`SampledSets` draws ``sets`` independent sets of ``fingers`` area-weighted surface
points (on some faces, or the whole surface) and ranks them by one of :data:`RULES`:

* ``"first-closure"``: the first set that is force-closure by the exact convex-hull (qhull)
  test, the sets tested in order (each test is one qhull call);
* ``"best-epsilon"``: every set scored by the Ferrari-Canny L1 epsilon, the best proposed;
* ``"unchecked"``: the first set, with no test at all (the floor every planner must beat).

It knows nothing of parts, reach or balance; the benchmark's ``hull-random``, ``hull-best``,
``random`` and ``handle-hull`` planners are this generator with one rule each.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from handlegrasp.errors import HandleGraspError, InputError
from handlegrasp.sampling import sample_triangles

from .generators import Candidate, Proposal

if TYPE_CHECKING:
    import trimesh

    from .problem import Problem

__all__ = ["SampledSets", "RULES", "sample_surface", "sample_sets"]

#: how :class:`SampledSets` ranks its sets.
RULES = ("first-closure", "best-epsilon", "unchecked")


def sample_surface(mesh: trimesh.Trimesh, count: int, rng: np.random.Generator,
                   faces: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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

    Raises
    ------
    InputError
        The faces have no area.
    """
    pool = np.arange(len(mesh.faces)) if faces is None else np.asarray(faces, dtype=np.int64)
    area = np.asarray(mesh.area_faces, dtype=float)[pool]
    total = float(area.sum())
    if not math.isfinite(total) or total <= 0:
        raise InputError("cannot sample a surface of zero area")
    points, rows = sample_triangles(np.asarray(mesh.triangles)[pool], count, rng, areas=area)
    picked = pool[rows]
    normals = np.asarray(mesh.face_normals)[picked]
    return points, normals, picked


def sample_sets(mesh: trimesh.Trimesh, sets: int, fingers: int, rng: np.random.Generator,
                faces: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``sets`` independent sets of ``fingers`` surface samples (on ``faces`` when given).

    Returns ``(sets, fingers, 3)`` points and ``(sets, fingers, 3)`` outward normals.
    """
    points, normals, _ = sample_surface(mesh, sets * fingers, rng, faces)
    return points.reshape(sets, fingers, 3), normals.reshape(sets, fingers, 3)


@dataclass(frozen=True)
class SampledSets:
    """Random contact sets ranked by one rule (module docstring); a candidate generator.

    Attributes
    ----------
    sets : int
        Sets drawn, >= 1.
    rule : str
        One of :data:`RULES`.
    edges : int
        Friction pyramid sides of the tests.
    """

    name: ClassVar[str] = "sampled"
    sets: int
    rule: str = "first-closure"
    edges: int = 8

    def __post_init__(self) -> None:
        if isinstance(self.sets, bool) or not isinstance(self.sets, int) or self.sets < 1:
            raise InputError(f"SampledSets.sets must be an integer >= 1, got {self.sets!r}")
        if self.rule not in RULES:
            raise InputError(f"SampledSets.rule must be one of {RULES}, got {self.rule!r}")

    def draw(self, mesh: trimesh.Trimesh, fingers: int, rng: np.random.Generator,
             faces: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The ``(sets, fingers, 3)`` points and normals (:func:`sample_sets`)."""
        return sample_sets(mesh, self.sets, fingers, rng, faces)

    def rank(self, points: np.ndarray, normals: np.ndarray, mu: float) -> Proposal:
        """Rank drawn ``(sets, fingers, 3)`` sets by the rule.

        Returns
        -------
        Proposal
            At most one candidate (``rows``: its set's index); ``tries``: sets tested (all of
            them for ``"best-epsilon"``); ``closing``: force-closure sets seen; ``undecided``:
            sets the solver could not decide.
        """
        from handlegrasp import forceclosure as fc

        def one(k: int, quality: float) -> tuple[Candidate]:
            return (Candidate(points[k], normals[k], np.full(points.shape[1], k), quality),)

        if self.rule == "unchecked":
            return Proposal(one(0, 0.0), 1, 0)
        undecided = 0
        if self.rule == "first-closure":
            for k in range(len(points)):  # early exit: each test is one qhull call
                try:
                    if fc.is_force_closure(points[k], normals[k], mu, edges=self.edges,
                                           method="hull"):
                        return Proposal(one(k, 0.0), k + 1, 1, undecided=undecided)
                except HandleGraspError:
                    undecided += 1
            return Proposal((), len(points), 0, "no set passed the hull test", undecided)
        eps = np.zeros(len(points))
        for k in range(len(points)):  # one qhull call per set
            try:
                eps[k] = fc.epsilon_quality(points[k], normals[k], mu, edges=self.edges)
            except HandleGraspError:
                undecided += 1
        best = int(np.argmax(eps))
        closing = int(np.count_nonzero(eps > 0))
        if not eps[best] > 0.0:
            return Proposal((), len(points), closing, "no set is force-closure", undecided)
        return Proposal(one(best, float(eps[best])), len(points), closing, undecided=undecided)

    def propose(self, problem: Problem, rng: np.random.Generator) -> Proposal:
        """Draw on the problem's part and rank (reach and spacing are not modelled)."""
        points, normals = self.draw(problem.mesh, problem.fingers, rng, problem.face_ids)
        return self.rank(points, normals, problem.mu)
