"""Closed shells pushed into each other: one object, fused into one surface as a CAD union.

Modelled meshes often build an object from parts that were never joined: a mug's handle is a
closed tube whose ends sink into the closed body, a pan's grip a closed box through its rim, a
wine glass's stem a cylinder standing in its foot. Segmentation and the handle rules read how
parts meet at their seams (shared edges: :mod:`handlegrasp.handle.stem`,
:mod:`handlegrasp.handle.knob`, the no-handle rule's bridges); shells that only pass into each
other share none, and the ends hidden inside the body are surface no fingertip can touch. On
the everyday kinds built as such assemblies, 26 of 39 were grasped by their handle, against 34
of the same kinds fused.

:func:`fuse_shells` replaces such a mesh by the boundary of the union of its shells
(manifold3d), when every connected piece is a closed, outward-facing manifold and at least two
of them overlap; pieces meet only at edges that two faces share, so shells touching along an
edge (their coincident vertices merged on loading) count as two. Anything else is left as it
is: an open surface (a single-surface cup, a view), pieces that only lie near each other (a
scan's floating part), a triangle soup. The
fused mesh's ``metadata["face_index"]`` maps each of its faces to the input face it lies on:
faces the union did not cut keep their input face exactly (and their vertices their input
coordinates); a face along a seam maps to the input face nearest its centroid on its own shell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

__all__ = ["ShellFusion", "fuse_shells", "MAX_SHELLS"]

MAX_SHELLS = 64  # more closed pieces than this is a soup or a scene, not an assembly
# A fused vertex this close (share of the unit diagonal) to an input vertex is that vertex: the
# union's float32 rounding is 6e-8 of the unit box, far under any real edge.
_SAME_VERTEX = 1e-6


@dataclass(frozen=True)
class ShellFusion:
    """What :func:`fuse_shells` did.

    Attributes
    ----------
    shells : int
        Closed pieces of the input (>= 2).
    pieces : int
        Connected pieces of the union (fewer than ``shells``: some passed into each other).
    faces_before, faces_after : int
        Face counts of the input and of the fused mesh.
    hidden : int
        Shells of which the union kept no face: wholly inside another (a liner, a wrongly
        wound cavity), dropped with their surface.
    """

    shells: int
    pieces: int
    faces_before: int
    faces_after: int
    hidden: int = 0

    @property
    def note(self) -> str:
        """A sentence for the plan's notes."""
        return (f"the mesh is {self.shells} closed shells that pass into each other (an "
                f"assembly); planned on their union ({self.pieces} piece(s), "
                f"{self.faces_after} faces from {self.faces_before}), as a CAD union fuses "
                "them, so the parts meet at seams and hidden surface is dropped"
                + (f"; {self.hidden} shell(s) lay wholly inside another and were dropped"
                   if self.hidden else ""))

    def to_dict(self) -> dict[str, int]:
        return {"shells": self.shells, "pieces": self.pieces, "hidden": self.hidden,
                "faces_before": self.faces_before, "faces_after": self.faces_after}


