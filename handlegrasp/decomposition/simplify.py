"""The decomposition's mesh simplifiers, numpy (and manifold3d, lazily) only.

Three routes, each kept as it was so a decomposition (and its cache key's meaning) does not move:

- :func:`cluster_vertices`: vertex clustering on a grid sized from the extent, one of each
  repeated triangle kept in input order. The harness's preparation falls back to it
  (:func:`handlegrasp.decomposition.prepare.prepare`), the bench's ``envs.decompose.simplify``
  and the synthetic low-poly defect (:mod:`handlegrasp.synth.defects`) use it, so a "low-poly"
  test object is coarsened exactly as the bench coarsens a real one;
- :func:`cluster_simplify`: vertex clustering on a grid sized from the area, oriented
  duplicates removed (``np.unique`` order): the CoACD segmenter's route for an open mesh;
- :func:`shrink`: manifold3d simplification in passes of a growing tolerance (a closed manifold
  stays one), with :func:`simplify` choosing between it and :func:`cluster_simplify`.

The two clusterings differ in their grid and in which collapsed duplicates survive, so they are
not one function; see CHANGELOG.md.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["CLUSTER_GROWTH", "cluster_vertices", "cluster_simplify", "shrink", "simplify"]

CLUSTER_GROWTH = 1.3  # the grid cell grows by this until the face count is under the target
TOLERANCE = 0.003  # manifold3d's first tolerance, as a share of the mesh's diagonal
TOLERANCE_GROWTH = 1.3  # the tolerance grows by this after a pass that removed too little


def cluster_vertices(vertices: np.ndarray, faces: np.ndarray, max_faces: int,
                     rounds: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Merge the vertices in each grid cell until at most ``max_faces`` faces remain.

    The first cell is the largest extent over ``sqrt(max_faces / 2)``; it grows by
    :data:`CLUSTER_GROWTH` for at most ``rounds`` rounds. Faces that collapse are dropped and
    one of each repeated triangle is kept, whatever its orientation, in input order.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    max_faces : int
    rounds : int

    Returns
    -------
    vertices : (k, 3) float
        One per occupied cell (the mean of its vertices; some may be unreferenced). The input
        itself when it already has at most ``max_faces`` faces.
    faces : (p, 3) int
    kept : (p,) int
        The input face each output face came from.
    """
    vertices, faces = np.asarray(vertices), np.asarray(faces)
    if len(faces) <= max_faces:
        return vertices, faces, np.arange(len(faces))
    cell = float(np.max(np.ptp(vertices, axis=0))) / np.sqrt(max_faces / 2.0)
    merged, f, kept = vertices, faces, np.arange(len(faces))
    for _ in range(rounds):
        key = np.floor((vertices - vertices.min(axis=0)) / cell).astype(np.int64)
        _, inv, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        inv = inv.reshape(-1)
        merged = np.zeros((len(count), 3))
        np.add.at(merged, inv, vertices)
        merged /= count[:, None]
        f = inv[faces]
        alive = np.flatnonzero((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2]))
        _, first = np.unique(np.sort(f[alive], axis=1), axis=0, return_index=True)
        kept = alive[np.sort(first)]  # one of each triangle, whatever its orientation
        if len(kept) <= max_faces:
            break
        cell *= CLUSTER_GROWTH
    return merged, f[kept], kept


def cluster_simplify(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], max_faces: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Vertex-clustering simplification to roughly ``max_faces`` faces (six rounds at most).

    The first cell is ``sqrt(2.5 * area / max_faces)``; vertices in one cell become their mean,
    faces that collapse are dropped and repeated triangles (same orientation) kept once, sorted.
    Returns ``(vertices (n', 3), faces (m', 3))``; the input itself when already small enough.
    """
    if len(faces) <= max_faces:
        return vertices, faces
    tri = vertices[faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    cell = float(np.sqrt(2.5 * area.sum() / max_faces))
    out_v, out_f = vertices, faces
    for _ in range(6):
        key = np.floor((vertices - vertices.min(axis=0)) / cell).astype(np.int64)
        _, inv = np.unique(key, axis=0, return_inverse=True)
        inv = inv.ravel()
        cnt = np.bincount(inv)
        v = np.stack([np.bincount(inv, weights=vertices[:, d]) for d in range(3)], axis=1)
        v /= cnt[:, None]
        f = inv[faces]
        ok = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])
        f = np.unique(f[ok], axis=0)
        out_v, out_f = v, f
        if len(f) <= max_faces:
            break
        cell *= CLUSTER_GROWTH
    return out_v, out_f


def shrink(solid: Any, max_faces: int, diagonal: float, *, passes: int, stall: float,
           min_passes: int = 0) -> Any:
    """manifold3d simplification in passes of a growing tolerance, down to ``max_faces``.

    One large tolerance is not the way down (manifold3d then refuses many collapses and keeps
    more triangles); repeated passes at a moderate one are, grown by :data:`TOLERANCE_GROWTH`
    after a pass that kept more than ``stall`` of the triangles.

    Parameters
    ----------
    solid : manifold3d.Manifold
    max_faces : int
        Passes stop once the solid has at most this many triangles.
    diagonal : float
        The mesh's bounding-box diagonal (the first tolerance is :data:`TOLERANCE` of it).
    passes : int
        At most this many passes.
    stall : float
        Share of the triangles a pass may keep before the tolerance grows.
    min_passes : int
        Passes made whatever the triangle count.
    """
    tolerance = TOLERANCE * diagonal
    for done in range(passes):
        before = solid.num_tri()
        if done >= min_passes and before <= max_faces:
            break
        solid = solid.simplify(tolerance)
        if solid.num_tri() > stall * before:
            tolerance *= TOLERANCE_GROWTH
    return solid


def simplify(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], max_faces: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A copy with about ``max_faces`` faces (at most twice) that stays watertight where it was.

    A closed manifold is simplified by :func:`shrink` (it stays a closed manifold, which CoACD
    takes without its slow remeshing step); anything else, or a mesh manifold3d cannot bring
    down far enough, by :func:`cluster_simplify`.
    Returns ``(vertices (n', 3), faces (m', 3))``; the input itself when already small enough.
    """
    from handlegrasp.manifold import mesh_solid

    if len(faces) <= max_faces:
        return vertices, faces
    solid, _ = mesh_solid(vertices, faces)
    if solid is not None:
        diagonal = float(np.linalg.norm(np.ptp(vertices, axis=0)))
        solid = shrink(solid, max_faces, diagonal, passes=12, stall=0.98, min_passes=1)
        if 4 <= solid.num_tri() <= 2 * max_faces:
            small = solid.to_mesh()
            v = np.asarray(small.vert_properties[:, :3], dtype=np.float64)
            return v, np.asarray(small.tri_verts, dtype=np.int64)
    return cluster_simplify(vertices, faces, max_faces)
