"""Benchmark planners: a registry of :class:`Planner` classes by name.

A new planner is one class (a :class:`Planner` subclass with a ``name``) and one line in
:data:`PLANNERS` below, or ``register(MyPlanner)`` from outside.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from benchmarks.errors import BenchError
from handlegrasp.errors import choices

from .base import Budget, PlannedGrasp, Planner, sample_sets, sample_surface
from .handle import HandlePlanner
from .handle_hull import HandleHullPlanner
from .hull_best import HullBestPlanner
from .hull_random import HullRandomPlanner
from .random import RandomPlanner

__all__ = [
    "Budget", "PlannedGrasp", "Planner", "PLANNERS", "register", "get_planner", "planner_names",
    "sample_surface", "sample_sets", "HandlePlanner", "HandleHullPlanner", "HullBestPlanner",
    "HullRandomPlanner", "RandomPlanner",
]

#: name -> planner class, in the order the report lists them
PLANNERS: dict[str, type[Planner]] = {}


def register(cls: type[Planner]) -> type[Planner]:
    """Add a planner class to the registry under ``cls.name`` (usable as a decorator)."""
    if not (isinstance(cls, type) and issubclass(cls, Planner)) or not cls.name:
        raise BenchError(f"a planner must be a Planner subclass with a name, got {cls!r}")
    PLANNERS[cls.name] = cls
    return cls


for _cls in (HandlePlanner, HandleHullPlanner, HullRandomPlanner, HullBestPlanner, RandomPlanner):
    register(_cls)


def planner_names() -> list[str]:
    """Registered planner names, in report order."""
    return list(PLANNERS)


def get_planner(name: str, budget: Budget | None = None,
                options: Mapping[str, Any] | None = None) -> Planner:
    """An instance of the planner registered as ``name`` (:class:`BenchError` lists the valid
    ones otherwise), with ``options`` (``plan_grasp``'s settings changed,
    :mod:`benchmarks.plan_options`) when it takes them; a planner that does not ignores them."""
    cls = PLANNERS.get(name)
    if cls is None:
        raise BenchError(f"unknown planner {name!r}; valid: {choices(PLANNERS)}")
    return cls(budget, options) if options and cls.takes_options else cls(budget)
