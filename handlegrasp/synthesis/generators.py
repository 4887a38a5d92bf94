"""The candidate-generator interface: a search proposes scored grasps, the synthesiser ranks.

A generator looks at a :class:`~.problem.Problem` and proposes :class:`Candidate` grasps, each
already certified force-closure and scored by the rule of :mod:`.synthesiser`; it says in its
:class:`Proposal` what it tried, for the error when nothing closes. The synthesiser asks the
generators of ``SynthesisConfig.searches`` in turn and keeps the best candidate of the first
that proposes any: the structured pinch search (:mod:`.pinch_search`), then the random
n-th-finger search (:mod:`.random_search`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["Candidate", "Proposal", "CandidateGenerator", "generator", "best"]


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
    """

    candidates: tuple[Candidate, ...]
    tries: int = 0
    closing: int = 0
    why: str = ""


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


def generator(name: str) -> CandidateGenerator:
    """The generator a ``SynthesisConfig.searches`` entry names."""
    from .pinch_search import PinchSearch
    from .random_search import RandomSearch

    return {"pinch": PinchSearch, "random": RandomSearch}[name]()
