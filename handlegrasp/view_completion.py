"""The unseen side of a single view, guessed from the parts' fitted superquadrics.

A depth camera sees one side of an object, so every observed normal faces the camera, and a
pinch across a handle seen from one side needs a finger on the side the camera did not see. The
superquadric fitted to each part of the observed surface is a guess at that side. This module
keeps the pieces of each part's superquadric that the view says nothing against: those the
camera could not have seen, behind the observed surface along the camera's rays, facing away
from the camera or occluded well behind it. A fitted face that would have been seen (its ray
from the camera meets no observed point: it lies in space the camera saw empty) or that lies in
front of or on the observed surface (the observation is there) is dropped.

:func:`complete_view` returns one mesh, the observed faces first (their indices unchanged) and
then the kept fitted faces, with a per-face flag ``observed``; the contact search then runs on
a part's observed faces plus its fitted ones, and its reach checks see the whole completed
surface (a fingertip behind a handle must not go into the body's unseen side).

A ray meets the observed surface where the observed vertex nearest to it in direction lies
within :data:`RAY_WIDTH` times the view's median angular spacing; the observed depth is where
the ray crosses that vertex's tangent plane.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh

from handlegrasp.errors import InputError

__all__ = ["ViewCompletion", "complete_view", "hidden_faces", "whole_view", "SQ_RESOLUTION",
           "RAY_WIDTH", "GRAZING_COS", "BEHIND_MARGIN", "OCCLUDED_MARGIN"]

#: Rings of the superquadric meshes (``Superquadric.to_mesh``): 2 R (R - 1) vertices, 4 R (R - 1)
#: faces per part; 16 keeps a facet under a tenth of the part's size.
SQ_RESOLUTION = 16
#: A ray meets the observed surface where an observed vertex lies within this many median
#: angular spacings of the view's vertices (small holes, dropped pixels, are bridged).
RAY_WIDTH = 2.5
#: A ray within acos of this of the observed tangent plane takes the vertex's own distance.
GRAZING_COS = 0.2
#: A fitted face facing away from the camera must lie this far (fingertip radii, or a share of
#: the object's size without one) behind the observed surface on its ray.
BEHIND_MARGIN = 0.25
#: A fitted face facing the camera is unseen only this far (fingertip radii) behind the
#: observed surface: an occluded front (a handle's end behind the body), not the fit's copy of
#: the observed side a little behind it.
OCCLUDED_MARGIN = 2.0
#: The length the margins are measured in when no fingertip radius is given, as a share of the
#: observed surface's bounding-box diagonal.
DEFAULT_LENGTH = 0.03


@dataclass(frozen=True, eq=False)
class ViewCompletion:
    """The observed surface and the fitted faces of its parts that the camera could not see.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        Observed faces first (indices as in the observed mesh), then the kept fitted faces,
        all wound outward.
    observed : (F,) bool
        Per face of ``mesh``: True for an observed face, False for a fitted one.
    part : (F,) int
        Per face, the part it belongs to (a fitted face: the part whose superquadric it is).
    observed_faces : int
        How many of ``mesh``'s faces are observed (the first ones).
    camera : (3,) float
        The camera's position.
    length : float
        The length the margins were measured in.
    slabs : tuple of int
        The thin parts whose unseen side is the back of a slab (:mod:`handlegrasp.view_slab`),
        not their superquadric's kept faces.
    """

    mesh: trimesh.Trimesh
    observed: np.ndarray
    part: np.ndarray
    observed_faces: int
    camera: np.ndarray
    length: float
    slabs: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        n = len(self.mesh.faces)
        for name in ("observed", "part"):
            if np.shape(getattr(self, name)) != (n,):
                raise InputError(f"ViewCompletion.{name} must be ({n},), one per face, got "
                                 f"{np.shape(getattr(self, name))}")
        if not np.array_equal(self.observed, np.arange(n) < self.observed_faces):
            raise InputError("ViewCompletion: the observed faces must come first")

    def fitted_faces(self, part: int) -> np.ndarray:
        """(k,) int: the kept fitted faces of ``part``'s superquadric (indices into ``mesh``)."""
        return np.flatnonzero(~self.observed & (self.part == part))

    def region(self, part: int, faces: np.ndarray) -> np.ndarray:
        """(m + k,) int: the observed ``faces`` of ``part`` and its fitted faces."""
        return np.concatenate([np.asarray(faces, dtype=np.int64), self.fitted_faces(part)])


