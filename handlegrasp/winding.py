"""Consistent face winding: :func:`fix_winding`, trimesh's ``repair.fix_winding`` without its
per-pair numpy calls.

trimesh walks the face-adjacency graph breadth first and, for every pair (parent, child) it
crosses, finds the edge the two faces share with ``faces_to_edges`` and ``group_rows`` on the
two faces, flipping the child when that edge runs the same way in both. Those two calls per
pair are most of ``plan_grasp``'s load time on a scan that is not consistently wound. Whether
the shared edge runs the same way in the two *input* faces is a property of the pair, computed
here for every adjacent pair at once; along the same walk (the same ``networkx`` traversal, so
the same start faces and the same tree) the child is flipped exactly when its parent's flip
and that property differ, which is what trimesh decides pair by pair. So the faces come out
identical (``tests/test_winding.py`` compares the two). A mesh with a degenerate or duplicated
face (two faces then share more than one edge, and trimesh's answer depends on which it finds
first) goes to trimesh's function itself; :func:`handlegrasp.mesh.load_mesh` drops those faces
before it fixes the winding.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import trimesh

__all__ = ["same_direction", "fix_winding"]


def same_direction(faces: np.ndarray, pairs: np.ndarray, shared: np.ndarray) -> np.ndarray:
    """Whether each pair of faces runs its shared edge the same way.

    Parameters
    ----------
    faces : (m, 3) int
        Vertex indices of the faces.
    pairs : (p, 2) int
        Adjacent faces (``mesh.face_adjacency``).
    shared : (p, 2) int
        The two vertices of the edge each pair shares (``mesh.face_adjacency_edges``).

    Returns
    -------
    (p,) bool
        True where the edge is ``u -> v`` in both faces or ``v -> u`` in both: the two are
        wound inconsistently, and one must be flipped.
    """
    def forward(face: np.ndarray) -> np.ndarray:  # does face (p, 3) hold the edge u -> v?
        u, v = shared[:, 0:1], shared[:, 1:2]
        return ((face == u) & (np.roll(face, -1, axis=1) == v)).any(axis=1)

    return forward(faces[pairs[:, 0]]) == forward(faces[pairs[:, 1]])


def _simple(faces: np.ndarray) -> bool:
    """Whether no face of (m, 3) ``faces`` repeats a vertex and no two use the same three: then
    two adjacent faces share exactly one edge."""
    repeated = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) \
        | (faces[:, 2] == faces[:, 0])
    return not repeated.any() and len(np.unique(np.sort(faces, axis=1), axis=0)) == len(faces)


def fix_winding(mesh: trimesh.Trimesh) -> None:
    """Make the winding of adjacent faces consistent, in place, as trimesh's
    ``repair.fix_winding`` does (same traversal, same flips); nothing when it already is."""
    import networkx as nx

    if mesh.is_winding_consistent:
        return
    faces = mesh.faces.view(np.ndarray).copy()
    if not _simple(faces):  # a pair may share more than one edge: trimesh's own choice of edge
        import trimesh

        trimesh.repair.fix_winding(mesh)
        return
    pairs = np.asarray(mesh.face_adjacency)
    same = same_direction(faces, pairs, np.asarray(mesh.face_adjacency_edges))
    parity = dict(zip(map(tuple, pairs.tolist()), same.tolist(), strict=True))
    parity.update({(b, a): s for (a, b), s in list(parity.items())})
    flip = np.zeros(len(faces), dtype=bool)
    graph = nx.from_edgelist(pairs)
    for component in nx.connected_components(graph):
        sub = graph.subgraph(component)
        for parent, child in nx.bfs_edges(sub, next(iter(sub.nodes()))):
            flip[child] = flip[parent] ^ parity[(parent, child)]
    if flip.any():
        faces[flip] = faces[flip][:, ::-1]
        mesh.faces = faces
