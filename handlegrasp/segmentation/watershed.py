"""Bottom-up immersion watershed on vertex labels (paper III.B.2, after its ref. [5]).

1. Minima detection: inner vertices (neither hyperbolic nor concave, i.e. ``height`` at most the
   threshold) form connected regions; each gets one label.
2. Plateau erosion: boundary vertices are flooded from the regions, lowest first. The flood is
   a multi-source Dijkstra whose edge cost grows with height, so water crosses low ground before
   ridges and each boundary vertex joins the region that reaches it most cheaply. It runs in C
   (scipy.sparse.csgraph), not a Python loop per vertex.
3. Region merging lives in :mod:`handlegrasp.segmentation.merge`.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse import csgraph

from handlegrasp.errors import InputError
from handlegrasp.segmentation.adjacency import MeshGraph

__all__ = ["minima", "erode_plateaus", "watershed", "vertex_to_face_labels"]


def minima(graph: MeshGraph, inner: NDArray[np.bool_]) -> NDArray[np.int64]:
    """Label the connected regions of inner vertices 0..k-1; other vertices get -1, (n,)."""
    n = len(graph.vertices)
    if inner.shape != (n,):
        raise InputError(f"inner must be ({n},) bool, got shape {inner.shape}")
    e = graph.edges[inner[graph.edges[:, 0]] & inner[graph.edges[:, 1]]]
    a = sp.csr_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    _, comp = csgraph.connected_components(a, directed=False)
    labels = np.full(n, -1, dtype=np.int64)
    if inner.any():
        _, labels[inner] = np.unique(comp[inner], return_inverse=True)
    return labels


def erode_plateaus(
    graph: MeshGraph, seeds: NDArray[np.int64], height: NDArray[np.float64], slope: float = 10.0
) -> NDArray[np.int64]:
    """Flood the unlabelled vertices (-1) from the labelled ones, (n,) -> (n,) labels.

    Edge cost is ``length * (1 + slope * mean height of its ends)``. Vertices that no region
    reaches (a component without minima) get one new label per connected component.
    """
    n = len(graph.vertices)
    labels = seeds.copy()
    if (labels < 0).all():
        _, comp = csgraph.connected_components(graph.adjacency, directed=False)
        return comp.astype(np.int64)
    i, j = graph.edges[:, 0], graph.edges[:, 1]
    length = np.linalg.norm(graph.vertices[i] - graph.vertices[j], axis=1)
    h = np.maximum(height, 0.0)
    cost = np.maximum(length, 1e-12 * graph.diagonal) * (1.0 + slope * 0.5 * (h[i] + h[j]))
    w = sp.csr_matrix((np.r_[cost, cost], (np.r_[i, j], np.r_[j, i])), shape=(n, n))
    src = np.flatnonzero(labels >= 0)
    dist, _, source = csgraph.dijkstra(
        w, directed=True, indices=src, min_only=True, return_predecessors=True
    )
    reached = np.isfinite(dist) & (labels < 0)
    labels[reached] = labels[source[reached]]
    rest = labels < 0
    if rest.any():
        sub = graph.adjacency[rest][:, rest]
        _, comp = csgraph.connected_components(sub, directed=False)
        labels[rest] = labels.max() + 1 + comp
    return labels


def vertex_to_face_labels(faces: NDArray[np.int64], labels: NDArray[np.int64]) -> NDArray[np.int64]:
    """Majority vote of each face's three vertex labels (the first vertex on a three-way tie)."""
    a, b, c = labels[faces[:, 0]], labels[faces[:, 1]], labels[faces[:, 2]]
    return np.where((b == c) & (a != b), b, a)


def watershed(
    graph: MeshGraph, height: NDArray[np.float64], threshold: float = 0.0, slope: float = 10.0
) -> NDArray[np.int64]:
    """Vertex labels from minima detection and plateau erosion, (n,) int 0..k-1."""
    height = np.asarray(height, dtype=np.float64)
    if height.shape != (len(graph.vertices),) or not np.all(np.isfinite(height)):
        raise InputError(f"height must be ({len(graph.vertices)},) finite floats")
    seeds = minima(graph, height <= threshold)
    labels = erode_plateaus(graph, seeds, height - threshold, slope)
    return np.unique(labels, return_inverse=True)[1].astype(np.int64)
