"""Where on a part the fingers go: away from the seams where it joins the rest of the object.

A segment's border is where the segmentation cut, so its faces next to the border are the least
certain to belong to it: the last millimetres of a mug's handle are often the body's wall. A
fingertip there also presses against the joint, not the grip. :func:`interior_faces` keeps the
faces of a part whose centres lie at least a margin (the fingertip radius) from every vertex the
part shares with another part, and the pipeline plans on them first, falling back to the whole
part when too little is left or no grasp closes there.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import trimesh

__all__ = ["MIN_INTERIOR_SHARE", "MIN_SEAM_SHARE", "WIDENING", "SLABS", "interior_faces", "seams",
           "slim_stretch"]

# Below half the part's area left, the seams are most of the part (a short stub, a part cut
# into strips): the interior is no longer the grip, so the whole part is used.
MIN_INTERIOR_SHARE = 0.5

# A seam shorter than this share of the part's whole border is a sliver of the cut, not a place
# where the part is attached.
MIN_SEAM_SHARE = 0.1
# A tool's head or blade is two to four times as wide as its handle (a hammer's head, a
# wrench's jaws, a spatula's blade); a handle's own taper stays well under half again as wide.
WIDENING = 1.5
SLABS = 32  # the part's length is cut into this many slabs across its axis


def interior_faces(mesh: trimesh.Trimesh, faces: np.ndarray, margin: float) -> np.ndarray | None:
    """The faces of a part at least ``margin`` from its border with the rest of the mesh.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The whole object.
    faces : (m,) int
        The part's face indices.
    margin : float
        Distance in mesh units (the fingertip radius): a face is kept when its centre is at
        least this far from every vertex the part shares with faces outside it.

    Returns
    -------
    (k,) int or None
        The kept faces, a subset of ``faces`` in their order; None when the part has no border
        (it is the whole object), ``margin`` is not positive, or the kept faces hold less than
        :data:`MIN_INTERIOR_SHARE` of the part's area.
    """
    from scipy.spatial import cKDTree

    faces = np.asarray(faces, dtype=np.int64)
    if not margin > 0 or len(faces) == 0:
        return None
    inside = np.zeros(len(mesh.faces), dtype=bool)
    inside[faces] = True
    tri = np.asarray(mesh.faces)
    border = np.intersect1d(np.unique(tri[inside]), np.unique(tri[~inside]))
    if len(border) == 0:
        return None
    distance, _ = cKDTree(np.asarray(mesh.vertices)[border]).query(mesh.triangles_center[faces])
    keep = faces[distance >= margin]
    area = np.asarray(mesh.area_faces)
    if area[keep].sum() < MIN_INTERIOR_SHARE * area[faces].sum():
        return None
    return keep


def slim_stretch(mesh: trimesh.Trimesh, faces: np.ndarray, margin: float) -> np.ndarray | None:
    """The faces of a part along its slim stretch: a hand holds a handle where it is narrow,
    not where the object widens into a head, jaws or a blade.

    The object is cut across the part's long axis (the largest principal direction of its
    faces) into :data:`SLABS` slabs over the part's length. A slab is wide when the object's
    section there spans more than :data:`WIDENING` times the part's typical section (the
    area-weighted median over its faces), across either of the two other directions. Faces
    within ``margin`` of a wide slab along the axis are dropped, so a fingertip does not sit
    on the flare either. A curved part (a mug's loop) whose every slab crosses the body is
    wide nowhere relative to itself, and is kept whole.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The whole object.
    faces : (m,) int
        The part's face indices.
    margin : float
        Distance along the axis (mesh units, the fingertip radius) kept clear of a wide slab.

    Returns
    -------
    (k,) int or None
        The kept faces, a subset of ``faces`` in their order; None when no face is dropped or
        the kept faces hold less than :data:`MIN_INTERIOR_SHARE` of the part's area.
    """
    faces = np.asarray(faces, dtype=np.int64)
    if len(faces) < 3:
        return None
    area = np.asarray(mesh.area_faces)[faces]
    centres = np.asarray(mesh.triangles_center)[faces]
    w = area / max(float(area.sum()), np.finfo(float).tiny)
    d = centres - w @ centres
    axes = np.linalg.eigh((d * w[:, None]).T @ d)[1][:, ::-1]  # columns: long axis first
    t = d @ axes[:, 0]
    lo, hi = float(t.min()), float(t.max())
    if not hi > lo:
        return None
    points = np.concatenate([np.asarray(mesh.vertices), np.asarray(mesh.triangles_center)])
    local = (points - w @ centres) @ axes
    inside = (local[:, 0] >= lo) & (local[:, 0] <= hi)
    slab = np.minimum(((local[inside, 0] - lo) / (hi - lo) * SLABS).astype(np.int64), SLABS - 1)
    low = np.full((SLABS, 2), np.inf)
    high = np.full((SLABS, 2), -np.inf)
    np.minimum.at(low, slab, local[inside, 1:])
    np.maximum.at(high, slab, local[inside, 1:])
    span = np.where(np.isfinite(low), high - low, np.nan)  # (SLABS, 2), NaN: an empty slab
    own = np.minimum(((t - lo) / (hi - lo) * SLABS).astype(np.int64), SLABS - 1)
    typical = [_weighted_median(span[own, i], area) for i in range(2)]
    wide = np.zeros(SLABS, dtype=bool)
    for i in range(2):
        with np.errstate(invalid="ignore"):
            wide |= span[:, i] > WIDENING * typical[i]
    if not wide.any():
        return None
    # a face is near a wide slab when any point of it (a contact may land anywhere on it) is
    # within the margin of the slab
    start = lo + np.flatnonzero(wide) * (hi - lo) / SLABS
    span_t = (np.asarray(mesh.vertices)[np.asarray(mesh.faces)[faces]] - w @ centres) @ axes[:, 0]
    first, last = span_t.min(axis=1), span_t.max(axis=1)
    near = ((last[:, None] > start[None, :] - margin)
            & (first[:, None] < start[None, :] + (hi - lo) / SLABS + margin)).any(axis=1)
    keep = faces[~near]
    if len(keep) == len(faces) or area[~near].sum() < MIN_INTERIOR_SHARE * area.sum():
        return None
    return keep


def _weighted_median(values: np.ndarray, weights: np.ndarray) -> float:
    """The weighted median of the finite ``values`` (m,), NaN when there is none."""
    ok = np.isfinite(values)
    if not ok.any():
        return float("nan")
    order = np.argsort(values[ok])
    cumulative = np.cumsum(weights[ok][order])
    return float(values[ok][order][np.searchsorted(cumulative, 0.5 * cumulative[-1])])


def seams(mesh: trimesh.Trimesh, faces: np.ndarray, min_share: float = MIN_SEAM_SHARE) -> int:
    """How many separate seams join a part to the rest of the object.

    A handle attached at one end (a hammer's shaft, a pan's handle) has one; a loop or arch
    attached at both ends (a mug's or a bucket's handle) has two. A seam is a connected set of
    the edges between a face of the part and a face outside it (the part's border edges whose
    ends both lie on faces outside it). Only the part's largest connected piece (by area,
    joined through shared vertices) counts, so crumbs the segmentation left elsewhere add no seam;
    seams shorter than ``min_share`` of that piece's border are not counted.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The whole object.
    faces : (m,) int
        The part's face indices.
    min_share : float
        Least share of the border's length a seam must have.

    Returns
    -------
    int
        0 when the part is the whole object (or no edge is shared with the rest).
    """
    from handlegrasp.borders import border_edges, edge_curves, vertex_pieces

    faces = np.unique(np.asarray(faces, dtype=np.int64))
    if len(faces) == 0:
        return 0
    # pieces joined through shared vertices (:mod:`handlegrasp.borders`): trimesh's face
    # adjacency leaves non-manifold edges out (the YCB mug's handle is 68% one edge-connected
    # piece, and none of its seam edges is in the adjacency)
    all_tri = np.asarray(mesh.faces)
    _, piece = vertex_pieces(mesh, faces)
    area = np.bincount(piece, weights=np.asarray(mesh.area_faces)[faces])
    main = piece == np.argmax(area)
    outside = np.ones(len(all_tri), dtype=bool)
    outside[faces[main]] = False
    if not outside.any():
        return 0
    touches_rest = np.zeros(len(mesh.vertices), dtype=bool)
    touches_rest[all_tri[outside].ravel()] = True
    # the piece's border edges (used by one of its faces) whose ends both touch the rest
    border = border_edges(mesh, faces[main])
    edges = border[touches_rest[border[:, 0]] & touches_rest[border[:, 1]]]
    if len(edges) == 0:
        return 0
    _, per_seam = edge_curves(mesh, edges)
    return int(np.count_nonzero(per_seam >= min_share * per_seam.sum()))
