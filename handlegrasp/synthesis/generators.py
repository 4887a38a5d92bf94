"""The candidate-generator interface: a search proposes scored grasps, the synthesiser ranks.

A generator looks at a :class:`~.problem.Problem` and proposes :class:`Candidate` grasps, each
already certified force-closure and scored (:func:`score`, or its own refinement); it says in its
:class:`Proposal` what it tried, for the error when nothing closes. The synthesiser asks the
generators of ``SynthesisConfig.searches`` in turn and keeps the best candidate of the first
that proposes any: the structured pinch search (:mod:`.pinch_search`), then the random
n-th-finger search (:mod:`.random_search`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from handlegrasp.forceclosure.quality import (
    finger_limited_reach,
    sub_hull_reaches,
    task_directions,
)

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["Candidate", "Proposal", "CandidateGenerator", "best", "score"]


@dataclass(frozen=True, eq=False)
class Candidate:
    """One certified grasp a generator proposes.

    Attributes
    ----------
    contacts : (n, 3) float
    normals : (n, 3) float
        Unit outward face normals.
    rows : (n,) int
        Each contact's row in ``Problem.face_ids``.
    quality : float
        The score the synthesiser ranks by (higher is better).
    """

    contacts: np.ndarray
    normals: np.ndarray
    rows: np.ndarray
    quality: float


@dataclass(frozen=True, eq=False)
class Proposal:
    """What a generator found.

    Attributes
    ----------
    candidates : tuple of Candidate
        Certified grasps, in the generator's order (empty: none).
    tries : int
        Seed sets the generator drew (0 for the pinch search).
    closing : int
        Closing contacts or sets found.
    why : str
        What was tried, when there are no candidates (the synthesiser's error message).
    undecided : int
        Sets the exact solver could not decide (counted as not closing).
    """

    candidates: tuple[Candidate, ...]
    tries: int = 0
    closing: int = 0
    why: str = ""
    undecided: int = 0


class CandidateGenerator(Protocol):
    """A search over a part: ``propose(problem, rng) -> Proposal``; all randomness from ``rng``."""

    name: str

    def propose(self, problem: Problem, rng: np.random.Generator) -> Proposal: ...


def best(candidates: tuple[Candidate, ...]) -> Candidate:
    """The highest-quality candidate, the first of equals."""
    top = candidates[0]
    for cand in candidates[1:]:
        if cand.quality > top.quality:
            top = cand
    return top


def score(points: np.ndarray, normals: np.ndarray, problem: Problem) -> float:
    """The score candidates rank by, for ``(n, 3)`` contacts and unit normals.

    * without gravity: the largest Ferrari-Canny L1 epsilon, its lower bound from the hull of
      ``config.score_edges`` edges per pyramid
      (:func:`~handlegrasp.forceclosure.quality.sub_hull_reaches`; moments about ``center``,
      divided by the part's radius about ``center``);
    * with gravity: every force-closure grasp resists the weight *if squeezed hard enough*, so
      what matters physically is how hard: the largest weight (plus a shake of ``shake`` g
      along all three axes at once) held when no finger pushes with a normal force above one,
      the weight acting at ``center``
      (:func:`~handlegrasp.forceclosure.quality.finger_limited_reach` along the task wrenches
      ``(-g_hat + shake c, 0)``, ``c`` the corners of ``{-1, 1}^3``; it does not depend on the
      length scale).

    0 when even the sub-hull does not hold the origin.
    """
    mu, edges, c, scale = problem.mu, problem.edges, problem.center, problem.scale
    bound = sub_hull_reaches(points, normals, mu, edges, c, scale, problem.config.score_edges)
    if bound is None:
        return 0.0
    if problem.gravity is None:
        return float(bound[0])
    return finger_limited_reach(points, normals, mu, edges, c, scale,
                                task_directions(problem.gravity, problem.config.shake))
