"""CoACD variant: approximate convex parts mapped back to faces and merged into meaningful parts.

CoACD (Wei et al., SIGGRAPH 2022) cuts a solid into nearly convex pieces; a handle usually
becomes a few pieces, the body one or more. Each input face takes the piece whose hull it lies
deepest inside; neighbouring pieces are then merged on the same cut-cost and size criteria as
the watershed (:mod:`handlegrasp.segmentation.merge`), or down to ``max_parts``.

CoACD runs through :mod:`handlegrasp.decomposition` (a child process with a time limit), on a
copy simplified to about ``max_faces`` faces by :func:`handlegrasp.decomposition.simplify`
(manifold3d for a closed manifold, else vertex clustering).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handlegrasp.decomposition import (
    ChildFailed,
    ChildTimeout,
    DecompositionError,
    cluster_simplify,
    run_child,
    simplify,
)
from handlegrasp.errors import InputError
from handlegrasp.segmentation.adjacency import MeshGraph
from handlegrasp.segmentation.api import MergingSegmenter, register

__all__ = ["CoacdSegmenter", "simplify", "cluster_simplify", "run_coacd", "assign_to_hulls"]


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
    options = {"threshold": threshold, "max_convex_hull": max_hulls,
               "mcts_iterations": mcts_iterations, "resolution": resolution}
    for attempt in range(retries + 1):
        try:
            hulls, _ = run_child(vertices, faces, {**options, "seed": seed + attempt},
                                 timeout=timeout)
        except ChildTimeout:
            raise DecompositionError(
                f"CoACD took longer than {timeout:g} s on {len(faces)} faces; "
                "allow more time (timeout=...) or simplify further (max_faces=...)"
            ) from None
        except ChildFailed as exc:
            failed = exc
            continue
        break
    else:
        tail = failed.stderr.strip().splitlines()[-1:] or ["no message"]
        raise DecompositionError(
            f"CoACD's process failed {retries + 1} time(s) (last exit code "
            f"{failed.returncode}) on {len(faces)} faces: {tail[0]}"
        )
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
