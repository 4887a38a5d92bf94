"""Fingers go on a part's interior: faces at least a margin from its seams with the rest."""

from __future__ import annotations

import numpy as np
import trimesh

from handlegrasp.region import MIN_INTERIOR_SHARE, interior_faces
from handlegrasp.synth import make_object


def _border(mesh: trimesh.Trimesh, faces: np.ndarray) -> np.ndarray:
    inside = np.zeros(len(mesh.faces), dtype=bool)
    inside[faces] = True
    return np.intersect1d(np.unique(mesh.faces[inside]), np.unique(mesh.faces[~inside]))


def test_the_interior_of_a_mug_handle_keeps_clear_of_its_seams() -> None:
    obj = make_object("mug", 0)
    handle = obj.part_faces(obj.handle)
    margin = 0.004  # metres: a fingertip's radius on a mug of about 10 cm
    kept = interior_faces(obj.mesh, handle, margin)
    assert kept is not None and set(kept) < set(handle)
    seam = obj.mesh.vertices[_border(obj.mesh, handle)]
    gap = np.linalg.norm(obj.mesh.triangles_center[kept][:, None] - seam[None], axis=2).min()
    assert gap >= margin
    area = obj.mesh.area_faces
    assert area[kept].sum() >= MIN_INTERIOR_SHARE * area[handle].sum()


def test_no_interior_without_a_seam_a_margin_or_enough_area() -> None:
    obj = make_object("mug", 0)
    everything = np.arange(len(obj.mesh.faces))
    assert interior_faces(obj.mesh, everything, 0.004) is None  # the whole object: no seam
    assert interior_faces(obj.mesh, obj.part_faces(1), 0.0) is None
    assert interior_faces(obj.mesh, obj.part_faces(1), 1.0) is None  # the margin eats it all
