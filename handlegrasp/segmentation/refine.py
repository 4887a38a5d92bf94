"""Refinement of a coarse mesh for segmentation, and the way back to its faces.

Curvature is measured over a heat kernel of a fixed surface radius (a fraction of the object's
size, :mod:`handlegrasp.segmentation.curvature`). On a low-poly mesh whose edges are longer than
that radius the kernel spans no neighbour at all: the estimate falls back to single vertices,
where every crease of the coarse mesh reads as a boundary (or nothing does), and the watershed
has too few vertices to place a cut between two parts. Splitting the long edges until none is
longer than a set length gives the kernel vertices to average over, without changing the
surface (midpoints lie on the original faces).

:func:`refine` splits every edge longer than ``max_edge`` at its midpoint, all at once, and
re-triangulates each face by how many of its edges were split (one: two triangles; two: three,
the quadrilateral cut along its shorter diagonal; three: four). An edge is split in every face
that uses it, so the result has no T-junctions (a mesh with edges shared by more than two faces
stays as connected as it was). Rounds repeat until no edge is too long. Every child face keeps
its parent's winding and records its parent; :func:`to_parent_labels` gives each original face
the label that covers most of its children's area.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from handlegrasp.errors import InputError

__all__ = ["refine", "to_parent_labels", "MAX_ROUNDS"]

#: at most this many rounds of splitting; each round about halves the longest edge, so this
#: brings an edge as long as the object (2^12 = 4096 times the target) down to the target
MAX_ROUNDS = 12


def _split_faces(
    faces: NDArray[np.int64], mid: NDArray[np.int64], vertices: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """One round: faces (m, 3) with per-slot midpoint vertex (m, 3) (-1: slot not split).

    Slot ``s`` is the edge from corner ``s`` to corner ``s + 1``. Returns the new faces (m', 3)
    and the index (m',) of the face each came from.
    """
    split = mid >= 0
    count = split.sum(axis=1)
    # Rotate every face so its pattern is canonical: one split on slot 0, two splits with the
    # unsplit edge on slot 2.
    rot = np.zeros(len(faces), dtype=np.int64)
    one, two = count == 1, count == 2
    rot[one] = np.argmax(split[one], axis=1)
    rot[two] = (np.argmin(split[two], axis=1) + 1) % 3
    idx = (np.arange(3)[None, :] + rot[:, None]) % 3
    c = np.take_along_axis(faces, idx, axis=1)
    mm = np.take_along_axis(mid, idx, axis=1)
    c0, c1, c2 = c[:, 0], c[:, 1], c[:, 2]
    m0, m1, m2 = mm[:, 0], mm[:, 1], mm[:, 2]
    out, parent = [], []

    def emit(mask: NDArray[np.bool_], *tris: tuple[NDArray[np.int64], ...]) -> None:
        rows = np.flatnonzero(mask)
        for a, b, d in tris:
            out.append(np.stack([a[rows], b[rows], d[rows]], axis=1))
            parent.append(rows)

    emit(count == 0, (c0, c1, c2))
    emit(one, (c0, m0, c2), (m0, c1, c2))
    # Two splits: the corner triangle at c1, then the quadrilateral c0 m0 m1 c2 along its
    # shorter diagonal (c0-m1 unless m0-c2 is strictly shorter: a fixed rule, deterministic).
    v = vertices
    safe0, safe1 = np.where(two, m0, c0), np.where(two, m1, c0)
    d_c0m1 = np.linalg.norm(v[c0] - v[safe1], axis=1)
    d_m0c2 = np.linalg.norm(v[safe0] - v[c2], axis=1)
    via_c0 = two & (d_c0m1 <= d_m0c2)
    via_m0 = two & ~(d_c0m1 <= d_m0c2)
    emit(two, (m0, c1, m1))
    emit(via_c0, (c0, m0, m1), (c0, m1, c2))
    emit(via_m0, (c0, m0, c2), (m0, m1, c2))
    emit(count == 3, (c0, m0, m2), (m0, c1, m1), (m2, m1, c2), (m0, m1, m2))
    new = np.concatenate(out)
    src = np.concatenate(parent)
    order = np.argsort(src, kind="stable")  # children in their parents' order
    return new[order], src[order]


def refine(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], max_edge: float, max_faces: int
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Split edges longer than ``max_edge`` until none is, or the next round would pass
    ``max_faces`` faces.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int, welded (an edge is the same pair of vertex indices in every face)
    max_edge : longest edge to leave, in mesh units, > 0
    max_faces : face budget; refinement stops before a round that would exceed it

    Returns
    -------
    vertices : (n', 3) float, the input's first, then the midpoints
    faces : (m', 3) int
    parent : (m',) int, the input face each face lies on
    """
    if not np.isfinite(max_edge) or max_edge <= 0:
        raise InputError(f"max_edge must be a positive length, got {max_edge}")
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    parent = np.arange(len(f), dtype=np.int64)
    for _ in range(MAX_ROUNDS):
        half = np.stack([f, f[:, [1, 2, 0]]], axis=2).reshape(-1, 2)  # slot-major per face
        key = np.sort(half, axis=1)
        edges, inverse = np.unique(key, axis=0, return_inverse=True)
        inverse = inverse.ravel()
        length = np.linalg.norm(v[edges[:, 0]] - v[edges[:, 1]], axis=1)
        long = length > max_edge
        if not long.any():
            break
        split_slots = long[inverse].reshape(-1, 3).sum(axis=1)
        grows = np.array([0, 1, 2, 3])[split_slots].sum()
        if len(f) + grows > max_faces:
            break
        new_index = np.full(len(edges), -1, dtype=np.int64)
        new_index[long] = len(v) + np.arange(int(long.sum()))
        v = np.concatenate([v, 0.5 * (v[edges[long, 0]] + v[edges[long, 1]])])
        f, src = _split_faces(f, new_index[inverse].reshape(-1, 3), v)
        parent = parent[src]
    return v, f, parent


def to_parent_labels(
    parent: NDArray[np.int64], labels: NDArray[np.int64], areas: NDArray[np.float64], m: int
) -> NDArray[np.int64]:
    """Each of ``m`` original faces takes the label covering most of its children's area.

    Parameters
    ----------
    parent : (m',) int, the original face of each child, every one of 0..m-1 present
    labels : (m',) int, >= 0, the children's labels
    areas : (m',) float, the children's areas
    m : number of original faces

    Returns
    -------
    (m,) int; on a tie (a face of zero area, say) the smallest label.
    """
    if parent.shape != labels.shape or parent.shape != areas.shape:
        raise InputError("parent, labels and areas must have one entry per child face")
    k = int(labels.max(initial=0)) + 1
    key, inverse = np.unique(parent * k + labels, return_inverse=True)
    area = np.bincount(inverse.ravel(), weights=areas)
    face, label = np.divmod(key, k)
    # Per face: largest area first, then the smaller label.
    order = np.lexsort((label, -area, face))
    face, label = face[order], label[order]
    first = np.r_[True, face[1:] != face[:-1]]
    out = np.full(m, -1, dtype=np.int64)
    out[face[first]] = label[first]
    if (out < 0).any():
        raise InputError("every original face needs at least one child")
    return out