def _ray_depths(points: np.ndarray, seen: np.ndarray, seen_normals: np.ndarray,
                camera: np.ndarray) -> np.ndarray:
    """(k,) float: the observed distance from ``camera`` along the ray through each of
    ``points`` (k, 3): where the ray meets the tangent plane of the observed vertex nearest to
    it in direction (``seen`` (V, 3), unit ``seen_normals`` (V, 3)), or that vertex's own
    distance where the ray grazes the plane; inf where no observed vertex lies within
    :data:`RAY_WIDTH` spacings of the ray (the camera saw nothing there)."""
    from handlegrasp.sightlines import SightLines

    lines = SightLines.of(seen, camera)
    rays, dist, tree, spacing = lines.rays, lines.distances, lines.tree, lines.spacing
    p = points - camera
    pd = p / np.maximum(np.linalg.norm(p, axis=1), 1e-300)[:, None]
    near, idx = tree.query(pd, k=1)
    idx = np.minimum(idx, len(seen) - 1)
    n = seen_normals[idx]
    facing = np.einsum("ij,ij->i", pd, n)
    steep = np.abs(facing) < GRAZING_COS
    plane = np.einsum("ij,ij->i", rays[idx], n) / np.where(steep, 1.0, facing)
    depth = np.where(steep, dist[idx], plane)
    return np.where(near <= RAY_WIDTH * spacing, depth, np.inf)


def hidden_faces(candidate: trimesh.Trimesh, seen: np.ndarray, seen_normals: np.ndarray,
                 camera: np.ndarray, behind: float, occluded: float) -> np.ndarray:
    """(F,) bool: the faces of ``candidate`` (a closed mesh, outward faces) the camera at
    ``camera`` (3,) could not have seen, given the observed vertices ``seen`` (V, 3) and their
    unit normals (V, 3).

    A face is hidden when its centre lies on a ray that meets the observed surface and lies
    ``behind`` (facing away from the camera) or ``occluded`` (facing it) further along the ray
    than the observed surface.
    """
    depth = _ray_depths(np.asarray(candidate.triangles_center, dtype=float), seen,
                        seen_normals, camera)
    return _hidden(candidate, depth, camera, behind, occluded)


def _hidden(candidate: trimesh.Trimesh, depth: np.ndarray, camera: np.ndarray, behind: float,
            occluded: float) -> np.ndarray:
    """:func:`hidden_faces` given ``depth`` (F,), the observed distance on each face centre's
    ray (inf: none)."""
    ray = np.asarray(candidate.triangles_center, dtype=float) - camera
    dist = np.linalg.norm(ray, axis=1)
    away = np.einsum("ij,ij->i", np.asarray(candidate.face_normals, dtype=float), ray) > 0
    return np.isfinite(depth) & (dist > depth + np.where(away, behind, occluded))


def complete_view(observed: trimesh.Trimesh, part_faces: Sequence[np.ndarray],
                  fitted: Sequence[Any], camera: np.ndarray,
                  length: float | None = None, slabs: bool = False) -> ViewCompletion:
    """The observed surface with each fitted part's unseen side (see the module docstring).

    Parameters
    ----------
    observed : trimesh.Trimesh
        The view's open surface (faces wound towards the camera).
    part_faces : list of (m_i,) int
        Faces of each part of ``observed``.
    fitted : list of Superquadric or None
        Each part's superquadric in ``observed``'s coordinates (None: the part adds nothing).
    camera : (3,) float
        The camera's position in ``observed``'s coordinates.
    length : float or None
        The length the margins are measured in (the fingertip radius); None:
        :data:`DEFAULT_LENGTH` of ``observed``'s bounding-box diagonal.
    slabs : bool
        Give a thin part (its model a sheet on its observed face, or no model) the back of a
        slab instead (:mod:`handlegrasp.view_slab`); False: only the fits' kept faces.

    Returns
    -------
    ViewCompletion
    """
    if len(part_faces) != len(fitted):
        raise InputError(f"complete_view needs one superquadric (or None) per part: "
                         f"{len(part_faces)} parts, {len(fitted)} fits")
    cam = np.asarray(camera, dtype=float)
    if cam.shape != (3,) or not np.isfinite(cam).all():
        raise InputError(f"camera must be a finite (3,) position, got {camera!r}")
    seen = np.asarray(observed.vertices, dtype=float)
    seen_normals = np.asarray(observed.vertex_normals, dtype=float)
    if length is None or not length > 0:
        length = DEFAULT_LENGTH * float(np.linalg.norm(np.ptp(seen, axis=0)))
    vertices = [seen]
    faces = [np.asarray(observed.faces, dtype=np.int64)]
    owner = [np.full(len(observed.faces), -1, dtype=np.int64)]
    for i, faces_i in enumerate(part_faces):
        owner[0][np.asarray(faces_i, dtype=np.int64)] = i
    offset = len(seen)
    slabbed: list[int] = []
    for i, sq in enumerate(fitted):
        if sq is None and not slabs:
            continue
        part_vertices, part_faces_i, slab = _unseen_side(observed, part_faces[i], sq, seen,
                                                         seen_normals, cam, length, slabs)
        slabbed += [i] if slab else []
        if len(part_faces_i) == 0:
            continue
        vertices.append(part_vertices)
        faces.append(part_faces_i + offset)
        owner.append(np.full(len(part_faces_i), i, dtype=np.int64))
        offset += len(part_vertices)
    mesh = trimesh.Trimesh(np.vstack(vertices), np.vstack(faces), process=False)
    n_seen = len(observed.faces)
    return ViewCompletion(mesh, np.arange(len(mesh.faces)) < n_seen, np.concatenate(owner),
                          n_seen, cam, float(length), tuple(slabbed))


