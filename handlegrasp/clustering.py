"""Vertex clustering on a grid: the one mesh simplifier, numpy only.

The decomposition worker (``envs/_coacd_worker.py``, run in a child process that imports
nothing heavy) prepares open meshes with it, and the synthetic low-poly defect
(:mod:`handlegrasp.synth.defects`) makes its coarse meshes with it, so a "low-poly" test object
is coarsened exactly as the bench coarsens a real one.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CLUSTER_GROWTH", "cluster_vertices"]

CLUSTER_GROWTH = 1.3  # the grid cell grows by this until the face count is under the target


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
