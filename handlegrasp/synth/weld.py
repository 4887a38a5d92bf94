"""Weld primitive meshes into one watertight body.

The body remembers which primitive each face came from.

The union is computed by manifold3d (the engine behind ``trimesh.boolean.union(...,
engine="manifold")``), called directly because it tracks provenance: every triangle of the
result carries the id of the input mesh whose surface it lies on. That gives exact per-face part
labels with no nearest-surface guessing.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh

from handlegrasp.errors import MeshError
from handlegrasp.manifold import face_origins, mesh_solid

__all__ = ["weld", "to_manifold", "labelled_mesh"]


def to_manifold(mesh: trimesh.Trimesh, index: int):  # -> manifold3d.Manifold
    """``mesh`` as a manifold3d solid with an original id of its own (provenance of its faces
    through later booleans), or MeshError naming input ``index``."""
    if not mesh.is_watertight:
        raise MeshError(f"primitive {index} is not watertight; only closed meshes can be welded")
    solid, why = mesh_solid(mesh.vertices, mesh.faces)
    if solid is None:
        raise MeshError(f"primitive {index} is not a valid manifold solid ({why})")
    return solid.as_original()


def labelled_mesh(solid, ids: dict[int, int]) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The triangle mesh of a manifold3d boolean result and the input each face came from.

    Parameters
    ----------
    solid : manifold3d.Manifold
        The result of booleans of solids made by :func:`to_manifold`.
    ids : dict
        ``original_id() -> label`` of those inputs.

    Returns
    -------
    mesh : trimesh.Trimesh
    labels : (n_faces,) int
        The label of the input whose surface each face lies on.
    """
    out = solid.to_mesh()
    faces = np.asarray(out.tri_verts, dtype=np.int64)
    labels = face_origins(out, ids)
    if np.any(labels < 0):
        raise MeshError("the boolean produced faces that belong to no input solid")
    mesh = trimesh.Trimesh(
        vertices=np.asarray(out.vert_properties[:, :3], dtype=np.float64),
        faces=faces,
        process=False,
    )
    return mesh, labels


def weld(meshes: Sequence[trimesh.Trimesh]) -> tuple[trimesh.Trimesh, np.ndarray]:
    """Boolean union of closed meshes into one connected watertight mesh with per-face labels.

    Parameters
    ----------
    meshes
        Two or more watertight meshes (a single one is returned as is). They must overlap so
        that the union is a single connected body.

    Returns
    -------
    mesh
        The welded watertight mesh.
    labels
        (n_faces,) int: for each face of ``mesh``, the index into ``meshes`` of the primitive
        whose surface the face lies on.

    Raises
    ------
    MeshError
        If a primitive is not closed, or the union is not one connected watertight body.
    """
    import manifold3d

    if len(meshes) == 0:
        raise MeshError("weld needs at least one mesh, got none")
    solids = [to_manifold(m, i) for i, m in enumerate(meshes)]
    ids = {s.original_id(): i for i, s in enumerate(solids)}
    union = manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add)
    pieces = len(union.decompose())
    if pieces != 1:
        raise MeshError(
            f"the union of {len(meshes)} primitives has {pieces} separate bodies; "
            "the parts must touch or overlap to weld into one object"
        )
    mesh, labels = labelled_mesh(union, ids)
    if not mesh.is_watertight:
        raise MeshError("the welded mesh is not watertight")
    return mesh, labels
