"""Mesh-level grasp synthesis: n certified force-closure contacts on a part of a mesh.

Built on :mod:`handlegrasp.forceclosure` (the maths on points and normals)::

    synthesize(mesh, faces, fingers, mu, rng, *, gravity=None, center=None, edges=8,
               fingertip_radius=None, budget=None, config=None) -> SynthesizedGrasp

``problem`` validates the arguments into one :class:`Problem`; the candidate generators
(``generators``: the pinch search of ``pinch_search`` over the geometry of ``pinch``, the
random search of ``random_search``) propose certified grasps on it, and ``synthesiser`` ranks
them. ``contacts`` places contacts and tests fingertip reach; every tuning number is a field
of :class:`SynthesisConfig`. ``sampled`` is the classic sampling planners' search
(random sets ranked by the hull test or epsilon) as a generator, for the benchmark's baselines.
"""

from __future__ import annotations

from .config import SEARCHES, SynthesisConfig
from .contacts import ReachFilter, sample_contacts, spread_seeds
from .generators import Candidate, CandidateGenerator, Proposal, score
from .pinch_search import PinchSearch
from .problem import Problem, check_synthesis
from .random_search import RandomSearch
from .sampled import RULES, SampledSets, sample_sets, sample_surface
from .synthesiser import GENERATORS, SynthesizedGrasp, synthesize

__all__ = ["synthesize", "SynthesizedGrasp", "SynthesisConfig", "SEARCHES", "Problem",
           "check_synthesis", "Candidate", "CandidateGenerator", "Proposal", "PinchSearch",
           "RandomSearch", "ReachFilter", "sample_contacts", "spread_seeds", "score", "GENERATORS",
           "SampledSets", "RULES", "sample_surface", "sample_sets"]
