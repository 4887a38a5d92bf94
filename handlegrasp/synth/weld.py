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
from handlegrasp.manifold import mesh_solid

__all__ = ["weld"]


def _to_manifold(mesh: trimesh.Trimesh, index: int):  # -> manifold3d.Manifold
    if not mesh.is_watertight:
        raise MeshError(f"primitive {index} is not watertight; only closed meshes can be welded")
    solid, why = mesh_solid(mesh.vertices, mesh.faces)
    if solid is None:
        raise MeshError(f"primitive {index} is not a valid manifold solid ({why})")
    return solid.as_original()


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
    solids = [_to_manifold(m, i) for i, m in enumerate(meshes)]
    ids = {s.original_id(): i for i, s in enumerate(solids)}
    union = manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add)
    pieces = len(union.decompose())
    if pieces != 1:
        raise MeshError(
            f"the union of {len(meshes)} primitives has {pieces} separate bodies; "
            "the parts must touch or overlap to weld into one object"
        )
    out = union.to_mesh()
    faces = np.asarray(out.tri_verts, dtype=np.int64)
    labels = np.full(len(faces), -1, dtype=np.int64)
    starts = np.asarray(out.run_index, dtype=np.int64) // 3
    for run, original in enumerate(np.asarray(out.run_original_id)):
        labels[starts[run] : starts[run + 1]] = ids.get(int(original), -1)
    if np.any(labels < 0):
        raise MeshError("the union produced faces that belong to no input primitive")
    mesh = trimesh.Trimesh(
        vertices=np.asarray(out.vert_properties[:, :3], dtype=np.float64),
        faces=faces,
        process=False,
    )
    if not mesh.is_watertight:
        raise MeshError("the welded mesh is not watertight")
    return mesh, labels
