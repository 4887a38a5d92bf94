"""Borders and pieces of a set of faces: the edge and vertex bookkeeping that the seam count
(:func:`handlegrasp.region.seams`) and the no-handle rule's bridges
(:mod:`handlegrasp.handle.nohandle`) share.

Pieces are joined through shared vertices, not edges: simplified and scanned meshes have
non-manifold edges, which trimesh's face adjacency leaves out, and which would cut one body
into many edge-connected pieces (the YCB mug's body is 588 of them).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import trimesh

__all__ = ["border_edges", "edge_curves", "vertex_pieces"]


def border_edges(mesh: trimesh.Trimesh, faces: np.ndarray) -> np.ndarray:
    """(e, 2) int: the edges (vertex ids, sorted in each row) used by exactly one of ``faces``
    ((m,) int), in ``np.unique``'s order."""
    tri = np.asarray(mesh.faces)[np.asarray(faces, dtype=np.int64)]
    edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    unique, count = np.unique(edges, axis=0, return_counts=True)
    return unique[count == 1]


def edge_curves(mesh: trimesh.Trimesh, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The connected curves of some (e, 2) edges (e >= 1): ``(e,)`` the curve of each edge and
    ``(c,)`` each curve's length, curves numbered as scipy's connected components number them."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nodes, ends = np.unique(edges, return_inverse=True)
    ends = ends.reshape(-1, 2)
    graph = coo_matrix((np.ones(len(edges)), (ends[:, 0], ends[:, 1])),
                       shape=(len(nodes), len(nodes)))
    n_curves, label = connected_components(graph, directed=False)
    vertices = np.asarray(mesh.vertices)
    length = np.linalg.norm(vertices[edges[:, 0]] - vertices[edges[:, 1]], axis=1)
    per_edge = label[ends[:, 0]]
    return per_edge, np.bincount(per_edge, weights=length, minlength=n_curves)


def vertex_pieces(mesh: trimesh.Trimesh, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pieces of ``faces`` ((m,) int) joined through shared vertices: ``(V,)`` the piece of
    each mesh vertex (a vertex none of the faces uses is a piece of its own) and ``(m,)`` the
    piece of each face."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    tri = np.asarray(mesh.faces)[np.asarray(faces, dtype=np.int64)]
    n_v = len(mesh.vertices)
    rows = np.repeat(np.arange(len(tri)), 3) + n_v
    graph = coo_matrix((np.ones(rows.size), (rows, tri.ravel())), shape=(n_v + len(tri),) * 2)
    _, label = connected_components(graph, directed=False)
    return label[:n_v], label[n_v:]
