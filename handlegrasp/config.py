"""What makes a plan besides the mesh, fingers, friction, seed and gravity: :class:`PlanConfig`.

``plan_grasp(mesh, fingers, mu, seed, gravity, config=PlanConfig(...))`` takes one, the plan
keeps it (``GraspPlan.config``) and its JSON writes it (``"config"``), the way
``envs.TrialConfig`` is recorded with every trial. The keyword options of ``plan_grasp``
(``fit_points=...``) build one; :data:`OPTIONS` names them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from handlegrasp.errors import InputError, choices
from handlegrasp.methods import DEFAULT_METHOD, HANDLE_METHODS
from handlegrasp.superquadric.parts import FIT_POINTS

__all__ = ["PlanConfig", "OPTIONS", "LOAD_OPTIONS", "DEFAULT_EDGES", "FIT_SEED"]

# plan_grasp seeds the analysis with this, not with the plan's seed: which part is the handle
# is a property of the object, and must not change with the seed of the contact search.
FIT_SEED = 0

DEFAULT_EDGES = 8  # sides of the linearised friction cone in the contact search and the checks
#: the keywords of :func:`handlegrasp.mesh.load_mesh` a plan may set
LOAD_OPTIONS = ("max_faces", "max_bytes", "repair")


def _integer(value: object, name: str, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
        raise InputError(f"{name} must be an integer >= {least}, got {value!r}")
    return int(value)


def _options(value: object, name: str) -> dict[str, Any] | None:
    if value is None:
        return None
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise InputError(f"{name} must be a dict of options by name or None, got {value!r}")
    return dict(value)


@dataclass(frozen=True)
class PlanConfig:
    """The settings of one plan, checked on construction.

    Attributes
    ----------
    segment : dict or None
        Options for :func:`handlegrasp.segment` (``method`` and the segmenter's own); None:
        the default segmenter. Copied on construction.
    fit_points : int
        Points sampled on each part for its superquadric fit (>= ``superquadric.MIN_POINTS``).
    fit_seed : int
        Seed of the analysis (samples and fits): the handle is a property of the object, so it
        does not follow the plan's seed.
    handle_method : str
        A key of :data:`handlegrasp.methods.HANDLE_METHODS`.
    weights : str, os.PathLike, HandleNet or None
        HandleNet weights; None: the shipped ones.
    load : dict or None
        Keywords of :func:`handlegrasp.mesh.load_mesh` (:data:`LOAD_OPTIONS`). Copied.
    budget : int or None
        Tries of the contact search; None: ``forceclosure.synthesize``'s default.
    edges : int
        Sides of the linearised friction cone (>= 3).
    fingertip_radius : float or None
        In mesh units: contacts leave room for a fingertip sphere this big (0: a point
        fingertip); None: the rule of :mod:`handlegrasp.fingertip`, the mesh taken to be in
        metres.
    synthesis : SynthesisConfig or None
        How the contact search searches and ranks (:class:`handlegrasp.SynthesisConfig`);
        None: its defaults, recorded as such.
    """

    segment: dict[str, Any] | None = None
    fit_points: int = FIT_POINTS
    fit_seed: int = FIT_SEED
    handle_method: str = DEFAULT_METHOD
    weights: Any = None
    load: dict[str, Any] | None = None
    budget: int | None = None
    edges: int = DEFAULT_EDGES
    fingertip_radius: float | None = None
    synthesis: Any = None

    def __post_init__(self) -> None:
        from handlegrasp.superquadric.fit import MIN_POINTS

        seg = _options(self.segment, "segment")
        if seg is not None:
            from handlegrasp.segmentation.api import segmenter

            segmenter(**seg)  # the segmentation's own check: method and options
        object.__setattr__(self, "segment", seg)
        object.__setattr__(self, "fit_points", _integer(self.fit_points, "fit_points",
                                                        MIN_POINTS))
        object.__setattr__(self, "fit_seed", _integer(self.fit_seed, "fit_seed", 0))
        if self.handle_method not in HANDLE_METHODS:
            raise InputError(f"unknown handle_method {self.handle_method!r}; valid: "
                             f"{choices(HANDLE_METHODS)}")
        if self.weights is not None and not isinstance(self.weights, str | os.PathLike):
            from handlegrasp.handle.net import HandleNet

            if not isinstance(self.weights, HandleNet):
                raise InputError(f"weights must be a path of HandleNet weights, a HandleNet or "
                                 f"None (the shipped ones), got {type(self.weights).__name__}")
        load = _options(self.load, "load")
        if load is not None and set(load) - set(LOAD_OPTIONS):
            raise InputError(f"unknown load option(s) {sorted(set(load) - set(LOAD_OPTIONS))}; "
                             f"valid: {choices(LOAD_OPTIONS)}")
        object.__setattr__(self, "load", load)
        if self.budget is not None:
            object.__setattr__(self, "budget", _integer(self.budget, "budget", 1))
        object.__setattr__(self, "edges", _integer(self.edges, "edges", 3))
        radius = self.fingertip_radius
        if radius is not None and (isinstance(radius, bool)
                                   or not isinstance(radius, int | float | np.number)
                                   or not math.isfinite(radius) or radius < 0):
            raise InputError(f"fingertip_radius must be a finite length >= 0 in mesh units (0: "
                             f"a point fingertip) or None (the default rule), got {radius!r}")
        if self.synthesis is not None:
            from handlegrasp.synthesis.config import SynthesisConfig

            if not isinstance(self.synthesis, SynthesisConfig):
                raise InputError(f"synthesis must be a handlegrasp.SynthesisConfig or None (its "
                                 f"defaults), got {type(self.synthesis).__name__}")

    @classmethod
    def from_options(cls, **opts: Any) -> PlanConfig:
        """A config from ``plan_grasp``'s keyword options (:data:`OPTIONS`).

        Raises
        ------
        InputError
            An unknown option (the message lists the valid ones) or a bad value.
        """
        unknown = sorted(set(opts) - set(OPTIONS))
        if unknown:
            raise InputError(f"unknown option(s) {unknown}; valid options are {list(OPTIONS)}")
        return cls(**opts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every field; ``weights`` as its path, or ``"HandleNet (in memory)"``."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        w = self.weights
        out["weights"] = None if w is None else (
            os.fspath(w) if isinstance(w, str | os.PathLike) else "HandleNet (in memory)")
        out["fingertip_radius"] = None if self.fingertip_radius is None \
            else float(self.fingertip_radius)
        out["synthesis"] = None if self.synthesis is None else self.synthesis.to_dict()
        return out


#: the keyword options of :func:`handlegrasp.plan_grasp`: the fields of :class:`PlanConfig`
OPTIONS = tuple(f.name for f in fields(PlanConfig))
