"""The unseen back of a thin part of a single view: its observed faces pushed away from the
camera, a slab.

A depth camera seen from one side measures no thickness of a part thinner than its noise (a
fork's handle, a knife's blade, a spoon's bowl seen face on): the superquadric fitted to such a
part is a sheet on its observed face (its back within a millimetre of its front), so
:mod:`handlegrasp.view_completion`, which keeps only fitted faces that lie a margin behind the
observed surface, keeps none of it, and with every observed normal facing the camera no pinch
across the part exists. The part's true thickness is unknown, but its back is certainly
behind it along the camera's rays and inside its silhouette (the rays round it saw nothing).
So the back is guessed as the part's observed faces moved along their rays, away from the
camera, by :data:`THIN_BACK` margins (a slab of the observed extent), wound to face away. A
guessed contact's finger closes along its line until it touches (the trial protocol's guessed
fingers), so the guess need not be the true thickness, only behind the front.

A part is thin when the facing-away faces of its fitted model that lie on the camera's rays
through the observed surface lie, in the median, less than :data:`THIN_BACK` margins behind it
(:func:`back_gap`), or when it has no model (too flat for one: the span test). A flat face of a
bulky object (a box's or a can's side seen face on) is fitted by a sheet too, and a slab's back
inside such an object is no place for a finger (its finger finds no clear start behind it), so
``plan_grasp`` offers the slabs only when no grasp closes on the parts' fitted unseen sides
(measured: with slabs first, a can and a pitcher lost a held grasp each, to
``penetration_at_start``).
"""

from __future__ import annotations

import numpy as np
import trimesh

__all__ = ["THIN_BACK", "back_gap", "slab_back"]

#: The guessed thickness of a thin part, in the completion's margin length (the fingertip
#: radius): twice :data:`handlegrasp.view_completion.BEHIND_MARGIN`, so the back is told apart
#: from the fit's copy of the observed side with room to spare.
THIN_BACK = 0.5


def back_gap(candidate: trimesh.Trimesh, depth: np.ndarray, camera: np.ndarray) -> float:
    """The median distance (along the camera's rays) by which ``candidate``'s (a closed mesh's)
    faces facing away from ``camera`` (3,) lie behind the observed surface, given ``depth``
    (F,): the observed distance on each face centre's ray (inf: the ray saw nothing); nan when
    no facing-away face lies on a ray that saw the surface."""
    centres = np.asarray(candidate.triangles_center, dtype=float)
    ray = centres - camera
    away = np.einsum("ij,ij->i", np.asarray(candidate.face_normals, dtype=float), ray) > 0
    use = away & np.isfinite(depth)
    if not use.any():
        return float("nan")
    return float(np.median(np.linalg.norm(ray[use], axis=1) - depth[use]))


def slab_back(observed: trimesh.Trimesh, faces: np.ndarray, camera: np.ndarray,
              thickness: float) -> tuple[np.ndarray, np.ndarray]:
    """The back of the slab of the observed ``faces`` (m,) of ``observed`` (wound towards
    ``camera`` (3,)), ``thickness`` behind them along the rays from the camera.

    Returns
    -------
    vertices : (k, 3) float
        The faces' vertices, each moved ``thickness`` further from the camera along its ray.
    faces : (m, 3) int
        Indices into ``vertices``, wound the other way (facing away from the camera).
    """
    tri = np.asarray(observed.faces, dtype=np.int64)[np.asarray(faces, dtype=np.int64)]
    used, inverse = np.unique(tri, return_inverse=True)
    points = np.asarray(observed.vertices, dtype=float)[used]
    ray = points - camera
    ray /= np.maximum(np.linalg.norm(ray, axis=1), 1e-300)[:, None]
    back = points + thickness * ray
    return back, inverse.reshape(-1, 3)[:, ::-1].copy()

