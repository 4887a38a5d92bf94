"""The object taken apart: load, object frame, segmentation, one superquadric per part, codes.

The first half of the analysis (paper III), everything before the handle is chosen:
:func:`take_apart` runs the stages and :class:`Parts` holds what they found. It sits below the
network's package: :func:`handlegrasp.analysis.find_handle` adds the choice (IV) on top, and the
network's training data (:mod:`handlegrasp.handle.data`, the ``"segmented"`` codes) takes
synthetic objects apart the same way.

Everything after loading runs on a *normalised* copy of the mesh
(:func:`handlegrasp.frame.normalised`): in the object frame and scaled to a unit bounding-box
diagonal, so the same seed draws the same samples whatever the pose.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh

from handlegrasp.errors import InputError, PlanError
from handlegrasp.fingertip import METRES_HINT_EXTENT, hand_area_scale
from handlegrasp.fingertip import fingertip_radius as default_radius
from handlegrasp.frame import ObjectFrame, normalised
from handlegrasp.mesh import MeshSource, load_mesh
from handlegrasp.superquadric.fit import FitConfig
from handlegrasp.superquadric.parts import FIT_POINTS, MAX_MODEL_SPAN, fit_parts_explained
from handlegrasp.timing import Clock

__all__ = ["Parts", "take_apart", "MIN_CHOICE_AREA"]

MIN_CHOICE_AREA = 0.02  # parts under this share of the surface area are never the handle


@dataclass(frozen=True)
class Parts:
    """What :func:`take_apart` found, all geometry in the normalised frame.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        The loaded (validated, repaired) mesh, input coordinates; only its largest body when it
        holds several (``metadata["face_index"]`` maps its faces to the input's either way).
    body : BodyChoice or None
        Which body of the input ``mesh`` is (:mod:`handlegrasp.bodies`).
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
        Each part's superquadric in the normalised frame (None where there is none).
    fit_errors : list of str or None
        Per part, why it has no superquadric (None where it has one).
    area_scale : float
        The factor on :data:`MIN_CHOICE_AREA` (and on the segmenter's ``min_area``) for the
        hand that grasps the object (:func:`handlegrasp.fingertip.hand_area_scale`; 1: none).
    shells : ShellFusion or None
        The closed shells of the body fused into one surface (:mod:`handlegrasp.shells`);
        None when the body was used as loaded.
    """

    mesh: trimesh.Trimesh
    body: Any
    frame: ObjectFrame
    size: float
    unit: trimesh.Trimesh
    part_faces: list[np.ndarray]
    areas: np.ndarray
    fitted: list[Any]
    fit_errors: list[str | None]
    area_scale: float = 1.0
    shells: Any = None

    @property
    def usable(self) -> list[int]:
        """The parts with a superquadric."""
        return [i for i, s in enumerate(self.fitted) if s is not None]

    def codes(self) -> np.ndarray:
        """(S, 8) float: the parts' codes (paper III.D, scaled over the fitted parts), NaN rows
        for parts without a superquadric."""
        from handlegrasp.coding import part_codes

        usable = self.usable
        codes = np.full((len(self.part_faces), 8), np.nan)
        if usable:
            codes[usable] = part_codes([self.fitted[i] for i in usable])
        return codes

    def candidates(self) -> list[int]:
        """The parts that compete to be the handle: fitted, and at least
        :data:`MIN_CHOICE_AREA` times :attr:`area_scale` of the surface (every fitted part when
        none is that big)."""
        usable = self.usable
        floor = MIN_CHOICE_AREA * self.area_scale * self.areas.sum()
        return [i for i in usable if self.areas[i] >= floor] or usable


def _area_scale(extent: float, fingertip_radius: float | str | None) -> float:
    """:func:`hand_area_scale` for ``take_apart``'s ``fingertip_radius`` (see there)."""
    if fingertip_radius is None or extent <= 0:
        return 1.0
    if isinstance(fingertip_radius, str):
        if fingertip_radius != "rule":
            raise InputError(f"fingertip_radius must be a radius, 'rule' or None, got "
                             f"{fingertip_radius!r}")
        if extent > METRES_HINT_EXTENT:
            return 1.0
        return hand_area_scale(extent, default_radius(extent))
    return hand_area_scale(extent, float(fingertip_radius)) if fingertip_radius > 0 else 1.0


def _scaled_min_area(options: dict, area_scale: float) -> dict:
    """Segmentation ``options`` with the segmenter's ``min_area`` times ``area_scale`` (options
    that set ``min_area`` themselves are kept as they are)."""
    if area_scale >= 1.0 or "min_area" in options:
        return options
    from handlegrasp.segmentation import segmenter

    base = getattr(segmenter(**options), "min_area", None)
    return options if base is None else {**options, "min_area": base * area_scale}


def _view_checks(camera: object, support: object
                 ) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The camera (3,) and the support plane (4,) of a view, checked; a plane needs a camera
    above it (its normal points up, out of the table, towards where the camera looks from)."""
    from handlegrasp.support import check_support, height_above

    plane = check_support(support)
    if camera is None:
        if plane is not None:
            raise InputError("a support plane is used by a single view's fit: give the view's "
                             "camera too")
        return None, None
    eye = np.asarray(camera, dtype=float)
    if eye.shape != (3,) or not np.isfinite(eye).all():
        raise InputError(f"camera must be a finite (3,) position, got {camera!r}")
    if plane is not None and not height_above(plane, eye[None])[0] > 0:
        raise InputError("the camera lies on or under the support plane: its normal (a, b, c) "
                         "must point up, out of the table (flip the plane's sign)")
    return eye, plane


def take_apart(mesh_or_path: MeshSource, seed: int | np.random.Generator = 0, *,
               segment: dict | None = None, fit_points: int = FIT_POINTS,
               load: dict | None = None, clock: Clock | None = None,
               fit_config: FitConfig | None = None, partial: bool = False,
               fingertip_radius: float | str | None = None,
               camera: np.ndarray | None = None, support: np.ndarray | None = None) -> Parts:
    """Load, frame, segment and fit the object (stages ``load``, ``frame``, ``segment``,
    ``fit`` of ``clock``).

    A mesh that holds several separate bodies is taken apart on loading and only its largest
    is analysed (:func:`handlegrasp.bodies.choose_body`; ``Parts.body`` says which). A body of
    closed shells that pass into each other is fused into one surface first
    (:func:`handlegrasp.shells.fuse_shells`; ``Parts.shells`` says so).

    Parameters
    ----------
    mesh_or_path
        A mesh file path or a ``trimesh.Trimesh``.
    seed
        Seed (or generator) of the point samples and fits, drawn in part order.
    segment
        Options for :func:`handlegrasp.segment` (e.g. ``{"method": "coacd"}``).
    fit_points
        Points sampled on each part for its fit.
    load
        Keyword arguments for :func:`handlegrasp.mesh.load_mesh` (``max_faces``,
        ``max_bytes``).
    fit_config
        The parts' fit (None: the default; a single view's: :data:`VIEW_FIT`).
    partial
        The mesh is one view's open surface (its fit and no shell fusion). On any mesh a
        part's model that runs on past its points (the open tube of a bar whose ends are seams
        with other parts; what was seen of a part in a view) is cut back to them before the
        span test (:func:`handlegrasp.superquadric.parts.trim_to_seen`).
    fingertip_radius
        The radius (mesh units) of the fingertips that will grasp the object: parts are kept
        and compete down to :func:`handlegrasp.fingertip.hand_area_scale` times the usual
        area shares (the segmenter's ``min_area`` unless ``segment`` sets it, and
        :data:`MIN_CHOICE_AREA`). ``"rule"``: the default fingertip rule's radius
        (:func:`handlegrasp.fingertip.fingertip_radius`, the mesh taken to be in metres; none
        when its largest extent is over :data:`handlegrasp.fingertip.METRES_HINT_EXTENT`).
        None: the usual shares, scale-free.
    camera, support
        (3,) Where the camera of a ``partial`` mesh stood and (4,) the plane the object rests
        on (or None), in the mesh's coordinates: the parts' fits keep out of the space the
        view saw empty (:mod:`handlegrasp.superquadric.free_space`).

    Raises
    ------
    MeshError
        The mesh cannot be used.
    PlanError
        No part of several could be fitted (a single part is kept, fitted or not).
    """
    from handlegrasp.bodies import choose_body
    from handlegrasp.segmentation import segment as segment_mesh
    from handlegrasp.shells import fuse_shells
    from handlegrasp.support import support_in_frame

    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    clock = clock or Clock()
    eye_world, plane = _view_checks(camera, support)
    with clock.stage("load"):
        loaded = load_mesh(mesh_or_path, **dict(load or {}))
        mesh, body = choose_body(loaded)
        mesh, shells = (mesh, None) if partial else fuse_shells(mesh)
    with clock.stage("frame"):
        frame, size, unit = normalised(mesh)
    area_scale = _area_scale(float(np.max(mesh.extents)), fingertip_radius)
    with clock.stage("segment"):
        raw = np.asarray(segment_mesh(unit, **_scaled_min_area(dict(segment or {}), area_scale)))
        _, labels = np.unique(raw, return_inverse=True)
        part_faces = [np.flatnonzero(labels == i) for i in range(int(labels.max()) + 1)]
        areas = np.array([float(unit.area_faces[f].sum()) for f in part_faces])
    with clock.stage("fit"):
        eye = seen = table = None
        if eye_world is not None:  # a view: the space it saw empty, with every body's points
            eye = frame.to_local(eye_world[None])[0] / size
            seen = frame.to_local(np.asarray(loaded.vertices, dtype=float)) / size
            table = (None if plane is None else
                     support_in_frame(plane, frame.to_local, frame.directions_to_local, size))
        explained = fit_parts_explained(unit, part_faces, rng, int(fit_points), fit_config,
                                        trim=True, camera=eye, support=table, seen=seen)
    parts = Parts(mesh, body, frame, size, unit, part_faces, areas,
                  [sq for sq, _ in explained], [why for _, why in explained], area_scale,
                  shells)
    if not parts.usable and len(part_faces) > 1:
        raise PlanError(f"no superquadric could be fitted to any of the {len(part_faces)} parts "
                        f"(each fit failed or spanned more than {MAX_MODEL_SPAN} times its part's "
                        f"points: flat or too few faces); part 0: {parts.fit_errors[0]}")
    return parts
