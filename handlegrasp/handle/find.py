"""Finding the handle of a mesh: load, object frame, segmentation, one superquadric per part,
part codes, the tournament (paper III-IV). :func:`handlegrasp.plan_grasp` then puts fingers on
the handle; training on fitted parts (:mod:`handlegrasp.handle.data`) uses the same fitting.

Everything after loading runs on a *normalised* copy of the mesh: in the object frame
(centroid at the origin, principal axes along x, y, z) and scaled to a unit bounding-box
diagonal. Where the object lies, how it is turned and how large it is therefore never reach the
segmentation, the fit or the network, and the same seed draws the same samples whatever the
pose.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import trimesh

from handlegrasp.errors import FitError, InputError, PlanError, choices
from handlegrasp.frame import ObjectFrame
from handlegrasp.mesh import MeshSource, load_mesh
from handlegrasp.methods import HANDLE_METHODS

__all__ = ["Analysis", "find_handle", "normalised", "sample_faces", "fit_parts",
           "fit_parts_explained", "Clock", "FIT_POINTS", "FIT_SEED", "MIN_CHOICE_AREA"]

FIT_POINTS = 1500  # points sampled on each part's surface for the superquadric fit
# plan_grasp seeds the analysis with this, not with the plan's seed: which part is the handle
# is a property of the object, and must not change with the seed of the contact search.
FIT_SEED = 0
MIN_CHOICE_AREA = 0.02  # parts under this share of the surface area are never the handle
# A fit whose surface spans more than this many times its points' bounding box is no model of
# them (an open shell, one wall of a scan, fitted by a huge superquadric): it is dropped, so
# its sizes neither enter the choice nor rescale every other part's code.
MAX_MODEL_SPAN = 2.0
_SPAN_SAMPLES = 256


def sample_faces(triangles: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """Points spread uniformly by area over triangles.

    Parameters
    ----------
    triangles : (m, 3, 3) float
    n : int
    rng : np.random.Generator

    Returns
    -------
    (n, 3) float
    """
    tri = np.asarray(triangles, dtype=float)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    if not area.sum() > 0:
        raise FitError(f"the {len(tri)} faces of the part have no area to sample points on")
    pick = rng.choice(len(tri), size=n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    return a[pick] + u[:, None] * (b[pick] - a[pick]) + v[:, None] * (c[pick] - a[pick])


def fit_parts(mesh: trimesh.Trimesh, part_faces: Sequence[np.ndarray], rng: np.random.Generator,
              n_points: int = FIT_POINTS) -> list[Any]:
    """One superquadric per part, fitted to points sampled on its faces.

    None where the fit failed or is implausible: its surface spans more than
    :data:`MAX_MODEL_SPAN` times the bounding-box diagonal of the part's points.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    part_faces : sequence of (m_i,) int
        Face indices of each part.
    rng : np.random.Generator
        Draws the samples and the fit's subsamples, in part order.
    n_points : int
    """
    return [sq for sq, _ in fit_parts_explained(mesh, part_faces, rng, n_points)]


def fit_parts_explained(mesh: trimesh.Trimesh, part_faces: Sequence[np.ndarray],
                        rng: np.random.Generator,
                        n_points: int = FIT_POINTS) -> list[tuple[Any, str | None]]:
    """:func:`fit_parts` with the reason for each missing superquadric.

    Returns
    -------
    list of (Superquadric or None, str or None)
        Per part, the model and None, or None and why there is no model (the fit's error, or
        the span test that rejected it). Same draws from ``rng`` as :func:`fit_parts`.
    """
    from handlegrasp.superquadric import fit

    triangles = np.asarray(mesh.triangles)
    fitted: list[tuple[Any, str | None]] = []
    for faces in part_faces:
        try:
            points = sample_faces(triangles[faces], n_points, rng)
            sq = fit(points, rng=rng)
        except FitError as exc:
            fitted.append((None, f"the fit failed: {exc}"))
            continue
        model_span = _span(sq.sample_surface(_SPAN_SAMPLES, np.random.default_rng(0)))
        if model_span <= MAX_MODEL_SPAN * _span(points):
            fitted.append((sq, None))
        else:
            ratio = model_span / max(_span(points), np.finfo(float).tiny)
            fitted.append((None, f"the fitted surface spans {ratio:.3g} times its part's points, "
                                 f"more than {MAX_MODEL_SPAN:g}: no model of them (a flat or "
                                 "open part)"))
    return fitted


def _span(points: np.ndarray) -> float:
    return float(np.linalg.norm(np.ptp(points, axis=0)))


def normalised(mesh: trimesh.Trimesh) -> tuple[ObjectFrame, float, trimesh.Trimesh]:
    """The mesh in its object frame, scaled to a unit bounding-box diagonal.

    Returns
    -------
    frame : ObjectFrame
    size : float
        The bounding-box diagonal in the frame, in the mesh's units.
    unit : trimesh.Trimesh
        Same faces; vertices ``frame.to_local(v) / size``.
    """
    frame = ObjectFrame.from_mesh(mesh)
    local = frame.to_local(mesh.vertices)
    size = float(np.linalg.norm(np.ptp(local, axis=0)))
    return frame, size, trimesh.Trimesh(local / size, mesh.faces, process=False)


class Clock:
    """Seconds spent per named stage (stages may repeat and add up)."""

    def __init__(self) -> None:
        self.timings: dict[str, float] = {}

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            self.timings[name] = self.timings.get(name, 0.0) + time.perf_counter() - start


@dataclass(frozen=True)
class Analysis:
    """The object taken apart: everything :func:`plan_grasp` knows before placing fingers.

    All geometry is in the normalised frame (see :func:`normalised`).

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
    method: str = "geometric"
    shapes: Any = None
    no_handle: str | None = None