def _unseen_side(observed: trimesh.Trimesh, faces: np.ndarray, sq: Any, seen: np.ndarray,
                 seen_normals: np.ndarray, camera: np.ndarray, length: float,
                 slabs: bool) -> tuple[np.ndarray, np.ndarray, bool]:
    """One part's guessed unseen side: the kept faces of its superquadric ``sq``, or, with
    ``slabs``, for a thin part (``sq`` a sheet on its observed side, or None: no model,
    :mod:`handlegrasp.view_slab`) its observed ``faces`` pushed
    :data:`~handlegrasp.view_slab.THIN_BACK` margins back. Returns vertices (k, 3), faces
    (f, 3) indexing them, and whether they are a slab's back."""
    from handlegrasp.view_slab import THIN_BACK, back_gap, slab_back

    thickness = THIN_BACK * length
    if sq is None:  # with slabs: a part too flat for a model of its own is thin
        return (*slab_back(observed, faces, camera, thickness), len(faces) > 0)
    candidate = sq.to_mesh(SQ_RESOLUTION)
    depth = _ray_depths(np.asarray(candidate.triangles_center, dtype=float), seen,
                        seen_normals, camera)
    if slabs and len(faces) and not back_gap(candidate, depth, camera) >= thickness:
        return (*slab_back(observed, faces, camera, thickness), True)
    keep = _hidden(candidate, depth, camera, BEHIND_MARGIN * length, OCCLUDED_MARGIN * length)
    return (np.asarray(candidate.vertices, dtype=float),
            np.asarray(candidate.faces, dtype=np.int64)[keep], False)


def whole_view(observed: trimesh.Trimesh, part_faces: Sequence[np.ndarray],
               fitted: Sequence[Any], completion: ViewCompletion, seed: int,
               points: int) -> tuple[ViewCompletion, int, np.ndarray] | None:
    """The last resort of a view's plan: one superquadric fitted to the whole observed surface
    (a box seen from a corner whose flat sides have no fit of their own), its unseen side
    added to ``completion``'s surface.

    Returns
    -------
    (completion, part, faces) or None
        The :class:`ViewCompletion` with the whole fit's kept faces too (owned by ``part``, the
        largest part), that part, and the faces to grasp: every observed face and the whole
        fit's kept faces. None when the fit fails or keeps nothing.
    """
    from handlegrasp.errors import FitError
    from handlegrasp.superquadric import fit
    from handlegrasp.superquadric.parts import VIEW_FIT, sample_part

    rng = np.random.default_rng(seed)
    try:
        sq = fit(sample_part(np.asarray(observed.triangles), points, rng), rng=rng,
                 config=VIEW_FIT)
    except FitError:
        return None
    areas = [float(np.asarray(observed.area_faces)[f].sum()) for f in part_faces]
    largest = int(np.argmax(areas))
    cam = np.asarray(completion.camera, dtype=float)
    whole_parts = list(part_faces) + [np.zeros(0, dtype=np.int64)]
    done = complete_view(observed, whole_parts, [*fitted, sq], cam, completion.length,
                         slabs=bool(completion.slabs))
    extra = done.fitted_faces(len(part_faces))
    if len(extra) == 0:
        return None
    part = done.part.copy()
    part[extra] = largest
    done = ViewCompletion(done.mesh, done.observed, part, done.observed_faces, cam,
                          completion.length, done.slabs)
    return done, largest, np.concatenate([np.arange(done.observed_faces), extra])