def _pieces(mesh: trimesh.Trimesh) -> tuple[int, np.ndarray] | None:
    """(count, (n_faces,) int piece of each face), pieces joined by edges that exactly two faces
    share, so shells that touch along an edge (loading merged their coincident vertices) stay
    apart; None when an edge has an odd number of faces (some piece is open)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(mesh.faces)
    edge = np.asarray(mesh.edges_unique_inverse, dtype=np.int64)
    count = np.bincount(edge)
    if np.any(count % 2):
        return None
    order = np.argsort(edge, kind="stable")
    two = count[edge[order]] == 2
    face = np.asarray(mesh.edges_face, dtype=np.int64)[order][two].reshape(-1, 2)
    graph = coo_matrix((np.ones(len(face)), (face[:, 0], face[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)


def _signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    v = vertices[faces]
    return float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6.0)


def fuse_shells(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, ShellFusion | None]:
    """The union of ``mesh``'s closed shells when they pass into each other (module docstring).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        A loaded mesh (:func:`handlegrasp.load_mesh`); its ``metadata["face_index"]``, when
        present, is composed into the result's.

    Returns
    -------
    mesh : trimesh.Trimesh
        ``mesh`` itself, or the fused mesh (input coordinates; its ``metadata`` is the input's,
        with ``face_index`` (n_faces,) int mapping its faces to the input's input faces).
    fusion : ShellFusion or None
        None when ``mesh`` was left as it is.
    """
    import manifold3d

    from handlegrasp.manifold import face_origins, mesh_solid

    found = _pieces(mesh)
    if found is None:
        return mesh, None  # some piece is open: nothing to take the union of
    count, piece = found
    if count < 2 or count > MAX_SHELLS:
        return mesh, None
    lo, hi = mesh.bounds
    centre, scale = (lo + hi) / 2.0, float(np.linalg.norm(hi - lo))
    unit = (np.asarray(mesh.vertices, dtype=float) - centre) / scale
    faces = np.asarray(mesh.faces, dtype=np.int64)
    solids = []
    for k in range(count):
        own = np.flatnonzero(piece == k)
        used, local = np.unique(faces[own], return_inverse=True)
        local = local.reshape(-1, 3)
        if _signed_volume(unit[used], local) <= 0.0:
            return mesh, None  # an inward-facing shell (a cavity, a scan's inner wall)
        solid, _ = mesh_solid(unit[used], local)
        if solid is None:
            return mesh, None  # an open or non-manifold piece
        solids.append(solid.as_original())
    union = manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add)
    pieces = len(union.decompose())
    if pieces >= count:
        return mesh, None  # no two shells overlap: leave the pieces as they are
    out = union.to_mesh()
    vertices = np.asarray(out.vert_properties[:, :3], dtype=float)
    new_faces = np.asarray(out.tri_verts, dtype=np.int64)
    shell = face_origins(out, {s.original_id(): k for k, s in enumerate(solids)})
    same, origin = _input_faces(unit, faces, piece, vertices, new_faces, shell)
    vertices = vertices * scale + centre
    vertices[same >= 0] = np.asarray(mesh.vertices, dtype=float)[same[same >= 0]]
    fused = trimesh.Trimesh(vertices, new_faces, process=False)
    index = np.asarray(mesh.metadata.get("face_index", np.arange(len(faces))))
    fused.metadata.update({k: v for k, v in mesh.metadata.items() if k != "face_index"})
    fused.metadata["face_index"] = index[origin]
    hidden = count - len(np.unique(shell[shell >= 0]))
    return fused, ShellFusion(shells=count, pieces=pieces, faces_before=len(faces),
                              faces_after=len(new_faces), hidden=hidden)


def _input_faces(unit: np.ndarray, faces: np.ndarray, piece: np.ndarray,
                 vertices: np.ndarray, new_faces: np.ndarray, shell: np.ndarray,
                 ) -> tuple[np.ndarray, np.ndarray]:
    """For the union's (v, 3) ``vertices`` and (m, 3) ``new_faces`` (unit coordinates): the
    input vertex (v,) int each vertex is (-1 for a new one, on a seam), and the input face
    (m,) int each face lies on."""
    from scipy.spatial import cKDTree

    distance, nearest = cKDTree(unit).query(vertices)
    same = np.where(distance <= _SAME_VERTEX, nearest, -1)
    origin = np.full(len(new_faces), -1, dtype=np.int64)
    whole = np.flatnonzero((same[new_faces] >= 0).all(axis=1))
    origin[whole] = _find_rows(np.sort(faces, axis=1), np.sort(same[new_faces[whole]], axis=1))
    rest = np.flatnonzero(origin < 0)
    if len(rest):
        centroids = vertices[new_faces[rest]].mean(axis=1)
        origin[rest] = _face_under(unit, faces, piece, shell[rest], centroids)
    return same, origin


def _face_under(unit: np.ndarray, faces: np.ndarray, piece: np.ndarray, shells: np.ndarray,
                points: np.ndarray) -> np.ndarray:
    """(q,) int: for each of the (q, 3) ``points`` (seam faces' centroids, which lie on their
    own shell's surface), the nearest face of its shell (``shells`` (q,); -1: any shell).
    Only faces whose bounding box holds the point (within the union's rounding) are measured,
    so the cost grows with the seam, not with the seam times the shell."""
    from handlegrasp.geometry import _closest_on_triangles

    tri = unit[faces]
    lo, hi = tri.min(axis=1) - _SAME_VERTEX, tri.max(axis=1) + _SAME_VERTEX
    out = np.zeros(len(points), dtype=np.int64)
    for j, (p, k) in enumerate(zip(points, shells, strict=True)):
        near = np.flatnonzero(np.all((lo <= p) & (p <= hi), axis=1)
                              & ((piece == k) if k >= 0 else True))
        if len(near) == 0:  # rounding put it outside every box: all of its shell's faces
            near = np.flatnonzero(piece == k) if k >= 0 else np.arange(len(faces))
        q = _closest_on_triangles(p[None], tri[near])[0]
        out[j] = near[int(np.argmin(np.linalg.norm(q - p, axis=1)))]
    return out


def _find_rows(rows: np.ndarray, query: np.ndarray) -> np.ndarray:
    """(q,) int: the index in the (n, 3) ``rows`` (distinct) of each (q, 3) ``query`` row, -1
    where it is absent."""
    if len(query) == 0:
        return np.zeros(0, dtype=np.int64)
    _, ids = np.unique(np.vstack([rows, query]), axis=0, return_inverse=True)
    ids = np.asarray(ids).ravel()
    lookup = np.full(int(ids.max()) + 1, -1, dtype=np.int64)
    lookup[ids[: len(rows)]] = np.arange(len(rows))
    return lookup[ids[len(rows):]]