def find_handle(mesh_or_path: MeshSource, seed: int | np.random.Generator = 0, *,
            segment: dict | None = None, fit_points: int = FIT_POINTS,
            weights: Any = None, load: dict | None = None,
            clock: Clock | None = None, handle_method: str = "geometric") -> Analysis:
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
    handle_method
        Which rules choose the handle: a key of
        :data:`handlegrasp.methods.HANDLE_METHODS` (``"paper"``: the network alone).

    Raises
    ------
    MeshError
        The mesh cannot be used.
    InputError
        An unknown ``handle_method``.
    PlanError
        No part of several could be fitted (a single part is the handle, fitted or not).
    """
    from handlegrasp.bodies import choose_body
    from handlegrasp.coding import part_codes
    from handlegrasp.handle.choose import choose_handle
    from handlegrasp.handle.nohandle import no_handle_reason
    from handlegrasp.handle.standout import part_shapes
    from handlegrasp.segmentation import segment as segment_mesh

    if handle_method not in HANDLE_METHODS:
        raise InputError(f"unknown handle_method {handle_method!r}; valid: "
                         f"{choices(HANDLE_METHODS)}")

    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    clock = clock or Clock()
    with clock.stage("load"):
        mesh, body = choose_body(load_mesh(mesh_or_path, **dict(load or {})))
    with clock.stage("frame"):
        frame, size, unit = normalised(mesh)
    with clock.stage("segment"):
        raw = np.asarray(segment_mesh(unit, **dict(segment or {})))
        _, labels = np.unique(raw, return_inverse=True)
        part_faces = [np.flatnonzero(labels == i) for i in range(int(labels.max()) + 1)]
        areas = np.array([float(unit.area_faces[f].sum()) for f in part_faces])
    with clock.stage("fit"):
        explained = fit_parts_explained(unit, part_faces, rng, int(fit_points))
        fitted = [sq for sq, _ in explained]
        fit_errors = [why for _, why in explained]
    usable = [i for i, s in enumerate(fitted) if s is not None]
    if not usable and len(part_faces) > 1:
        raise PlanError(f"no superquadric could be fitted to any of the {len(part_faces)} parts "
                        f"(each fit failed or spanned more than {MAX_MODEL_SPAN} times its part's "
                        f"points: flat or too few faces); part 0: {fit_errors[0]}")
    if not usable:  # the whole object is one part: there is nothing to choose between
        return Analysis(mesh, frame, size, unit, part_faces, areas, fitted,
                        np.full((1, 8), np.nan), np.full(1, np.nan), [0], 0, fit_errors, body,
                        handle_method)
    with clock.stage("handle"):
        codes = np.full((len(part_faces), 8), np.nan)
        codes[usable] = part_codes([fitted[i] for i in usable])
        big = [i for i in usable if areas[i] >= MIN_CHOICE_AREA * areas.sum()] or usable
        shapes = part_shapes(unit, part_faces) if handle_method == "geometric" else None
        choice, big_scores = choose_handle(
            codes[big], weights=weights, geometry=handle_method != "paper",
            shapes=None if shapes is None else shapes.subset(big))
        scores = np.full(len(part_faces), np.nan)
        scores[big] = big_scores
    return Analysis(mesh, frame, size, unit, part_faces, areas, fitted, codes, scores, big,
                    big[choice], fit_errors, body, handle_method, shapes,
                    no_handle_reason(unit, part_faces, areas, codes, big, big[choice]))
