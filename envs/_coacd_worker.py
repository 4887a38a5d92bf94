"""Prepare a mesh and run CoACD on it, in a child process (``python _coacd_worker.py IN OUT``).

Run by file path, not as ``envs._coacd_worker``, so the child imports only numpy, coacd and (for
the preparation) manifold3d, trimesh, scipy and the library's small ``handlegrasp.manifold``
(never the harness, MuJoCo or torch): CoACD can abort the whole
process with a C++ assertion, and the parent (envs.decompose) survives that, reads the exit
status, and retries or falls back. The preparation runs here too, so the parent's time limit
covers it.

Preparation (what CoACD's time depends on). CoACD on a mesh that is not a closed manifold first
remeshes it itself (``preprocess_mode="auto"``) into ~100k triangles, after which its search takes
minutes (CHANGELOG.md). So the mesh is brought to about ``max_faces`` faces *and kept
watertight*, and CoACD runs with ``preprocess_mode="off"``:

- ``"manifold3d"``: a closed manifold is simplified by manifold3d (it stays one);
- ``"voxel_remesh"``: anything else is voxelised (``voxels`` cells along its longest extent),
  its enclosed cavities filled, the occupancy blurred a little and its 0.5 level set meshed by
  manifold3d (a closed manifold, faithful to a cell: holes wider than a cell, like a handle's
  loop, stay open), then simplified as above;
- ``"cluster"``: when both fail, vertex clustering, and CoACD's own remeshing (``"auto"``).
"""

from __future__ import annotations

import json
import sys
import time
from typing import Any

from handlegrasp.manifold import build_solid, mesh_solid

CLUSTER_ROUNDS = 8  # grid growths tried before the clustered mesh is taken as it is

BLUR_SIGMA = 0.5  # cells; smooths the voxel staircase, keeps a one-cell-thick shell (peak ~0.8)
# Occupancy level meshed: 0.5 puts the surface half a cell outside the cells the surface touches
# (+12 % volume on a mug); higher shrinks it back, but above ~0.65 a thin blade (YCB knife) breaks.
LEVEL = 0.6
PAD = 2  # empty cells around the occupancy grid, so the level set closes


def _shrink(solid: Any, max_faces: int, diagonal: float) -> Any:
    """manifold3d simplification in passes of a growing tolerance, down to ``max_faces``."""
    tolerance = 0.003 * diagonal
    for _ in range(24):
        before = solid.num_tri()
        if before <= max_faces:
            break
        solid = solid.simplify(tolerance)
        if solid.num_tri() > 0.9 * before:
            tolerance *= 1.3
    return solid


def _voxel_remesh(vertices: Any, faces: Any, voxels: int) -> tuple[Any, str, float]:
    """A closed manifold around the mesh's solid: (manifold3d.Manifold or None, why not, cell
    size)."""
    import manifold3d
    import numpy as np
    import trimesh
    from scipy.ndimage import gaussian_filter

    mesh = trimesh.Trimesh(vertices, faces, process=True)
    pitch = float(np.max(mesh.extents)) / voxels
    grid = mesh.voxelized(pitch).fill()
    occ = gaussian_filter(np.pad(grid.matrix.astype(np.float64), PAD), BLUR_SIGMA)
    origin = np.asarray(grid.transform[:3, 3], dtype=np.float64) - PAD * pitch  # cell (0,0,0)
    g = occ.tolist()
    ox, oy, oz = origin.tolist()
    nx, ny, nz = occ.shape
    inv = 1.0 / pitch

    def level(x: float, y: float, z: float) -> float:  # trilinear occupancy - 0.5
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


def prepare(vertices: Any, faces: Any, max_faces: int, voxels: int) -> tuple[Any, Any, dict]:
    """The mesh CoACD gets: ``(vertices (n', 3), faces (m', 3), info)``, see the module doc."""
    import numpy as np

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
        solid = _shrink(solid, max_faces, diagonal)
    if solid is not None and 4 <= solid.num_tri() <= 2 * max_faces:
        small = solid.to_mesh()
        v = np.asarray(small.vert_properties[:, :3], dtype=np.float64)
        f = np.asarray(small.tri_verts, dtype=np.int64)
        info.update(watertight=True, preprocess_mode="off")
    else:
        method = "cluster"
        v, f = _cluster(np.asarray(vertices, np.float64), np.asarray(faces, np.int64), max_faces)
        info.update(watertight=False, preprocess_mode="auto")
    info.update(method=method, faces=int(len(f)), seconds=round(time.perf_counter() - start, 3))
    return v, f, info


def _cluster(vertices: Any, faces: Any, max_faces: int) -> tuple[Any, Any]:
    """Vertex clustering on a grid to about ``max_faces`` faces (not watertight in general)."""
    from handlegrasp.clustering import cluster_vertices

    v, f, _ = cluster_vertices(vertices, faces, max_faces, rounds=CLUSTER_ROUNDS)
    return v, f


def main(argv: list[str]) -> int:
    import coacd
    import numpy as np

    src, dst = argv[1], argv[2]
    with np.load(src) as data:
        vertices = np.ascontiguousarray(data["vertices"], dtype=np.float64)
        faces = np.ascontiguousarray(data["faces"], dtype=np.int64)
        params = json.loads(str(data["params"]))
    prep = params.pop("prepare")
    vertices, faces, info = prepare(vertices, faces, int(prep["max_faces"]), int(prep["voxels"]))
    coacd.set_log_level("error")
    start = time.perf_counter()
    parts = coacd.run_coacd(
        coacd.Mesh(np.ascontiguousarray(vertices), np.ascontiguousarray(faces, dtype=np.int32)),
        preprocess_mode=info["preprocess_mode"], **params,
    )
    info["coacd_seconds"] = round(time.perf_counter() - start, 3)
    v = [np.asarray(p[0], dtype=np.float64).reshape(-1, 3) for p in parts]
    f = [np.asarray(p[1], dtype=np.int64).reshape(-1, 3) for p in parts]
    np.savez(
        dst,
        vertices=np.concatenate(v) if v else np.zeros((0, 3)),
        faces=np.concatenate(f) if f else np.zeros((0, 3), dtype=np.int64),
        vertex_counts=np.array([len(x) for x in v], dtype=np.int64),
        face_counts=np.array([len(x) for x in f], dtype=np.int64),
        prepared=np.array(json.dumps(info)),
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
