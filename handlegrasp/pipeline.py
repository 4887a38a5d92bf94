"""``plan_grasp``: the whole chain from a mesh to force-closure contacts on its handle.

load -> object frame (paper III.A) -> segmentation (III.B) -> one superquadric per part (III.C)
-> 8-number codes (III.D) -> the handle network picks the part people grasp (IV) -> n-finger
force-closure contacts on that part (V).

The first five steps are :func:`handlegrasp.analysis.find_handle`, on a copy of the mesh
normalised to its object frame and a unit size, so pose and scale never reach the segmentation,
the fit, the network or the contact search; the results are mapped back to the input mesh's
coordinates at the end.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from os import PathLike
from typing import Any

import numpy as np

from handlegrasp.analysis import find_handle
from handlegrasp.brace import brace
from handlegrasp.config import OPTIONS, PlanConfig
from handlegrasp.errors import GraspError, InputError, PlanError
from handlegrasp.fingertip import METRES_HINT_EXTENT
from handlegrasp.gravity import unit_gravity
from handlegrasp.mesh import MeshSource
from handlegrasp.plan import GraspPlan, Part
from handlegrasp.search_regions import search_regions
from handlegrasp.synthesis.config import SynthesisConfig
from handlegrasp.timing import Clock

__all__ = ["plan_grasp", "OPTIONS"]


def _check_args(fingers: int, mu: float, gravity: object, config: PlanConfig | None,
                opts: dict) -> tuple[PlanConfig, np.ndarray | None]:
    if config is None:
        config = PlanConfig.from_options(**opts)
    elif not isinstance(config, PlanConfig):
        raise InputError(f"config must be a handlegrasp.PlanConfig or None, got "
                         f"{type(config).__name__}")
    elif opts:
        raise InputError(f"pass the options {sorted(opts)} in the config or as keywords, not "
                         f"both; valid options are {list(OPTIONS)}")
    if isinstance(fingers, bool) or not isinstance(fingers, (int, np.integer)) or fingers < 4:
        raise InputError(f"fingers must be an integer >= 4, got {fingers!r}")
    if isinstance(mu, bool) or not isinstance(mu, (int, float, np.number)) or not mu > 0 \
            or not np.isfinite(mu):
        raise InputError(f"mu must be a finite number > 0, got {mu!r}")
    return config, None if gravity is None else unit_gravity(gravity)


def plan_grasp(
    mesh_or_path: MeshSource,
    fingers: int = 4,
    mu: float = 0.5,
    seed: int = 0,
    gravity: np.ndarray | Sequence[float] | None = None,
    config: PlanConfig | None = None,
    **opts: Any,
) -> GraspPlan:
    """Plan an n-finger force-closure grasp on the object's handle.

    Parameters
    ----------
    mesh_or_path
        A mesh file path or a ``trimesh.Trimesh`` (validated and repaired by ``load_mesh``), or
        a single view: a :class:`handlegrasp.PointCloud`, an (N, 3) / (N, 6) array, a
        :class:`handlegrasp.depth.DepthView`, or a ``.xyz`` / ``.npy`` / face-less PLY / depth
        ``.npz`` file, planned on the open surface :mod:`handlegrasp.view_surface`
        reconstructs (``Part.faces`` index its faces; a note says so).
    fingers
        Number of contacts, >= 4.
    mu
        Coulomb friction coefficient, > 0.
    seed
        Seed of every random choice: the same seed gives the same plan.
    gravity
        Optional (3,) direction of gravity in the input's coordinates (a view's: the world's,
        where its points, or its depth image's ``camera_to_world``, are); the contacts then also
        resist the object's weight.
    config
        The plan's settings (:class:`handlegrasp.config.PlanConfig`); None: built from
        ``opts``. ``GraspPlan.config`` records it either way.
    **opts
        The fields of :class:`~handlegrasp.config.PlanConfig` as keywords (instead of
        ``config``): ``segment`` (dict of options for :func:`handlegrasp.segment`, e.g. ``method``),
        ``fit_points`` (int), ``budget`` (synthesis attempts), ``edges`` (friction-cone sides),
        ``fingertip_radius`` (in mesh units; contacts leave room for a fingertip sphere this
        big; 0 plans for a point fingertip; absent or None: the harness's rule,
        :func:`handlegrasp.fingertip.fingertip_radius`, on the object's largest extent with
        the mesh taken to be in metres), ``weights`` (path of HandleNet weights), ``load``
        (dict of :func:`handlegrasp.mesh.load_mesh` limits: ``max_faces``, ``max_bytes``),
        ``handle_method``, ``fit_seed``.

    Returns
    -------
    GraspPlan
        Contacts, normals and parts in the input mesh's coordinates. A mesh holding several
        separate bodies (two mugs, a mug and a hammer) is planned on its largest by surface
        area; ``plan.body`` and a note in ``plan.notes`` say so (:mod:`handlegrasp.bodies`).
        When no part is a handle (a ball, a box, an apple), ``plan.handle_found`` is False,
        ``plan.no_handle_reason`` and a note say why, and the grasp is sought anywhere on the
        body first, then part by part (``plan.strategy`` says which rule placed the contacts).

    Raises
    ------
    InputError
        Bad arguments (fingers < 4, mu <= 0, a gravity that is not a finite non-zero 3-vector,
        an unknown option: the message lists the valid ones).
    MeshError
        The mesh cannot be used.
    PlanError
        No part could be fitted, or no part admitted a force-closure grasp; says what was tried.
    """
    from handlegrasp.view_surface import single_view_input

    view = single_view_input(mesh_or_path)  # a point cloud or depth view: plan on its surface
    if view is not None:
        g_world = None if gravity is None else unit_gravity(gravity)
        return view.finish(_plan(view.mesh, fingers, mu, seed, view.local_gravity(g_world),
                                 config, opts, camera=view.camera, support=view.support),
                           g_world)
    return _plan(mesh_or_path, fingers, mu, seed, gravity, config, opts)


def _plan(mesh_or_path: MeshSource, fingers: int, mu: float, seed: int, gravity: object,
          config: PlanConfig | None, opts: dict, camera: np.ndarray | None = None,
          support: np.ndarray | None = None) -> GraspPlan:
    """:func:`plan_grasp` on a mesh; with ``camera`` (3,), the mesh is one view's open surface
    seen from there, and contacts may also go on its parts' fitted unseen side
    (:mod:`handlegrasp.view_completion`); the parts' fits keep out of the space the view saw
    empty and from under the ``support`` plane (4,) where it is given."""
    from handlegrasp import forceclosure as fc

    config, g_world = _check_args(fingers, mu, gravity, config, opts)
    edges = config.edges
    rng = np.random.default_rng(seed)
    clock = Clock()
    total_start = time.perf_counter()
    from handlegrasp.superquadric.parts import VIEW_FIT

    found = find_handle(mesh_or_path, config.fit_seed, segment=config.segment,
                        fit_points=config.fit_points, weights=config.weights, load=config.load,
                        clock=clock, handle_method=config.handle_method,
                        partial=camera is not None, camera=camera, support=support,
                        fit_config=VIEW_FIT if camera is not None else None,
                        fingertip_radius=("rule" if config.fingertip_radius is None
                                          else config.fingertip_radius))
    frame, size, unit, part_faces = found.frame, found.size, found.unit, found.part_faces
    handle, scores = found.handle, found.scores
    face_index = np.asarray(found.mesh.metadata.get("face_index", np.arange(len(unit.faces))))

    g_local = None if g_world is None else frame.directions_to_local(g_world[None])[0]
    notes: list[str] = [] if found.body is None or found.body.note is None else [found.body.note]
    if found.shells is not None:
        notes.append(found.shells.note)
    if len(part_faces) > 1:  # a part without a superquadric can never be chosen: say so
        notes += [f"part {i} ({len(part_faces[i])} faces) has no superquadric, so it could not "
                  f"be chosen as the handle: {why}"
                  for i, why in enumerate(found.fit_errors or []) if why]
    # a view's extent is measured in its object frame, so its plan does not depend on the pose
    # (a mesh's, on its bounding box as loaded: the harness's rule, kept as it was)
    extent = (float(np.max(found.mesh.extents)) if camera is None
              else float(np.ptp(unit.vertices, axis=0).max()) * size)
    radius, radius_source = _fingertip(config.fingertip_radius, extent, notes)
    # the shake's spin is per metre: a mesh whose extent says it is in other units asks none
    in_metres = extent <= METRES_HINT_EXTENT
    order = found.part_order()
    search = base = search_regions(found, radius / size)
    surface, completion, searches = unit, None, [search]
    if camera is not None:  # one view: each part's fitted unseen side joins its observed faces
        from handlegrasp.view_completion import complete_view

        def completed(slabs: bool) -> Any:
            with clock.stage("complete"):
                return complete_view(unit, part_faces, found.fitted,
                                     frame.to_local(np.asarray(camera)[None])[0] / size,
                                     radius / size if radius > 0 else None, slabs=slabs)

        completion = completed(False)
        surface = completion.mesh
        search = base.completed(completion, len(part_faces))
        searches = [search, None]  # None: then again with slabs
    pieces, loop, body = found.pieces, search.loop, search.body
    tried: list[str] = []
    grasp, grasp_part = None, handle
    whole_fit = False  # a view's grasp on one superquadric fitted to all of it

    def synth(mesh: Any, faces: np.ndarray, **constraint: Any) -> Any:
        constraint.setdefault("config", config.synthesis)  # the brace passes its own
        if not in_metres:
            constraint["config"] = replace(constraint["config"] or SynthesisConfig(), spin=0.0)
        if completion is not None and mesh is completion.mesh:  # a view: its guessed faces
            constraint["guessed"] = np.flatnonzero(~completion.observed)
        return fc.synthesize(mesh, faces, int(fingers), float(mu), rng, gravity=g_local,
                             center=np.zeros(3), edges=edges,
                             fingertip_radius=radius / size if radius > 0 else None,
                             length=size,  # the mesh in metres, as the fingertip rule takes it
                             **({} if config.budget is None else {"budget": config.budget}),
                             **constraint)

    with clock.stage("grasp"):
        for regions in searches:
            if grasp is not None:
                break
            if regions is None:  # one view, nothing closed: thin parts' backs as slabs
                slabbed = completed(True)
                if not slabbed.slabs:
                    break
                completion, surface = slabbed, slabbed.mesh
                regions = base.completed(slabbed, len(part_faces))
            for part, faces, where in ((r.part, r.faces, r.where) for r in regions.regions):
                try:
                    grasp, grasp_part = synth(surface, faces), part
                    if len(pieces) > 1 and len(np.setdiff1d(grasp.faces, part_faces[handle])):
                        notes.append(f"the handle (part {handle}) was cut into pieces that "
                                     f"stand out of the body together (parts {pieces}); the "
                                     "contacts are on their free stretch")
                    break
                except GraspError as exc:
                    if completion is not None:
                        where += f", {int((~completion.observed[faces]).sum())} of them fitted"
                        where += ", thin parts as slabs" if completion.slabs else ""
                    tried.append(f"part {part} ({len(faces)} faces{where}): {exc}")
        if grasp is None and completion is not None:  # one view: the whole of it, fitted once
            from handlegrasp.view_completion import whole_view

            whole = whole_view(unit, part_faces, found.fitted, completion, config.fit_seed,
                               config.fit_points)
            if whole is not None:
                completion, whole_part, faces = whole
                try:
                    grasp, grasp_part = synth(completion.mesh, faces), whole_part
                    whole_fit = True
                    notes.append(f"single view: no grasp closed on any part with its own fit; "
                                 f"the grasp is on the whole view and one superquadric fitted "
                                 f"to all of it (recorded as part {grasp_part}, the largest)")
                except GraspError as exc:
                    tried.append(f"the whole view ({len(faces)} faces, one superquadric fitted "
                                 f"to all of it): {exc}")
        braced = False
        if (grasp is not None and grasp_part == handle and not body and not whole_fit
                and len(part_faces) > 1 and grasp.gravity):
            grasp, braced, note = brace(grasp, synth, unit, part_faces, pieces, completion,
                                        int(fingers), config.synthesis)
            notes += [note] if note else []
    if grasp is None:
        raise PlanError(f"no {fingers}-finger force-closure grasp (mu {mu}) on any of the "
                        f"{len(order)} candidate parts; tried " + "; ".join(tried))
    if grasp_part != handle:
        notes.append(f"no grasp closed on the handle (part {handle}); used part {grasp_part}: "
                     + "; ".join(t for t in tried if t.startswith(f"part {handle} ")))
    if found.no_handle is not None:
        seen = np.asarray(grasp.faces)[np.asarray(grasp.faces) < len(unit.faces)]
        anywhere = body and len(np.setdiff1d(seen, part_faces[grasp_part]))
        notes.append(f"no handle: {found.no_handle}; the grasp is on the body, "
                     + ("anywhere on it" if anywhere else f"part {grasp_part}"))
    strategy = ("body" if found.no_handle is not None else "other-part" if grasp_part != handle
                else "braced" if braced else "loop" if loop else "bar")
    observed = None
    if completion is not None:
        if completion.slabs:
            notes.append(f"single view: no grasp closed on the parts' fitted unseen sides; the "
                         f"thin parts {list(completion.slabs)} (fitted by sheets on their seen "
                         "side) got the back of a slab instead (handlegrasp.view_slab)")
        observed = completion.observed[np.asarray(grasp.faces)]
        notes.append(f"single view: {int(observed.sum())} of {len(observed)} contacts on the "
                     f"observed surface, {int((~observed).sum())} on the fitted superquadric's "
                     f"unseen side ({len(completion.fitted_faces(grasp_part))} fitted faces on "
                     f"part {grasp_part})")
    contacts_unit, normals_unit = (np.asarray(v, dtype=float) for v in grasp)
    contacts = frame.to_world(contacts_unit * size)
    normals = frame.directions_to_world(normals_unit)
    with clock.stage("check"):
        force_closure = fc.force_closure_report(contacts, normals, mu, edges)
    parts = [
        Part(faces=np.unique(face_index[faces]),
             superquadric=None if found.fitted[i] is None
             else found.fitted[i].scaled(size).transformed(frame.matrix),
             code=np.nan_to_num(found.codes[i]), area=float(found.areas[i] * size**2),
             score=float(scores[i]),
             fit_error=found.fit_errors[i] if found.fit_errors else None)
        for i, faces in enumerate(part_faces)
    ]
    clock.timings["total"] = time.perf_counter() - total_start
    return GraspPlan(contacts=contacts, normals=normals, handle=handle, parts=parts,
                     timings=clock.timings, force_closure=force_closure, mu=float(mu),
                     fingers=int(fingers), seed=int(seed), grasp_part=grasp_part, notes=notes,
                     frame=frame, fingertip_radius=radius,
                     fingertip_radius_source=radius_source, body=found.body, gravity=g_world,
                     handle_found=found.no_handle is None, no_handle_reason=found.no_handle,
                     strategy=strategy,
                     input_path=str(mesh_or_path) if isinstance(mesh_or_path, str | PathLike)
                     else None, handle_method=found.method, config=config, observed=observed)


def _fingertip(given: float | None, extent: float, notes: list[str]) -> tuple[float, str]:
    """The fingertip radius to plan for (mesh units) and where it came from; ``extent``: the
    object's largest extent (mesh units)."""
    from handlegrasp.fingertip import fingertip_radius

    if given is not None:
        return float(given), "given"
    radius = fingertip_radius(extent)
    if extent > METRES_HINT_EXTENT:
        notes.append(f"the default fingertip radius ({radius:g}) takes the mesh to be in metres, "
                     f"but its largest extent is {extent:g} units; if it is in other units, pass "
                     "fingertip_radius in them (e.g. 9 for a 9 mm fingertip on a mesh in mm)")
    return radius, "default rule"
