"""Segmentation agreement metrics of the Princeton Segmentation Benchmark.

Chen, Golovinskiy, Funkhouser, "A Benchmark for 3D Mesh Segmentation", SIGGRAPH 2009:
Rand Index error (1 - RI) over pairs of surface points, each face weighted by its area, and
Cut Discrepancy, the mean distance between the cut boundaries of two segmentations divided by
the mean distance of the surface to its centroid. Lower is better for both.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handlegrasp.errors import InputError

__all__ = ["rand_index_error", "cut_discrepancy", "boundary_points", "relabel", "handle_iou"]


def relabel(labels: ArrayLike) -> NDArray[np.int64]:
    """Map arbitrary integer labels to 0..k-1 in order of first appearance.

    Parameters
    ----------
    labels : (n,) int

    Returns
    -------
    (n,) int64, values 0..k-1 with the same partition.
    """
    lab = np.asarray(labels).ravel()
    _, first, inv = np.unique(lab, return_index=True, return_inverse=True)
    order = np.argsort(np.argsort(first))
    return order[inv].astype(np.int64)


def _check_pair(a: ArrayLike, b: ArrayLike, weights: ArrayLike | None) -> tuple:
    a = np.asarray(a).ravel()
    b = np.asarray(b).ravel()
    if a.shape != b.shape or a.size == 0:
        raise InputError(
            "two segmentations must label the same non-empty set of faces, "
            f"got {a.size} and {b.size}"
        )
    if weights is None:
        w = np.ones(a.size)
    else:
        w = np.asarray(weights, dtype=float).ravel()
        if w.shape != a.shape or not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
            raise InputError(
                f"weights must be ({a.size},) finite, non-negative and not all zero; "
                f"got shape {w.shape}"
            )
    return relabel(a), relabel(b), w


def rand_index_error(a: ArrayLike, b: ArrayLike, weights: ArrayLike | None = None) -> float:
    """Rand Index error, 1 - RI, between two face labellings.

    Each face stands for its area (``weights``); the error is the weighted fraction of pairs of
    surface points that one segmentation puts together and the other apart.

    Parameters
    ----------
    a, b : (n,) int
        Labels per face; the label values need not match between ``a`` and ``b``.
    weights : (n,) float, optional
        Face areas; uniform when omitted.

    Returns
    -------
    float in [0, 1); 0 when the two partitions are the same.
    """
    la, lb, w = _check_pair(a, b, weights)
    total = w.sum()
    wa = np.bincount(la, weights=w)
    wb = np.bincount(lb, weights=w)
    joint = np.unique(la * (lb.max() + 1) + lb, return_inverse=True)[1]
    wab = np.bincount(joint, weights=w)
    disagree = (wa**2).sum() + (wb**2).sum() - 2.0 * (wab**2).sum()
    return float(max(disagree, 0.0) / total**2)


def boundary_points(faces: NDArray, vertices: NDArray, labels: ArrayLike) -> NDArray[np.float64]:
    """Midpoints of the mesh edges whose two faces carry different labels.

    Parameters
    ----------
    faces : (m, 3) int
    vertices : (n, 3) float
    labels : (m,) int

    Returns
    -------
    (b, 3) float, possibly empty.
    """
    from handlegrasp.segmentation.adjacency import face_adjacency

    lab = np.asarray(labels).ravel()
    pairs, edges = face_adjacency(faces)
    cut = lab[pairs[:, 0]] != lab[pairs[:, 1]]
    e = edges[cut]
    return 0.5 * (vertices[e[:, 0]] + vertices[e[:, 1]])


def cut_discrepancy(vertices: ArrayLike, faces: ArrayLike, a: ArrayLike, b: ArrayLike) -> float:
    """Cut Discrepancy between two face labellings of one mesh.

    The mean distance from the cuts of ``a`` to the nearest cut of ``b`` plus the same from
    ``b`` to ``a``, divided by the mean distance of the vertices to their centroid. Distances
    are Euclidean (the benchmark's are geodesic along the surface; on the short distances
    between nearby cuts they nearly agree).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    a, b : (m,) int

    Returns
    -------
    float >= 0; 0 when neither has a cut; ``nan`` when exactly one has none.
    """
    from scipy.spatial import cKDTree

    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    la, lb, _ = _check_pair(a, b, None)
    if la.size != len(f):
        raise InputError(f"labels must have one entry per face ({len(f)}), got {la.size}")
    pa = boundary_points(f, v, la)
    pb = boundary_points(f, v, lb)
    if len(pa) == 0 and len(pb) == 0:
        return 0.0
    if len(pa) == 0 or len(pb) == 0:
        return float("nan")
    radius = float(np.linalg.norm(v - v.mean(axis=0), axis=1).mean())
    dab = cKDTree(pb).query(pa)[0].mean()
    dba = cKDTree(pa).query(pb)[0].mean()
    return float((dab + dba) / radius)


def handle_iou(labels: ArrayLike, part: ArrayLike, weights: ArrayLike | None = None) -> float:
    """Best intersection over union of one true part with any single segment.

    Parameters
    ----------
    labels : (n,) int
        Segment label per face.
    part : (n,) bool
        The faces of the true part (a handle, say).
    weights : (n,) float, optional
        Face areas; uniform when omitted.

    Returns
    -------
    float in [0, 1]; 1 when one segment is exactly the part.
    """
    lab, _, w = _check_pair(labels, np.zeros(np.size(labels), dtype=np.int64), weights)
    mask = np.asarray(part, dtype=bool).ravel()
    if mask.shape != lab.shape or not mask.any():
        raise InputError(
            f"part must be a ({lab.size},) bool mask with at least one face, got {mask.shape}"
        )
    inside = np.bincount(lab[mask], weights=w[mask], minlength=lab.max() + 1)
    size = np.bincount(lab, weights=w)
    union = size + w[mask].sum() - inside
    return float((inside / union).max())
