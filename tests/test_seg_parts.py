"""Welded synthetic objects split at their handle, whatever the resolution, pose and scale."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from trimesh import remesh

from handlegrasp.segmentation import handle_iou, rand_index_error, segment
from handlegrasp.synth import make_novel, make_object

# The goal: the handle comes out as its own segment when one segment covers the true
# handle faces with area IoU >= 0.8.
HANDLE_IOU = 0.8
# The pipeline fits one superquadric per part: a two- or three-part object stays at few parts.
MAX_SEGMENTS = 4
# A mesh and its subdivided copy (each face cut in four) agree to this Rand Index error.
SUBDIVIDED_RI = 0.05
# Turned, moved and scaled: the neighbourhood is relative to a rotation-invariant size, so
# the segmentation barely changes (float differences in the sparse solves only).
POSE_RI = 0.01


def _objects() -> list:
    return [
        make_object("mug", 40),
        make_object("mug", 55),
        make_object("cup", 45),
        make_object("hammer", 40),
        make_object("bucket", 50),
        make_novel("pan", 0),
        make_novel("pitcher", 1),
    ]


@pytest.fixture(scope="module")
def objects() -> list:
    return _objects()


def test_handle_is_its_own_segment(objects: list) -> None:
    for obj in objects:
        labels = segment(obj.mesh)
        iou = handle_iou(labels, obj.face_labels == obj.handle, obj.mesh.area_faces)
        assert iou >= HANDLE_IOU, f"{obj.name}/{obj.spec.variation}: handle IoU {iou:.2f}"
        assert 2 <= labels.max() + 1 <= MAX_SEGMENTS, obj.name


def test_subdivided_copy_agrees(objects: list) -> None:
    for obj in objects[:2]:
        coarse = segment(obj.mesh)
        v, f, index = remesh.subdivide(obj.mesh.vertices, obj.mesh.faces, return_index=True)
        parent = np.empty(len(f), dtype=np.int64)
        for face, children in index.items():
            parent[children] = face
        fine_mesh = trimesh.Trimesh(v, f, process=False)
        fine = segment(fine_mesh)
        err = rand_index_error(coarse[parent], fine, fine_mesh.area_faces)
        assert err <= SUBDIVIDED_RI, f"{obj.name}: {err:.3f}"


def test_pose_and_scale_do_not_change_the_parts(objects: list) -> None:
    obj = objects[0]
    rng = np.random.default_rng(7)
    moved = obj.mesh.copy()
    moved.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
    moved.apply_scale(13.0)
    moved.apply_translation([5.0, -2.0, 1.0])
    err = rand_index_error(segment(obj.mesh), segment(moved), obj.mesh.area_faces)
    assert err <= POSE_RI


def test_max_parts_caps_the_count(objects: list) -> None:
    labels = segment(objects[0].mesh, min_strength=0.0, min_area=0.0, max_parts=1)
    assert labels.max() == 0
