"""``plan_grasp``: the whole chain from a mesh to force-closure contacts on its handle.

load -> object frame (paper III.A) -> segmentation (III.B) -> one superquadric per part (III.C)
-> 8-number codes (III.D) -> the handle network picks the part people grasp (IV) -> n-finger
force-closure contacts on that part (V). Everything is computed in the object frame, which makes
the plan independent of where the object is and how it is turned, and mapped back to the input
mesh's coordinates at the end.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import trimesh

from handlegrasp.errors import FitError, GraspError, InputError, PlanError
from handlegrasp.frame import ObjectFrame
from handlegrasp.mesh import MeshSource, load_mesh
from handlegrasp.plan import GraspPlan, Part

__all__ = ["plan_grasp", "sample_faces", "FIT_POINTS"]

# Points sampled on each part's surface for the superquadric fit.
FIT_POINTS = 1500
# Parts below this fraction of the object's area are too small to hold a grasp on their own.
MIN_GRASP_AREA_FRACTION = 0.02


def sample_faces(mesh: trimesh.Trimesh, faces: np.ndarray, n: int,
                 rng: np.random.Generator) -> np.ndarray:
    """Area-weighted uniform samples on the given faces: (n, 3) float."""
    tri = np.asarray(mesh.triangles)[faces]
    area = np.asarray(mesh.area_faces)[faces]
    pick = rng.choice(len(faces), size=n, p=area / area.sum())
    u, v = rng.random((2, n))
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    t = tri[pick]
    return t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])


class _Clock:
    def __init__(self) -> None:
        self.timings: dict[str, float] = {}

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            self.timings[name] = self.timings.get(name, 0.0) + time.perf_counter() - start


def plan_grasp(
    mesh_or_path: MeshSource,
    fingers: int = 4,
    mu: float = 0.5,
    seed: int = 0,
    gravity: np.ndarray | None = None,
    **opts: Any,
) -> GraspPlan:
    """Plan an n-finger force-closure grasp on the object's handle.

    Parameters
    ----------
    mesh_or_path
        A mesh file path or a ``trimesh.Trimesh`` (validated and repaired by ``load_mesh``).
    fingers
        Number of contacts, >= 4.
    mu
        Coulomb friction coefficient, > 0.
    seed
        Seed of every random choice: the same seed gives the same plan.
    gravity
        Optional (3,) direction of gravity in the mesh's coordinates; the contacts then also
        resist the object's weight with the least contact force.
    **opts
        ``segment`` (dict of options for :func:`handlegrasp.segment`, e.g. ``method``),
        ``fit_points`` (int), ``budget`` (synthesis attempts), ``edges`` (friction-cone sides),
        ``fingertip_radius`` (in mesh units), ``weights`` (path of HandleNet weights).

    Returns
    -------
    GraspPlan

    Raises
    ------
    InputError
        Bad arguments (fingers < 4, mu <= 0, a gravity that is not a finite non-zero 3-vector).
    MeshError
        The mesh cannot be used.
    PlanError
        No part of the object admitted a force-closure grasp; says what was tried.
    """
    from handlegrasp import forceclosure as fc
    from handlegrasp.coding import part_codes
    from handlegrasp.handle import choose_handle
    from handlegrasp.segmentation import segment
    from handlegrasp.superquadric import fit

    known = {"segment", "fit_points", "budget", "edges", "fingertip_radius", "weights"}
    unknown = sorted(set(opts) - known)
    if unknown:
        raise InputError(f"unknown option(s) {unknown}; valid options are {sorted(known)}")
    if int(fingers) != fingers or fingers < 4:
        raise InputError(f"fingers must be an integer >= 4, got {fingers!r}")
    if not np.isfinite(mu) or mu <= 0:
        raise InputError(f"mu must be a positive number, got {mu!r}")
    g_world = None
    if gravity is not None:
        g_world = np.asarray(gravity, dtype=float)
        if g_world.shape != (3,) or not np.isfinite(g_world).all() or np.linalg.norm(g_world) == 0:
            raise InputError(f"gravity must be a finite non-zero (3,) direction, got {gravity!r}")
        g_world = g_world / np.linalg.norm(g_world)

    rng = np.random.default_rng(seed)
    clock = _Clock()
    total_start = time.perf_counter()
    with clock.stage("load"):
        mesh = load_mesh(mesh_or_path)
        face_index = np.asarray(mesh.metadata.get("face_index", np.arange(len(mesh.faces))))
    with clock.stage("frame"):
        frame = ObjectFrame.from_mesh(mesh)
        local = trimesh.Trimesh(frame.to_local(mesh.vertices), mesh.faces, process=False)
    with clock.stage("segment"):
        labels = np.asarray(segment(local, **dict(opts.get("segment", {}))))
    n_parts = int(labels.max()) + 1
    part_faces = [np.flatnonzero(labels == i) for i in range(n_parts)]
    areas = np.array([float(np.asarray(local.area_faces)[f].sum()) for f in part_faces])

    with clock.stage("fit"):
        fitted = []
        for faces in part_faces:
            points = sample_faces(local, faces, int(opts.get("fit_points", FIT_POINTS)), rng)
            try:
                fitted.append(fit(points, rng=rng))
            except FitError:
                fitted.append(None)
    usable = [i for i, s in enumerate(fitted) if s is not None]
    if not usable:
        raise PlanError("no part could be fitted with a superquadric (all parts degenerate)")
    with clock.stage("handle"):
        codes_usable = part_codes([fitted[i] for i in usable])
        choice, scores_usable = choose_handle(codes_usable, weights=opts.get("weights"))
        handle = usable[int(choice)]
        scores = np.full(n_parts, -np.inf)
        scores[usable] = scores_usable
        codes = np.zeros((n_parts, 8))
        codes[usable] = codes_usable

    g_local = None if g_world is None else frame.directions_to_local(g_world[None])[0]
    order = [handle] + [int(i) for i in np.argsort(-scores) if int(i) != handle
                        and np.isfinite(scores[i]) and areas[i] >= MIN_GRASP_AREA_FRACTION * areas.sum()]
    tried: list[str] = []
    notes: list[str] = []
    grasp = None
    grasp_part = handle
    edges = int(opts.get("edges", 8))
    with clock.stage("grasp"):
        for part in order:
            try:
                grasp = fc.synthesize(
                    local, part_faces[part], fingers, mu, rng, gravity=g_local,
                    center=np.zeros(3), edges=edges,
                    fingertip_radius=opts.get("fingertip_radius"),
                    **({"budget": opts["budget"]} if "budget" in opts else {}),
                )
                grasp_part = part
                break
            except GraspError as exc:
                tried.append(f"part {part} ({len(part_faces[part])} faces): {exc}")
    if grasp is None:
        raise PlanError("no force-closure grasp on any part; tried " + "; ".join(tried))
    if grasp_part != handle:
        notes.append(f"no grasp closed on the handle (part {handle}); used part {grasp_part}: "
                     + "; ".join(tried))
    contacts_local, normals_local = np.asarray(grasp[0]), np.asarray(grasp[1])
    contacts = frame.to_world(contacts_local)
    normals = frame.directions_to_world(normals_local)
    force_closure = {
        "sufficient": bool(fc.is_force_closure(contacts, normals, mu, edges=edges, method="sufficient")),
        "hull": bool(fc.is_force_closure(contacts, normals, mu, edges=edges, method="hull")),
        "epsilon": float(fc.epsilon_quality(contacts, normals, mu, edges=edges)),
    }
    parts = [
        Part(faces=face_index[part_faces[i]],
             superquadric=None if fitted[i] is None else fitted[i].transformed(frame.rotation, frame.origin),
             code=codes[i], area=float(areas[i]), score=float(scores[i]) if np.isfinite(scores[i]) else float("nan"))
        for i in range(n_parts)
    ]
    clock.timings["total"] = time.perf_counter() - total_start
    return GraspPlan(contacts=contacts, normals=normals, handle=handle, parts=parts,
                     timings=clock.timings, force_closure=force_closure, mu=float(mu),
                     fingers=int(fingers), seed=int(seed), grasp_part=grasp_part, notes=notes,
                     frame=frame)
