"""The value types the pipeline returns: :class:`Part` and :class:`GraspPlan`.

``GraspPlan.to_dict`` is the plan's JSON (``handlegrasp grasp --json``), schema
:data:`PLAN_SCHEMA`. Every length in it is in the input mesh's own units (never converted),
areas in those units squared, angles in radians, times in seconds. Its ``names`` entry says what
each of a part's 15 ``superquadric`` numbers and 8 ``code`` numbers is; each part also gives
them keyed by name (``superquadric_by_name``, ``code_by_name``). ``handle_found`` says whether
any part is a handle, ``no_handle_reason`` why not (None when one is); when none is, ``handle``
keeps its meaning, the part chosen to grasp. ``config`` is the plan's
:class:`~handlegrasp.config.PlanConfig` (every setting that made it; None when not recorded).
``observed`` says per contact whether it lies on the observed surface (all True for a mesh,
and for a single view's reconstructed surface). ``strategy`` says how the grasp fits the
handle (:data:`STRATEGIES`). Keys of earlier versions keep their meaning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from handlegrasp.errors import InputError
from handlegrasp.grasp import Grasp

__all__ = ["Part", "GraspPlan", "PLAN_SCHEMA", "UNITS", "STRATEGIES"]

#: Name and version of the plan's JSON layout: bumped when a key changes meaning or goes away
#: (version 1 had no ``schema`` key).
PLAN_SCHEMA = "handlegrasp.plan/2"
UNITS = {
    "length": "the input mesh's own units (not converted; metres if the mesh is in metres)",
    "area": "the input mesh's units squared",
    "angle": "radians",
    "time": "seconds",
}
#: How a grasp fits the part it is on (``GraspPlan.strategy``), chosen from the handle's geometry.
STRATEGIES = {
    "bar": "a handle attached at one end (a shaft, a pan's handle): its grip stretch and its "
           "interior (away from its seam) first",
    "loop": "a handle attached at both ends (a mug's, a bucket's): its grip stretch, then the "
            "whole part, up to its seams (its legs are where the pinches get their span)",
    "body": "no part is a handle (a ball, a box): the best grasp anywhere on the body, then "
            "part by part",
    "other-part": "no grasp closed on the handle: the contacts are on another part",
    "braced": "the handle alone holds too little of the weight (a small loop on a heavy body): "
              "a pinch on the handle, the other contacts braced on the body beside it",
}
_SUPERQUADRIC_MEANING = (
    "a1, a2, a3: half-sizes along the part's axes (length); e1, e2: shape exponents (e1 along "
    "z); kx, ky: tapering along z; k: bending curvature (1/length) in the plane at angle alpha "
    "(rad) about z; phi, theta, psi: ZYZ Euler angles of the part's axes (rad); px, py, pz: "
    "its centre (length)"
)
_CODE_MEANING = (
    "e1, e2: shape exponents; a1/s, a2/s, a3/s: half-sizes over s, the largest half-size among "
    "all the object's parts; kx, ky: tapering; bend: |k| a3, the bend half-angle (rad); in the "
    "canonical order of handlegrasp.coding; zeros for a part without a superquadric"
)


def _names() -> dict[str, Any]:
    from handlegrasp.coding import CODE_NAMES
    from handlegrasp.superquadric.model import PARAM_NAMES

    return {"superquadric": list(PARAM_NAMES), "superquadric_meaning": _SUPERQUADRIC_MEANING,
            "code": list(CODE_NAMES), "code_meaning": _CODE_MEANING}


def _array(value: object, shape: tuple[int | None, ...], name: str,
           dtype: type = float) -> np.ndarray:
    arr = np.asarray(value, dtype=dtype)
    if arr.ndim != len(shape) or any(
        s is not None and s != a for s, a in zip(shape, arr.shape, strict=True)
    ):
        want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        raise InputError(f"{name} must have shape {want}, got {arr.shape}")
    if arr.dtype.kind == "f" and not np.isfinite(arr).all():
        raise InputError(f"{name} must be finite")
    return arr


@dataclass(frozen=True)
class Part:
    """One segment of the object and its superquadric.

    Attributes
    ----------
    faces : (m,) int
        Indices of the part's faces in the INPUT mesh, each once. On an assembly planned on
        its union (:mod:`handlegrasp.shells`) an input face cut by a seam can be in two parts,
        and an input face hidden inside another shell is in none; ``area`` is measured on the
        surface that was planned on.
    superquadric : Superquadric or None
        The fitted model, in the input mesh's coordinates (None: see ``fit_error``).
    code : (8,) float
        The paper's part code (scale-normalised over all parts of the object).
    area : float
        The part's surface area, in the input's units squared.
    score : float
        The handle network's score for this part (higher = more handle-like).
    fit_error : str or None
        Why the part has no superquadric (None when it has one).
    """

    faces: np.ndarray
    superquadric: Any
    code: np.ndarray
    area: float
    score: float = float("nan")
    fit_error: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "faces", _array(self.faces, (None,), "faces", np.int64))
        object.__setattr__(self, "code", _array(self.code, (8,), "code"))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict; the numbers are named as in :func:`GraspPlan.to_dict`'s ``names``."""
        names = _names()
        params = None if self.superquadric is None else np.asarray(self.superquadric.params)
        return {
            "n_faces": int(len(self.faces)),
            "area": float(self.area),
            "superquadric": None if params is None else params.tolist(),
            "superquadric_by_name": None if params is None
            else dict(zip(names["superquadric"], params.tolist(), strict=True)),
            "shape_class": getattr(self.superquadric, "shape_class", None),
            "fit_error": self.fit_error,
            "code": self.code.tolist(),
            "code_by_name": dict(zip(names["code"], self.code.tolist(), strict=True)),
            "score": None if np.isnan(self.score) else float(self.score),
        }


