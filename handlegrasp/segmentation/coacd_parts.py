"""CoACD variant: approximate convex parts mapped back to faces and merged into meaningful parts.

CoACD (Wei et al., SIGGRAPH 2022) cuts a solid into nearly convex pieces; a handle usually
becomes a few pieces, the body one or more. Each input face takes the piece whose hull it lies
deepest inside; neighbouring pieces are then merged on the same cut-cost and size criteria as
the watershed (:mod:`handlegrasp.segmentation.merge`), or down to ``max_parts``.

CoACD can abort the whole process with a C++ assertion on some meshes and its time grows
steeply with face count, so it runs in a child process (``python -m
handlegrasp.segmentation._coacd_child``) with a time limit, on a copy simplified to about
``max_faces`` faces (by manifold3d for a closed manifold, else by vertex clustering).
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from handlegrasp.errors import DecompositionError, InputError, MissingExtraError
from handlegrasp.manifold import mesh_solid
from handlegrasp.segmentation.adjacency import MeshGraph
from handlegrasp.segmentation.api import MergingSegmenter, register

__all__ = ["CoacdSegmenter", "simplify", "cluster_simplify", "run_coacd", "assign_to_hulls"]


def simplify(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], max_faces: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A copy with about ``max_faces`` faces (at most twice) that stays watertight where it was.

    A closed manifold is simplified by manifold3d with a growing tolerance (the result stays a
    closed manifold, which CoACD takes without its slow remeshing step); anything else, or a
    mesh manifold3d cannot bring down far enough, by :func:`cluster_simplify`.
    Returns ``(vertices (n', 3), faces (m', 3))``; the input itself when already small enough.
    """
    if len(faces) <= max_faces:
        return vertices, faces
    solid, _ = mesh_solid(vertices, faces)
    if solid is not None:
        # One large tolerance is not the way down (manifold3d then refuses many collapses and
        # keeps more triangles); repeated passes at a moderate, slowly growing one are.
        tolerance = 0.003 * float(np.linalg.norm(np.ptp(vertices, axis=0)))
        for _ in range(12):
            before = solid.num_tri()
            solid = solid.simplify(tolerance)
            if solid.num_tri() <= max_faces:
                break
            if solid.num_tri() > 0.98 * before:
                tolerance *= 1.3
        if 4 <= solid.num_tri() <= 2 * max_faces:
            small = solid.to_mesh()
            v = np.asarray(small.vert_properties[:, :3], dtype=np.float64)
            return v, np.asarray(small.tri_verts, dtype=np.int64)
    return cluster_simplify(vertices, faces, max_faces)


def cluster_simplify(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], max_faces: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Vertex-clustering simplification to roughly ``max_faces`` faces.

    Vertices in one cell of a uniform grid become their mean; faces that collapse are dropped.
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
        cell *= 1.3
    return out_v, out_f


