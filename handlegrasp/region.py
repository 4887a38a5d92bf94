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

__all__ = ["MIN_INTERIOR_SHARE", "interior_faces"]

# Below half the part's area left, the seams are most of the part (a short stub, a part cut
# into strips): the interior is no longer the grip, so the whole part is used.
MIN_INTERIOR_SHARE = 0.5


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
