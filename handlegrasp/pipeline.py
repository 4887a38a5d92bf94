"""``plan_grasp``: the whole chain from a mesh to force-closure contacts on its handle.

load -> object frame (paper III.A) -> segmentation (III.B) -> one superquadric per part (III.C)
-> 8-number codes (III.D) -> the handle network picks the part people grasp (IV) -> n-finger
force-closure contacts on that part (V).

Everything between loading and the answer runs on a *normalised* copy of the mesh: in the
object frame (centroid at the origin, principal axes along x, y, z) and scaled to a unit
bounding-box diagonal. Where the object lies, how it is turned and how large it is therefore
never reach the segmentation, the fit or the network, and the same seed draws the same samples
whatever the pose; the results are mapped back to the input mesh's coordinates at the end.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
import trimesh

from handlegrasp.errors import FitError, GraspError, InputError, PlanError
from handlegrasp.frame import ObjectFrame
from handlegrasp.mesh import MeshSource, load_mesh
from handlegrasp.plan import GraspPlan, Part

__all__ = ["plan_grasp", "normalised", "sample_faces", "fit_parts", "OPTIONS", "FIT_POINTS",
           "MIN_CHOICE_AREA"]

FIT_POINTS = 1500  # points sampled on each part's surface for the superquadric fit
MIN_CHOICE_AREA = 0.02  # parts under this share of the surface area are never the handle
OPTIONS = ("segment", "fit_points", "budget", "edges", "fingertip_radius", "weights")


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
    """One superquadric per part, fitted to points sampled on its faces; None where it failed.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    part_faces : sequence of (m_i,) int
        Face indices of each part.
    rng : np.random.Generator
        Draws the samples and the fit's subsamples, in part order.
    n_points : int
    """
    from handlegrasp.superquadric import fit

    triangles = np.asarray(mesh.triangles)
    fitted = []
    for faces in part_faces:
        try:
            points = sample_faces(triangles[faces], n_points, rng)
            fitted.append(fit(points, rng=rng))
        except FitError:
            fitted.append(None)
    return fitted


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


def _check_args(fingers: int, mu: float, gravity: object, opts: dict) -> np.ndarray | None:
    unknown = sorted(set(opts) - set(OPTIONS))
    if unknown:
        raise InputError(f"unknown option(s) {unknown}; valid options are {list(OPTIONS)}")
    if isinstance(fingers, bool) or not isinstance(fingers, (int, np.integer)) or fingers < 4:
        raise InputError(f"fingers must be an integer >= 4, got {fingers!r}")
    if isinstance(mu, bool) or not isinstance(mu, (int, float, np.number)) or not mu > 0 \
            or not np.isfinite(mu):
        raise InputError(f"mu must be a finite number > 0, got {mu!r}")
    if gravity is None:
        return None
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,) or not np.isfinite(g).all() or not np.linalg.norm(g) > 0:
        raise InputError(f"gravity must be a finite non-zero (3,) direction, got {gravity!r}")
    return g / np.linalg.norm(g)


def plan_grasp(
    mesh_or_path: MeshSource,
    fingers: int = 4,
    mu: float = 0.5,
    seed: int = 0,
    gravity: np.ndarray | Sequence[float] | None = None,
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
        resist the object's weight.
    **opts
        ``segment`` (dict of options for :func:`handlegrasp.segment`, e.g. ``method``),
        ``fit_points`` (int), ``budget`` (synthesis attempts), ``edges`` (friction-cone sides),
        ``fingertip_radius`` (in mesh units), ``weights`` (path of HandleNet weights).

    Returns
    -------
    GraspPlan
        Contacts, normals and parts in the input mesh's coordinates.

    Raises
    ------
    InputError
        Bad arguments (fingers < 4, mu <= 0, a gravity that is not a finite non-zero 3-vector).
    MeshError
        The mesh cannot be used.
    PlanError
        No part could be fitted, or no part admitted a force-closure grasp; says what was tried.
    """
    from handlegrasp import forceclosure as fc
    from handlegrasp.coding import part_codes
    from handlegrasp.handle import choose_handle
    from handlegrasp.segmentation import segment

    g_world = _check_args(fingers, mu, gravity, opts)
    edges = int(opts.get("edges", 8))
    rng = np.random.default_rng(seed)
    clock = _Clock()
    total_start = time.perf_counter()
    with clock.stage("load"):
        mesh = load_mesh(mesh_or_path)
        face_index = np.asarray(mesh.metadata.get("face_index", np.arange(len(mesh.faces))))
    with clock.stage("frame"):
        frame, size, unit = normalised(mesh)
    with clock.stage("segment"):
        raw = np.asarray(segment(unit, **dict(opts.get("segment", {}))))
        _, labels = np.unique(raw, return_inverse=True)
        part_faces = [np.flatnonzero(labels == i) for i in range(int(labels.max()) + 1)]
        areas = np.array([float(unit.area_faces[f].sum()) for f in part_faces])
    with clock.stage("fit"):
        fitted = fit_parts(unit, part_faces, rng, int(opts.get("fit_points", FIT_POINTS)))
    usable = [i for i, s in enumerate(fitted) if s is not None]
    if not usable:
        raise PlanError(f"no superquadric could be fitted to any of the {len(part_faces)} parts "
                        "(all degenerate: flat or too few faces)")
    with clock.stage("handle"):
        codes = np.full((len(part_faces), 8), np.nan)
        codes[usable] = part_codes([fitted[i] for i in usable])
        big = [i for i in usable if areas[i] >= MIN_CHOICE_AREA * areas.sum()] or usable
        choice, big_scores = choose_handle(codes[big], weights=opts.get("weights"))
        handle = big[choice]
        scores = np.full(len(part_faces), np.nan)
        scores[big] = big_scores

    g_local = None if g_world is None else frame.directions_to_local(g_world[None])[0]
    radius = opts.get("fingertip_radius")
    order = [handle] + [i for i in np.argsort(-np.nan_to_num(scores, nan=-1.0)).tolist()
                        if i != handle and i in big]
    tried: list[str] = []
    grasp, grasp_part = None, handle
    with clock.stage("grasp"):
        for part in order:
            try:
                grasp = fc.synthesize(
                    unit, part_faces[part], int(fingers), float(mu), rng, gravity=g_local,
                    center=np.zeros(3), edges=edges,
                    fingertip_radius=None if radius is None else float(radius) / size,
                    **({"budget": opts["budget"]} if "budget" in opts else {}),
                )
                grasp_part = part
                break
            except GraspError as exc:
                tried.append(f"part {part} ({len(part_faces[part])} faces): {exc}")
    if grasp is None:
        raise PlanError(f"no {fingers}-finger force-closure grasp (mu {mu}) on any of the "
                        f"{len(order)} candidate parts; tried " + "; ".join(tried))
    notes = [] if grasp_part == handle else [
        f"no grasp closed on the handle (part {handle}); used part {grasp_part}: " + tried[0]]
    contacts_unit, normals_unit = (np.asarray(v, dtype=float) for v in grasp)
    contacts = frame.to_world(contacts_unit * size)
    normals = frame.directions_to_world(normals_unit)
    with clock.stage("check"):
        force_closure = {
            "sufficient": bool(fc.is_force_closure(contacts, normals, mu, edges=edges,
                                                   method="sufficient")),
            "hull": bool(fc.is_force_closure(contacts, normals, mu, edges=edges, method="hull")),
            "epsilon": float(fc.epsilon_quality(contacts, normals, mu, edges=edges)),
        }
    parts = [
        Part(faces=face_index[faces],
             superquadric=None if fitted[i] is None
             else fitted[i].scaled(size).transformed(frame.matrix),
             code=np.nan_to_num(codes[i]), area=float(areas[i] * size**2), score=float(scores[i]))
        for i, faces in enumerate(part_faces)
    ]
    clock.timings["total"] = time.perf_counter() - total_start
    return GraspPlan(contacts=contacts, normals=normals, handle=handle, parts=parts,
                     timings=clock.timings, force_closure=force_closure, mu=float(mu),
                     fingers=int(fingers), seed=int(seed), grasp_part=grasp_part, notes=notes,
                     frame=frame)
