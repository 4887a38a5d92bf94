"""The mesh CoACD gets from the harness: small and, where it can be made so, watertight.

CoACD on a mesh that is not a closed manifold first remeshes it itself
(``preprocess_mode="auto"``) into ~100k triangles, after which its search takes minutes
(CHANGELOG.md). So :func:`prepare` brings the mesh to about ``max_faces`` faces *and keeps it
watertight*, and CoACD runs with ``preprocess_mode="off"``:

- ``"manifold3d"``: a closed manifold is simplified by manifold3d (it stays one);
- ``"voxel_remesh"``: anything else is voxelised (``voxels`` cells along its longest extent),
  its enclosed cavities filled, the occupancy blurred a little and its ``LEVEL`` set meshed by
  manifold3d (a closed manifold, faithful to a cell: holes wider than a cell, like a handle's
  loop, stay open), then simplified as above;
- ``"cluster"``: when both fail, vertex clustering, and CoACD's own remeshing (``"auto"``).

It runs in the decomposition's child process (:mod:`handlegrasp.decomposition._child`), so the
parent's time limit covers it; manifold3d, trimesh and scipy are imported when it is called.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from handlegrasp.decomposition.simplify import cluster_vertices, shrink

__all__ = ["prepare", "CLUSTER_ROUNDS"]

CLUSTER_ROUNDS = 8  # grid growths tried before the clustered mesh is taken as it is
SHRINK_PASSES = 24  # manifold3d passes at most
SHRINK_STALL = 0.9  # a pass that keeps more than this share of the triangles grows the tolerance

BLUR_SIGMA = 0.5  # cells; smooths the voxel staircase, keeps a one-cell-thick shell (peak ~0.8)
# Occupancy level meshed: 0.5 puts the surface half a cell outside the cells the surface touches
# (+12 % volume on a mug); higher shrinks it back, but above ~0.65 a thin blade (YCB knife) breaks.
LEVEL = 0.6
PAD = 2  # empty cells around the occupancy grid, so the level set closes


def _voxel_remesh(vertices: Any, faces: Any, voxels: int) -> tuple[Any, str, float]:
    """A closed manifold around the mesh's solid: (manifold3d.Manifold or None, why not, cell
    size)."""
    import manifold3d
    import trimesh
    from scipy.ndimage import gaussian_filter

    from handlegrasp.manifold import build_solid

    mesh = trimesh.Trimesh(vertices, faces, process=True)
    pitch = float(np.max(mesh.extents)) / voxels
    grid = mesh.voxelized(pitch).fill()
    occ = gaussian_filter(np.pad(grid.matrix.astype(np.float64), PAD), BLUR_SIGMA)
    origin = np.asarray(grid.transform[:3, 3], dtype=np.float64) - PAD * pitch  # cell (0,0,0)
    g = occ.tolist()
    ox, oy, oz = origin.tolist()
    nx, ny, nz = occ.shape
    inv = 1.0 / pitch

    def level(x: float, y: float, z: float) -> float:  # trilinear occupancy - LEVEL
        fx, fy, fz = (x - ox) * inv, (y - oy) * inv, (z - oz) * inv
        i, j, k = int(fx), int(fy), int(fz)
        if min(fx, fy, fz) < 0 or i >= nx - 1 or j >= ny - 1 or k >= nz - 1:
            return -LEVEL
        a, b, c = fx - i, fy - j, fz - k
        g0, g1 = g[i], g[i + 1]
        c00 = g0[j][k] * (1 - a) + g1[j][k] * a
        c10 = g0[j + 1][k] * (1 - a) + g1[j + 1][k] * a
        c01 = g0[j][k + 1] * (1 - a) + g1[j][k + 1] * a
        c11 = g0[j + 1][k + 1] * (1 - a) + g1[j + 1][k + 1] * a
        return (c00 * (1 - b) + c10 * b) * (1 - c) + (c01 * (1 - b) + c11 * b) * c - LEVEL

    top = origin + pitch * (np.asarray(occ.shape) - 1)
    bounds = [*origin.tolist(), *top.tolist()]
    solid, why = build_solid(lambda: manifold3d.Manifold.level_set(level, bounds, pitch))
    return solid, why, pitch


def prepare(vertices: Any, faces: Any, max_faces: int,
            voxels: int) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """The mesh CoACD gets, see the module docstring.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    max_faces : int
        About this many faces (at most twice) on the manifold routes.
    voxels : int
        Cells along the longest extent when the mesh is voxel-remeshed.

    Returns
    -------
    vertices : (n', 3) float
    faces : (m', 3) int
    info : dict
        ``method``, ``faces_in``, ``faces``, ``watertight``, ``preprocess_mode`` (CoACD's),
        ``seconds``; ``not_manifold``, ``voxel_size``, ``remesh_error`` where they apply.
    """
    from handlegrasp.manifold import mesh_solid

    start = time.perf_counter()
    info: dict[str, Any] = {"faces_in": int(len(faces))}
    diagonal = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    solid, why = mesh_solid(vertices, faces)
    method = "manifold3d"
    if solid is None:
        method = "voxel_remesh"
        info["not_manifold"] = why
        try:
            solid, why, info["voxel_size"] = _voxel_remesh(vertices, faces, voxels)
            if solid is None:
                info["remesh_error"] = why
        except (ValueError, IndexError, MemoryError) as exc:
            solid, info["remesh_error"] = None, f"{type(exc).__name__}: {exc}"
    if solid is not None:
        solid = shrink(solid, max_faces, diagonal, passes=SHRINK_PASSES, stall=SHRINK_STALL)
    if solid is not None and 4 <= solid.num_tri() <= 2 * max_faces:
        small = solid.to_mesh()
        v = np.asarray(small.vert_properties[:, :3], dtype=np.float64)
        f = np.asarray(small.tri_verts, dtype=np.int64)
        info.update(watertight=True, preprocess_mode="off")
    else:
        method = "cluster"
        v, f, _ = cluster_vertices(np.asarray(vertices, np.float64), np.asarray(faces, np.int64),
                                   max_faces, rounds=CLUSTER_ROUNDS)
        info.update(watertight=False, preprocess_mode="auto")
    info.update(method=method, faces=int(len(f)), seconds=round(time.perf_counter() - start, 3))
    return v, f, info
