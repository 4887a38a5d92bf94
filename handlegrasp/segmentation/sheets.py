"""The surface of a mesh as manifold sheets, for measuring curvature on it.

Vertex clustering (the bench's simplification) snaps the two sides of a wall thinner than its
grid cell onto the same vertices: a mug's wall or a spatula's blade becomes edges shared by
three to six faces, doubled faces, and faces whose windings disagree across an edge. The angle
deficit at such a vertex sums the corners of several sheets (the deficit of a clustered YCB
mug adds up to about -250 x 4 pi instead of 4 pi times its Euler characteristic), and a
heat kernel there diffuses from one side of the wall to the other, so nearly every vertex reads
as a strong saddle and the watershed finds one region.

:func:`manifold_sheets` undoes that for the curvature estimate only. It keeps one face of each
set of faces on the same three vertices; joins two faces across an edge they share when they
run along it in opposite directions (consistent windings) and, on an edge of more than two
faces, when they also do not fold back onto each other (normals less than ``FOLD`` apart) and
each is the other's best-aligned such partner; and, at the ends of the edges it leaves cut,
gives each fan of joined faces around a vertex its own copy of the vertex. Every face keeps its
winding. So the two sides of a snapped wall come apart, while a handle that meets its body
along a non-manifold crease mostly stays joined to it (cutting there would hide the concave
crease the segmentation needs). A cut edge is a border, whose curvature
:func:`handlegrasp.segmentation.curvature.angle_deficit` leaves unknown (0).

A mesh with no edge to cut (every edge a seam or a border) and no doubled face is returned as
it is, so its segmentation does not change; two fans that only touch at a vertex (where two
holes meet, say) are left joined there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse import csgraph

from handlegrasp.errors import InputError
from handlegrasp.segmentation.adjacency import MeshGraph
from handlegrasp.tolerances import DIVISION_FLOOR

__all__ = ["Sheets", "manifold_sheets", "FOLD"]

#: two faces on an edge of more than two faces belong to one sheet only if their normals meet
#: at less than this (radians): beyond it the surface folds back onto itself, as the two sides
#: of a wall snapped together do (normals nearly opposite); a body and a handle meeting at a
#: crease (normals up to about a right angle apart) stay one surface
FOLD = np.deg2rad(120.0)


@dataclass(frozen=True)
class Sheets:
    """A mesh graph cut into manifold sheets, and the way back to the graph it came from.

    Attributes
    ----------
    graph : the sheets, (n', 3) vertices and (m', 3) faces; ``graph.diagonal`` is the
        original's, so a radius relative to it means the same length
    vertex : (n',) int, the original vertex each sheet vertex is a copy of
    face : (m',) int, the original face each sheet face is
    """

    graph: MeshGraph
    vertex: NDArray[np.int64]
    face: NDArray[np.int64]

    def to_vertices(self, values: NDArray[np.float64], n: int) -> NDArray[np.float64]:
        """Carry a sheet-vertex field (n',) to the ``n`` original vertices, (n,).

        Each vertex gets the area-weighted mean of its copies (the plain mean where they have
        no area); a vertex with no copy (used only by dropped faces) gets 0.
        """
        x = np.asarray(values, dtype=np.float64)
        if x.shape != self.vertex.shape:
            raise InputError(f"values must be ({len(self.vertex)},), got shape {x.shape}")
        w = self.graph.vertex_areas
        w = np.where(w > 0, w, DIVISION_FLOOR)
        total = np.bincount(self.vertex, weights=w * x, minlength=n)
        weight = np.bincount(self.vertex, weights=w, minlength=n)
        return np.divide(total, weight, out=np.zeros(n), where=weight > 0)

    @property
    def is_identity(self) -> bool:
        """True when the sheets are the original graph itself (nothing was cut or dropped)."""
        return len(self.vertex) == len(self.graph.vertices) and bool(
            np.array_equal(self.vertex, np.arange(len(self.vertex)))
        ) and bool(np.array_equal(self.face, np.arange(len(self.face))))


def _kept_faces(faces: NDArray[np.int64]) -> NDArray[np.int64]:
    """Indices (k,) of the faces with three distinct vertices, the first of each vertex set."""
    f = np.sort(faces, axis=1)
    proper = np.flatnonzero((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]))
    _, first = np.unique(f[proper], axis=0, return_index=True)
    return proper[np.sort(first)]


def _seam_corners(
    faces: NDArray[np.int64], normals: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Pairs of face corners (3 * face + slot) that one fan joins, (s,) and (s,), and the
    vertices (c,) at the ends of the edges cut (more than two faces, or two that disagree).

    Two faces that share an edge are joined across it when they run along it in opposite
    directions (consistent windings) and, where the edge has more than two faces, they do not
    fold back onto each other (their unit normals (m, 3) meet at less than ``FOLD``) and each is
    the other's best-aligned such partner, so a joined edge has two faces. Across a joined edge
    the corner at each of its ends in one face is joined with the corner at the same vertex in
    the other.
    """
    start = faces.ravel()  # half-edge 3 * i + s runs from corner s to corner s + 1 of face i
    end = faces[:, [1, 2, 0]].ravel()
    lo, hi = np.minimum(start, end), np.maximum(start, end)
    key = lo * (int(faces.max()) + 1) + hi
    order = np.argsort(key, kind="stable")
    ks = key[order]
    _, first, count = np.unique(ks, return_index=True, return_counts=True)
    group_size = np.repeat(count, count)
    h1_all, h2_all = [], []
    for d in range(1, int(count.max())):  # every pair within an edge's group of half-edges
        i = np.flatnonzero(ks[d:] == ks[:-d])
        h1_all.append(order[i])
        h2_all.append(order[i + d])
    if not h1_all:
        none = np.zeros(0, dtype=np.int64)
        return none, none, none
    h1, h2 = np.concatenate(h1_all), np.concatenate(h2_all)
    size = group_size[np.searchsorted(ks, key[h1], side="left")]
    face1, slot1 = np.divmod(h1, 3)
    face2, slot2 = np.divmod(h2, 3)
    consistent = start[h1] == end[h2]  # opposite directions (then also end[h1] == start[h2])
    dot = np.einsum("ij,ij->i", normals[face1], normals[face2])
    join = consistent & (size == 2)
    cut = np.flatnonzero((size > 2) | ((size == 2) & ~consistent))
    cut_vertices = np.unique(np.concatenate([start[h1[cut]], end[h1[cut]]]))
    # On an edge of more than two faces, a face joins at most one other: its best-aligned
    # consistent, unfolded partner, when that partner's best is it too (mutual best).
    cand = np.flatnonzero(consistent & (size > 2) & (dot > np.cos(FOLD)))
    if len(cand):
        best = np.full(len(start), -1, dtype=np.int64)
        ends = np.concatenate([h1[cand], h2[cand]])
        other = np.concatenate([h2[cand], h1[cand]])
        score = np.concatenate([dot[cand], dot[cand]])
        pick = np.lexsort((other, -score, ends))  # per half-edge: best score, then lowest
        ends, other = ends[pick], other[pick]
        head = np.r_[True, ends[1:] != ends[:-1]]
        best[ends[head]] = other[head]
        join[cand] = (best[h1[cand]] == h2[cand]) & (best[h2[cand]] == h1[cand])
    face1, slot1, face2, slot2 = face1[join], slot1[join], face2[join], slot2[join]
    # Corner at the start of h1 meets the corner at the end of h2, and the other way round.
    a = np.concatenate([3 * face1 + slot1, 3 * face1 + (slot1 + 1) % 3])
    b = np.concatenate([3 * face2 + (slot2 + 1) % 3, 3 * face2 + slot2])
    return a, b, cut_vertices


def manifold_sheets(graph: MeshGraph) -> Sheets:
    """Cut a welded mesh graph into manifold sheets (see the module docstring).

    Parameters
    ----------
    graph : MeshGraph with (n, 3) vertices and (m, 3) faces

    Returns
    -------
    Sheets; ``graph`` itself (with identity maps) when it is already a manifold.
    """
    n, m = len(graph.vertices), len(graph.faces)
    kept = _kept_faces(graph.faces)
    faces = graph.faces[kept]
    a, b, cut_vertices = _seam_corners(faces, graph.face_normals[kept])
    corners = 3 * len(faces)
    link = sp.csr_matrix((np.ones(len(a)), (a, b)), shape=(corners, corners))
    k, fan = csgraph.connected_components(link, directed=False)
    # Only a vertex on a cut edge is split into its fans; elsewhere (two fans touching at a
    # vertex, as a hole next to a hole leaves) the vertex stays one.
    on_cut = np.zeros(n, dtype=bool)
    on_cut[cut_vertices] = True
    corner_vertex = faces.ravel()
    fan = np.where(on_cut[corner_vertex], fan, k + corner_vertex)
    # Number the fans in order of their first corner, so the result does not depend on scipy's
    # component numbering.
    _, first, fan = np.unique(fan, return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    fan = rank[fan.ravel()]
    vertex = np.empty(len(first), dtype=np.int64)
    vertex[fan] = faces.ravel()
    if len(kept) == m and len(vertex) == n and np.array_equal(np.sort(vertex), np.arange(n)):
        return Sheets(graph, np.arange(n, dtype=np.int64), np.arange(m, dtype=np.int64))
    sheets = MeshGraph.from_indexed(
        graph.vertices[vertex], fan.reshape(-1, 3), diagonal=graph.diagonal
    )
    return Sheets(sheets, vertex, kept.astype(np.int64))
