"""Fingers go on a part's interior: faces at least a margin from its seams with the rest."""

from __future__ import annotations

import numpy as np
import trimesh

from handlegrasp.region import MIN_INTERIOR_SHARE, interior_faces, seams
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


def _box_with_handle(both_ends: bool) -> tuple[trimesh.Trimesh, np.ndarray]:
    """A box body with a bar fused to its side: touching it at one end, or bent into a loop
    that touches it at both (a boolean union, so the seams are real shared edges)."""
    body = trimesh.creation.box((0.08, 0.08, 0.10))
    parts = [trimesh.creation.box((0.02, 0.015, 0.015)) for _ in range(3 if both_ends else 1)]
    if both_ends:  # two arms out from the wall, joined by an upright outside it
        parts[0].apply_translation((0.05, 0.0, 0.03))
        parts[1].apply_translation((0.05, 0.0, -0.03))
        parts[2] = trimesh.creation.box((0.015, 0.015, 0.075))
        parts[2].apply_translation((0.0675, 0.0, 0.0))
    else:  # one arm, sticking out
        parts[0] = trimesh.creation.box((0.06, 0.015, 0.015))
        parts[0].apply_translation((0.069, 0.0, 0.0))
    mesh = trimesh.boolean.union([body, *parts], engine="manifold")
    handle = np.flatnonzero(mesh.triangles_center[:, 0] > 0.04 + 1e-6)
    return mesh, handle


def test_a_loop_has_two_seams_and_a_bar_one() -> None:
    loop, loop_faces = _box_with_handle(both_ends=True)
    bar, bar_faces = _box_with_handle(both_ends=False)
    assert seams(loop, loop_faces) == 2
    assert seams(bar, bar_faces) == 1
    assert seams(bar, np.arange(len(bar.faces))) == 0  # the whole object joins nothing


def test_the_synthetic_templates_seams_match_their_handles_shape() -> None:
    for kind, expected in (("mug", 2), ("bucket", 2), ("hammer", 1), ("spoon", 1)):
        obj = make_object(kind, 3, seed=0)
        assert seams(obj.mesh, np.flatnonzero(obj.face_labels == obj.handle)) == expected, kind


def test_a_crumb_of_the_part_elsewhere_adds_no_seam() -> None:
    obj = make_object("mug", 3, seed=0)
    faces = np.flatnonzero(obj.face_labels == obj.handle)
    # one face of the body, on the far side from the handle, joins the part: a crumb of a seam
    rest = np.flatnonzero(obj.face_labels != obj.handle)
    far = rest[np.argmax(np.linalg.norm(obj.mesh.triangles_center[rest]
                                        - obj.mesh.triangles_center[faces].mean(axis=0), axis=1))]
    with_crumb = np.append(faces, far)
    assert seams(obj.mesh, with_crumb, min_share=0.0) == 2
    assert seams(obj.mesh, with_crumb) == 2


def test_seams_are_found_across_non_manifold_edges() -> None:
    # a tin's side between its lid and base, with a fin on every edge of both seams: each seam
    # edge then has three faces and trimesh's face adjacency leaves it out (simplified meshes
    # such as the YCB mug's have many); the seams are still the two circles
    tube = trimesh.creation.cylinder(radius=0.5, height=2.0, sections=32)
    side = np.flatnonzero(np.abs(tube.face_normals[:, 2]) < 0.5)
    rim = _border(tube, side)
    edges = np.sort(tube.edges_unique, axis=1)
    border = edges[np.isin(edges, rim).all(axis=1) & (np.abs(np.diff(
        tube.vertices[edges][:, :, 2], axis=1)[:, 0]) < 1e-9)]
    tips = tube.vertices[border].mean(axis=1) * np.array([1.6, 1.6, 1.0])
    fins = np.column_stack([border, len(tube.vertices) + np.arange(len(border))])
    finned = trimesh.Trimesh(np.vstack([tube.vertices, tips]), np.vstack([tube.faces, fins]),
                             process=False)
    assert len(border) == 64  # 32 edges on each circle
    assert seams(tube, side) == 2
    assert seams(finned, side) == 2