@dataclass(frozen=True)
class GraspPlan:
    """A grasp on an object's handle, in the input mesh's coordinates.

    Attributes
    ----------
    contacts : (n, 3) float
        Contact points on the surface.
    normals : (n, 3) float
        Outward unit normals at the contacts (fingers push along -normal).
    handle : int
        Index of the handle in :attr:`parts`.
    parts : list of Part
        The object's parts.
    timings : dict
        Seconds per stage (``load``, ``frame``, ``segment``, ``fit``, ``handle``, ``grasp``,
        ``total``).
    force_closure : dict
        ``sufficient`` (bool), ``hull`` (bool), ``epsilon`` (float) for the final grasp.
    mu, fingers, seed : the settings the plan was made with.
    grasp_part : int
        The part the contacts are on: ``handle`` unless no grasp closed there. A handle that
        was cut into pieces standing out of the body together may carry them on its pieces
        too (a note says so; docs/ARCHITECTURE.md, "Data flow of plan_grasp", step 6). With no
        handle (``strategy == "body"``) the grasp is sought on the whole body first, and its
        contacts may lie on any part (the note then says "anywhere on it").
    notes : list of str
        What the pipeline had to work around (e.g. a fallback part).
    frame : ObjectFrame or None
        The object frame the pipeline worked in.
    fingertip_radius : float or None
        Radius of the fingertip sphere the contacts leave room for, in mesh units (0: a point
        fingertip; None: not recorded).
    fingertip_radius_source : str or None
        ``"given"`` (the caller's ``fingertip_radius``) or ``"default rule"``
        (:func:`handlegrasp.fingertip.fingertip_radius` on the object's largest extent, the
        mesh taken to be in metres).
    body : BodyChoice or None
        Which body of the mesh was planned on (``body.count`` > 1: the mesh held several and
        the largest by surface area was used; see :mod:`handlegrasp.bodies`).
    gravity : (3,) float or None
        The unit gravity direction the contacts resist, in the mesh's coordinates (None: the
        weight was not considered).
    input_path : str or None
        The mesh file planned on (None when planned on a mesh object).
    handle_method : str or None
        The rules that chose the handle (:data:`handlegrasp.methods.HANDLE_METHODS`;
        None: not recorded).
    handle_found : bool
        Whether some part is a handle (False for a ball, a box, an apple:
        :mod:`handlegrasp.handle.nohandle`). When False, :attr:`handle` is only the part the
        grasp is on, the body's best.
    no_handle_reason : str or None
        Why no part is a handle; None exactly when ``handle_found``.
    config : PlanConfig or None
        The settings the plan was made with (:class:`handlegrasp.config.PlanConfig`; None:
        not recorded).
    observed : (n,) bool
        Per contact, whether it lies on the observed surface (the input mesh, or the surface a
        single view saw) rather than on a fitted model of an unseen side; default all True.
    strategy : str or None
        How the grasp fits the handle, one of :data:`STRATEGIES` (None: not recorded).
    """

    contacts: np.ndarray
    normals: np.ndarray
    handle: int
    parts: list[Part]
    timings: dict[str, float]
    force_closure: dict[str, Any]
    mu: float
    fingers: int
    seed: int
    grasp_part: int = -1
    notes: list[str] = field(default_factory=list)
    frame: Any = None
    fingertip_radius: float | None = None
    fingertip_radius_source: str | None = None
    body: Any = None
    gravity: np.ndarray | None = None
    input_path: str | None = None
    handle_method: str | None = None
    handle_found: bool = True
    no_handle_reason: str | None = None
    config: Any = None
    observed: np.ndarray | None = None
    strategy: str | None = None

    def __post_init__(self) -> None:
        if self.strategy is not None and self.strategy not in STRATEGIES:
            raise InputError(f"strategy must be one of {sorted(STRATEGIES)} or None, got "
                             f"{self.strategy!r}")
        grasp = Grasp(self.contacts, self.normals)  # the one grasp validator; unit normals
        object.__setattr__(self, "contacts", grasp.contacts)
        object.__setattr__(self, "normals", grasp.normals)
        contacts = grasp.contacts
        observed = np.ones(len(contacts), dtype=bool) if self.observed is None \
            else np.asarray(self.observed)
        if observed.shape != (len(contacts),) or observed.dtype != bool:
            raise InputError(f"observed must be a ({len(contacts)},) bool array, one per "
                             f"contact, got {observed.dtype} of shape {observed.shape}")
        object.__setattr__(self, "observed", observed)
        if not 0 <= self.handle < len(self.parts):
            raise InputError(f"handle {self.handle} is not an index into {len(self.parts)} parts")
        if self.grasp_part < 0:
            object.__setattr__(self, "grasp_part", self.handle)
        if self.gravity is not None:
            object.__setattr__(self, "gravity", _array(self.gravity, (3,), "gravity"))
        if not isinstance(self.handle_found, bool | np.bool_):
            raise InputError(f"handle_found must be a bool, got {self.handle_found!r}")
        object.__setattr__(self, "handle_found", bool(self.handle_found))
        reason = self.no_handle_reason
        if self.handle_found != (reason is None) or not (reason is None or
                                                          (isinstance(reason, str) and reason)):
            raise InputError("no_handle_reason must be a non-empty str exactly when handle_found "
                             f"is False, got handle_found={self.handle_found!r} and "
                             f"no_handle_reason={reason!r}")
        if self.config is not None:
            from handlegrasp.config import PlanConfig

            if not isinstance(self.config, PlanConfig):
                raise InputError(f"config must be a PlanConfig or None, got "
                                 f"{type(self.config).__name__}")

    @property
    def handle_part(self) -> Part:
        return self.parts[self.handle]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (what ``handlegrasp grasp --json`` prints; see the module
        docstring for its schema, :data:`PLAN_SCHEMA`, and :data:`UNITS`)."""
        from handlegrasp import __version__

        return {
            "schema": PLAN_SCHEMA,
            "handlegrasp_version": __version__,
            "units": dict(UNITS),
            "names": _names(),
            "input_path": self.input_path,
            "contacts": self.contacts.tolist(),
            "normals": self.normals.tolist(),
            "observed": [bool(v) for v in self.observed],
            "handle": int(self.handle),
            "handle_found": self.handle_found,
            "no_handle_reason": self.no_handle_reason,
            "grasp_part": int(self.grasp_part),
            "handle_faces": self.parts[self.handle].faces.tolist(),
            "grasp_part_faces": self.parts[self.grasp_part].faces.tolist(),
            "parts": [p.to_dict() for p in self.parts],
            "force_closure": {k: (float(v) if isinstance(v, float | np.floating) else v)
                              for k, v in self.force_closure.items()},
            "timings": {k: float(v) for k, v in self.timings.items()},
            "mu": float(self.mu),
            "fingers": int(self.fingers),
            "seed": int(self.seed),
            "gravity": None if self.gravity is None else self.gravity.tolist(),
            "notes": list(self.notes),
            "frame": None if self.frame is None else self.frame.to_dict(),
            "fingertip_radius": None if self.fingertip_radius is None
            else float(self.fingertip_radius),
            "fingertip_radius_source": self.fingertip_radius_source,
            "body": None if self.body is None else self.body.to_dict(),
            "handle_method": self.handle_method,
            "config": None if self.config is None else self.config.to_dict(),
            "strategy": self.strategy,
        }