def run_coacd(
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    *,
    threshold: float = 0.05,
    max_hulls: int = -1,
    seed: int = 0,
    timeout: float = 120.0,
    mcts_iterations: int = 60,
    resolution: int = 1000,
    retries: int = 1,
) -> list[tuple[NDArray[np.float64], NDArray[np.int64]]]:
    """CoACD's convex hulls of a mesh, computed in a child process with a time limit.

    A child that crashes (CoACD can abort on an assertion) is retried up to ``retries`` times
    with the next seed; one that runs out of time is not (another seed takes as long).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    threshold, max_hulls, seed, mcts_iterations, resolution : CoACD's options
    timeout : seconds allowed for each attempt

    Returns
    -------
    list of ``(vertices (k, 3), faces (j, 3))``, one per convex part.

    Raises
    ------
    DecompositionError
        The child crashed on every attempt, ran out of time, or returned nothing.
    MissingExtraError
        coacd is not installed.
    """
    if importlib.util.find_spec("coacd") is None:
        raise MissingExtraError("method='coacd' needs the coacd package: pip install coacd")
    with tempfile.TemporaryDirectory(prefix="handlegrasp-coacd-") as tmp:
        src, dst = Path(tmp) / "in.npz", Path(tmp) / "out.npz"
        np.savez(
            src,
            vertices=np.asarray(vertices, dtype=np.float64),
            faces=np.asarray(faces, dtype=np.int32),
            threshold=threshold,
            max_hulls=max_hulls,
            mcts_iterations=mcts_iterations,
            resolution=resolution,
        )
        cmd = [sys.executable, "-m", "handlegrasp.segmentation._coacd_child", str(src), str(dst)]
        for attempt in range(retries + 1):
            try:
                done = subprocess.run(
                    [*cmd, str(seed + attempt)], capture_output=True, text=True, timeout=timeout
                )
            except subprocess.TimeoutExpired:
                raise DecompositionError(
                    f"CoACD took longer than {timeout:g} s on {len(faces)} faces; "
                    "allow more time (timeout=...) or simplify further (max_faces=...)"
                ) from None
            if done.returncode == 0 and dst.exists():
                break
        else:
            tail = (done.stderr or "").strip().splitlines()[-1:] or ["no message"]
            raise DecompositionError(
                f"CoACD's process failed {retries + 1} time(s) (last exit code "
                f"{done.returncode}) on {len(faces)} faces: {tail[0]}"
            )
        with np.load(dst) as out:
            hulls = [(out[f"v{i}"], out[f"f{i}"]) for i in range(len(out.files) // 2)]
    if not hulls:
        raise DecompositionError("CoACD returned no convex parts")
    return hulls


def assign_to_hulls(
    points: NDArray[np.float64], hulls: list[tuple[NDArray[np.float64], NDArray[np.int64]]]
) -> NDArray[np.int64]:
    """Index of the hull each point lies deepest inside (least outside), (n,) int."""
    from scipy.spatial import ConvexHull, QhullError

    best = np.full(len(points), np.inf)
    owner = np.zeros(len(points), dtype=np.int64)
    for index, (hv, _) in enumerate(hulls):
        try:
            eq = ConvexHull(hv).equations  # (planes, 4): n . x + d <= 0 inside
        except (QhullError, ValueError):
            continue
        for start in range(0, len(points), 20000):
            p = points[start : start + 20000]
            depth = (p @ eq[:, :3].T + eq[:, 3]).max(axis=1)
            sl = slice(start, start + len(p))
            better = depth < best[sl]
            best[sl] = np.where(better, depth, best[sl])
            owner[sl] = np.where(better, index, owner[sl])
    return owner


@register("coacd")
@dataclass(frozen=True)
class CoacdSegmenter(MergingSegmenter):
    """CoACD convex parts, merged into meaningful parts.

    Parameters
    ----------
    threshold : CoACD concavity threshold (smaller: more pieces)
    max_faces : the mesh is simplified to about this many faces before CoACD (its time grows
        steeply with the face count)
    timeout : seconds allowed for CoACD's child process
    seed : CoACD's seed (one retry with seed + 1 if the child crashes)
    mcts_iterations : CoACD's search effort per cut
    radius, min_strength, contrast, min_area, max_parts : merging, see :class:`MergingSegmenter`
    """

    threshold: float = 0.05
    max_faces: int = 1500
    timeout: float = 120.0
    seed: int = 0
    mcts_iterations: int = 60

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0 < self.threshold <= 1:
            raise InputError(f"threshold must be in (0, 1], got {self.threshold}")
        if self.max_faces < 100 or not self.timeout > 0:
            raise InputError(
                f"max_faces must be >= 100 and timeout > 0, got {self.max_faces}, {self.timeout}"
            )
        if self.mcts_iterations < 1:
            raise InputError(f"mcts_iterations must be >= 1, got {self.mcts_iterations}")

    def segment_graph(self, graph: MeshGraph) -> NDArray[np.int64]:
        """Face labels (m,) for a welded mesh graph."""
        v, f = simplify(graph.vertices, graph.faces, self.max_faces)
        hulls = run_coacd(
            v,
            f,
            threshold=self.threshold,
            seed=self.seed,
            timeout=self.timeout,
            mcts_iterations=self.mcts_iterations,
        )
        centroids = graph.vertices[graph.faces].mean(axis=1)
        return self.merge(graph, assign_to_hulls(centroids, hulls), self.height(graph))
