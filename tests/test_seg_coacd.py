"""method="coacd": convex parts in a child process, mapped to faces and merged into parts."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp.decomposition import DecompositionError
from handlegrasp.errors import InputError
from handlegrasp.segmentation import handle_iou, segment
from handlegrasp.segmentation.coacd_parts import assign_to_hulls, cluster_simplify, simplify
from handlegrasp.synth import make_object

# Same goal as the watershed: the handle is one segment with area IoU >= 0.8.
HANDLE_IOU = 0.8
# Vertex clustering keeps the shape: the bounding box moves by at most about one grid cell.
SIMPLIFY_BOX_TOL = 0.05


@pytest.mark.slow
def test_mug_handle_is_one_coacd_segment() -> None:
    obj = make_object("mug", 40)
    labels = segment(obj.mesh, method="coacd")
    assert labels.shape == (len(obj.mesh.faces),)
    assert 2 <= labels.max() + 1 <= 4
    assert handle_iou(labels, obj.face_labels == obj.handle, obj.mesh.area_faces) >= HANDLE_IOU


def test_time_limit_is_enforced() -> None:
    mesh = trimesh.creation.icosphere(3)
    with pytest.raises(DecompositionError, match="longer than"):
        segment(mesh, method="coacd", timeout=0.01)


def test_bad_coacd_options_are_refused() -> None:
    for opts in ({"threshold": 0.0}, {"max_faces": 10}, {"timeout": -1.0}, {"max_parts": 0}):
        with pytest.raises(InputError):
            segment(trimesh.creation.icosphere(1), method="coacd", **opts)


def test_cluster_simplify_reduces_and_keeps_the_shape() -> None:
    mesh = trimesh.creation.icosphere(5)  # 20480 faces
    v, f = cluster_simplify(mesh.vertices, mesh.faces, 2000)
    assert 200 < len(f) <= 2000
    assert np.allclose(v.min(axis=0), mesh.bounds[0], atol=SIMPLIFY_BOX_TOL * 2)
    assert np.allclose(v.max(axis=0), mesh.bounds[1], atol=SIMPLIFY_BOX_TOL * 2)
    same_v, same_f = cluster_simplify(mesh.vertices, mesh.faces, 10**6)
    assert same_f is mesh.faces or np.array_equal(same_f, mesh.faces)


def test_simplify_keeps_a_closed_mesh_closed() -> None:
    mesh = trimesh.creation.icosphere(5)
    v, f = simplify(mesh.vertices, mesh.faces, 2000)
    small = trimesh.Trimesh(v, f, process=False)
    assert 100 < len(f) <= 2000 and small.is_watertight
    assert small.volume == pytest.approx(mesh.volume, rel=SIMPLIFY_BOX_TOL)
    # An open mesh cannot go through manifold3d: vertex clustering takes it.
    half = mesh.submesh([np.flatnonzero(mesh.triangles_center[:, 2] > 0)], append=True)
    v, f = simplify(half.vertices, half.faces, 1000)
    assert 50 < len(f) <= 1000


def test_points_go_to_the_hull_they_are_inside() -> None:
    a = trimesh.creation.box((1, 1, 1))
    b = trimesh.creation.box((1, 1, 1))
    b.apply_translation([2.0, 0, 0])
    hulls = [(a.vertices, a.faces), (b.vertices, b.faces)]
    points = np.array([[0.0, 0, 0], [2.1, 0.2, 0], [0.9, 0, 0], [1.2, 0, 0]])
    assert assign_to_hulls(points, hulls).tolist() == [0, 1, 0, 1]
