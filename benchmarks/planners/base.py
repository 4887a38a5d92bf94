"""The planner interface of the benchmark: one abstract base, one concrete class per file.

A planner turns an object's mesh into ``n`` contacts with outward normals. Every planner of a
run gets the same :class:`Budget` (how many contact sets it may draw), the same number of
fingers, the same friction coefficient and the scene's gravity direction in the mesh's
coordinates, and the runner times :meth:`Planner.plan` from the outside, so the numbers are
comparable whatever a planner reports about itself.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import trimesh

from benchmarks.errors import BenchError
from handlegrasp.errors import InputError
from handlegrasp.grasp import Grasp
from handlegrasp.synthesis.sampled import sample_sets, sample_surface

__all__ = ["Budget", "PlannedGrasp", "Planner", "sample_surface", "sample_sets"]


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
    """A planner's answer: a :class:`handlegrasp.grasp.Grasp` and what the planner reports.

    Attributes
    ----------
    contacts : (n, 3) float
        Contact points in the mesh's coordinates.
    normals : (n, 3) float
        Outward normals at the contacts (any non-zero length given; unit once made).
    timings : dict[str, float]
        Seconds per stage, as the planner reports them.
    info : dict[str, Any]
        JSON-ready facts (sets drawn, epsilon, handle part...), recorded in the trial's line.
    observed : (n,) bool or None
        Per contact, whether it lies on the surface the planner saw (None: all); a contact on a
        fitted unseen side is a guess, which the harness starts farther out
        (:attr:`handlegrasp.Grasp.observed`).
    grasp : Grasp
        The validated contacts, unit normals and ``observed`` flags (``contacts`` and
        ``normals`` are its arrays).

    Raises
    ------
    BenchError
        Bad shapes, NaN or inf, zero normals (:func:`handlegrasp.grasp.check_contacts`).
    """

    contacts: np.ndarray
    normals: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    observed: np.ndarray | None = None
    grasp: Grasp = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        try:
            grasp = Grasp.normalised(self.contacts, self.normals, error=BenchError,
                                     observed=self.observed)
        except BenchError:
            raise
        except InputError as exc:  # a bad ``observed``: as the bench's own error
            raise BenchError(str(exc)) from exc
        object.__setattr__(self, "observed", grasp.observed)
        object.__setattr__(self, "grasp", grasp)
        object.__setattr__(self, "contacts", grasp.contacts)
        object.__setattr__(self, "normals", grasp.normals)


class Planner(ABC):
    """Base of every benchmark planner.

    Subclasses set :attr:`name` (the registry key, used on the command line) and
    :attr:`description`, and implement :meth:`plan`. A planner holds no state between calls and
    must be picklable (the runner ships it to worker processes and Ray tasks).
    """

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""
    #: whether the planner runs ``plan_grasp`` and takes ``--planner-option`` changes
    #: (:mod:`benchmarks.plan_options`)
    takes_options: ClassVar[bool] = False

    def __init__(self, budget: Budget | None = None,
                 options: Mapping[str, Any] | None = None) -> None:
        self.budget = budget if budget is not None else Budget()
        if options and not self.takes_options:
            raise BenchError(f"planner {self.name!r} takes no planner options (plan_grasp's "
                             f"settings), got {sorted(options)}")
        #: ``{field: value}`` changes of ``plan_grasp``'s settings, held by the instance so
        #: they travel with it to worker processes
        self.options: dict[str, Any] = dict(options or {})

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
        extra = f", options={self.options}" if self.options else ""
        return f"{type(self).__name__}(budget={self.budget}{extra})"
