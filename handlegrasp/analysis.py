"""Finding the handle of a mesh (paper III-IV): the object taken apart
(:func:`handlegrasp.parts.take_apart`: load, object frame, segmentation, one superquadric per
part), the parts' codes, then the network's choice and the geometric rules
(:mod:`handlegrasp.handle`), and whether any part is a handle at all.

:func:`handlegrasp.plan_grasp` then puts fingers on the handle; the bench's ``handle-hull``
planner samples contact sets on it. All of it runs on the normalised copy of the mesh
(:func:`handlegrasp.frame.normalised`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import trimesh

from handlegrasp.config import FIT_SEED
from handlegrasp.errors import InputError, choices
from handlegrasp.frame import ObjectFrame
from handlegrasp.mesh import MeshSource
from handlegrasp.methods import DEFAULT_METHOD, HANDLE_METHODS
from handlegrasp.parts import take_apart
from handlegrasp.superquadric.fit import FitConfig
from handlegrasp.superquadric.parts import FIT_POINTS
from handlegrasp.timing import Clock

__all__ = ["Analysis", "find_handle", "FIT_SEED"]



@dataclass(frozen=True)
class Analysis:
    """The object taken apart: everything :func:`plan_grasp` knows before placing fingers.

    All geometry is in the normalised frame (see :func:`handlegrasp.frame.normalised`).

    Attributes
    ----------
    mesh : trimesh.Trimesh
        The loaded (validated, repaired) mesh, input coordinates; only its largest body when it
        holds several (``metadata["face_index"]`` maps its faces to the input's either way).
    frame : ObjectFrame
    size : float
        Normalisation length (input units).
    unit : trimesh.Trimesh
        The normalised mesh.
    part_faces : list of (m_i,) int
        Faces of each part, indices into ``mesh`` / ``unit``.
    areas : (S,) float
        Part areas in the normalised frame.
    fitted : list of Superquadric or None
        Each part's superquadric in the normalised frame (None where the fit failed).
    codes : (S, 8) float
        Part codes (NaN rows for parts without a superquadric).
    scores : (S,) float
        Tournament scores of the candidate parts (NaN for parts that were not candidates).
    candidates : list of int
        Parts that took part in the choice (fitted, and not tiny).
    handle : int
        The chosen part.
    fit_errors : list of str or None
        Per part, why it has no superquadric (None where it has one).
    body : BodyChoice or None
        Which body of the input ``mesh`` is (:mod:`handlegrasp.bodies`).
    method : str
        The handle method that chose (:data:`handlegrasp.methods.HANDLE_METHODS`).
    shapes : PartShapes or None
        Every part's stand-out measures (:mod:`handlegrasp.handle.standout`); None when the
        method does not use them or the object is one part.
    no_handle : str or None
        Why no part is a handle (a ball, a box, an apple:
        :func:`handlegrasp.handle.nohandle.no_handle_reason`); None when one is.
    pieces : list of int
        The handle and the touching parts that stand out of the body with it, the handle first
        (:mod:`handlegrasp.handle.pieces`: a handle the segmentation cut apart);
        ``[handle]`` when it is in one piece.
    shells : ShellFusion or None
        The body's closed shells fused into one surface before segmentation
        (:mod:`handlegrasp.shells`); None when it was used as loaded.
    """

    mesh: trimesh.Trimesh
    frame: ObjectFrame
    size: float
    unit: trimesh.Trimesh
    part_faces: list[np.ndarray]
    areas: np.ndarray
    fitted: list[Any]
    codes: np.ndarray
    scores: np.ndarray
    candidates: list[int]
    handle: int
    fit_errors: list[str | None] = field(default_factory=list)
    body: Any = None
    method: str = DEFAULT_METHOD
    shapes: Any = None
    no_handle: str | None = None
    pieces: list[int] = field(default_factory=list)
    shells: Any = None

    def __post_init__(self) -> None:
        if not self.pieces:
            object.__setattr__(self, "pieces", [self.handle])

    def part_order(self) -> list[int]:
        """The parts to place a grasp on, in the order to try them: the handle, then the other
        candidates by falling score (a part with no score last)."""
        scores = np.nan_to_num(np.asarray(self.scores, dtype=float), nan=-1.0)
        return [self.handle] + [i for i in np.argsort(-scores).tolist()
                                if i != self.handle and i in self.candidates]


def find_handle(mesh_or_path: MeshSource, seed: int | np.random.Generator = 0, *,
                segment: dict | None = None, fit_points: int = FIT_POINTS,
                weights: Any = None, load: dict | None = None,
                clock: Clock | None = None, handle_method: str = DEFAULT_METHOD,
                partial: bool = False,
                fit_config: FitConfig | None = None,
                fingertip_radius: float | str | None = "rule",
                camera: np.ndarray | None = None,
                support: np.ndarray | None = None) -> Analysis:
    """Load, frame, segment, fit and code the object, and choose its handle.

    A mesh that holds several separate bodies is taken apart on loading and only its largest
    is analysed (:func:`handlegrasp.bodies.choose_body`; ``Analysis.body`` says which).

    Parameters
    ----------
    mesh_or_path
        A mesh file path or a ``trimesh.Trimesh``.
    seed
        Seed (or generator) of the point samples and fits.
    segment
        Options for :func:`handlegrasp.segment` (e.g. ``{"method": "coacd"}``).
    fit_points
        Points sampled on each part for its fit.
    weights
        HandleNet weights (a path or a HandleNet); None = the shipped ones.
    load
        Keyword arguments for :func:`handlegrasp.mesh.load_mesh` (``max_faces``,
        ``max_bytes``).
    clock
        Times the stages ``load``, ``frame``, ``segment``, ``fit`` and ``handle``.
    handle_method
        Which rules choose the handle: a key of
        :data:`handlegrasp.methods.HANDLE_METHODS` (``"paper"``: the network alone).
    partial
        The mesh is one view's open surface (its parts seen from one side): the no-handle
        rule's bridges (:func:`handlegrasp.handle.nohandle.no_handle_reason`) take that into
        account, and a part's model that runs on past what was seen of it is cut back to its
        points (:func:`handlegrasp.superquadric.parts.trim_to_seen`).
    fit_config
        The parts' :class:`~handlegrasp.superquadric.FitConfig` (None: the default; a single
        view's: :data:`handlegrasp.superquadric.parts.VIEW_FIT`).
    fingertip_radius
        The fingertips that will grasp it (mesh units; ``"rule"``: the default fingertip rule,
        the mesh taken to be in metres; None: none): on an object much bigger than the hand,
        parts as big as a grip are kept and compete although they are a small share of its
        surface (:func:`handlegrasp.parts.take_apart`).
    camera, support
        A ``partial`` mesh's camera position (3,) and support plane (4,) or None: the parts'
        fits keep out of what the view saw empty (:func:`handlegrasp.parts.take_apart`).

    Raises
    ------
    MeshError
        The mesh cannot be used.
    InputError
        An unknown ``handle_method``.
    PlanError
        No part of several could be fitted (a single part is the handle, fitted or not).
    """
    from handlegrasp.handle.choose import choose_handle
    from handlegrasp.handle.nohandle import no_handle_reason
    from handlegrasp.handle.pieces import handle_pieces
    from handlegrasp.handle.standout import part_shapes

    if handle_method not in HANDLE_METHODS:
        raise InputError(f"unknown handle_method {handle_method!r}; valid: "
                         f"{choices(HANDLE_METHODS)}")
    clock = clock or Clock()
    parts = take_apart(mesh_or_path, seed, segment=segment, fit_points=fit_points, load=load,
                       clock=clock, fit_config=fit_config, partial=partial,
                       fingertip_radius=fingertip_radius, camera=camera, support=support)
    mesh, frame, size, unit = parts.mesh, parts.frame, parts.size, parts.unit
    part_faces, areas, fitted = parts.part_faces, parts.areas, parts.fitted
    if not parts.usable:  # the whole object is one part: there is nothing to choose between
        return Analysis(mesh, frame, size, unit, part_faces, areas, fitted,
                        np.full((1, 8), np.nan), np.full(1, np.nan), [0], 0, parts.fit_errors,
                        parts.body, handle_method, shells=parts.shells)
    with clock.stage("handle"):
        codes = parts.codes()
        big = parts.candidates()
        shapes = (part_shapes(unit, part_faces, partial) if handle_method == "geometric"
                  else None)
        choice, big_scores = choose_handle(
            codes[big], weights=weights, geometry=handle_method != "paper",
            shapes=None if shapes is None else shapes.subset(big))
        scores = np.full(len(part_faces), np.nan)
        scores[big] = big_scores
        handle, pieces = big[choice], [big[choice]]
        if shapes is not None and shapes.has_body and shapes.stands_out()[handle]:
            pieces = handle_pieces(unit, part_faces, handle, shapes.stands_out())
    return Analysis(mesh, frame, size, unit, part_faces, areas, fitted, codes, scores, big,
                    handle, parts.fit_errors, parts.body, handle_method, shapes,
                    no_handle_reason(unit, part_faces, areas, codes, big, handle, partial,
                                     None if shapes is None or shapes.knobs is None
                                     else bool(shapes.knobs[handle])),
                    pieces, parts.shells)
