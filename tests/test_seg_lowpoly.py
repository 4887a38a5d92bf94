"""Meshes as they come: low-poly files and vertex-clustered copies still segment into parts.

The segmenter splits edges longer than its neighbourhood allows (segmentation/refine.py) and
measures curvature on the manifold sheets of a clustered mesh (segmentation/sheets.py); labels
stay one per input face, and a fine manifold mesh is segmented exactly as without either step.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from benchmarks.corpora.base import MAX_FACES, simplify
from handlegrasp.assets import bundled_path
from handlegrasp.errors import InputError
from handlegrasp.segmentation import handle_iou, rand_index_error, segment
from handlegrasp.segmentation.adjacency import MeshGraph
from handlegrasp.segmentation.api import (
    REFINE_EDGE,
    WatershedSegmenter,
    boundary_height,
    merge_on_height,
)
from handlegrasp.segmentation.curvature import HeatSmoother, angle_deficit, curvature
from handlegrasp.segmentation.refine import refine, to_parent_labels
from handlegrasp.segmentation.sheets import manifold_sheets
from handlegrasp.segmentation.watershed import vertex_to_face_labels, watershed
from handlegrasp.synth import make_novel, make_object

# The handle is "its own segment" at this area IoU (as tests/test_seg_parts.py and the bench).
HANDLE_IOU = 0.8
# The bundled mug's handle: faces whose centroid lies off its 0.04 m wall (6% of the area).
MUG_WALL_RADIUS = 0.0401
# Clustering a ~3,000-face synthetic mug to this many faces gives a 500-1,000-face mesh.
LOW_FACES = 1000
# A finer build (~25,000 faces) of a synthetic object, clustered like a YCB scan in the bench.
FINE_RESOLUTION = 60
# A synthetic mug built this finely (~11,000 faces) has no edge longer than the refinement's.
FINE_MUG_RESOLUTION = 40
# Splitting edges only adds midpoints on the faces: the area is kept to rounding.
AREA_RTOL = 1e-12
# Same partition under a rigid motion and scale of the input: up to float noise in the
# curvature, which may move a few faces along a cut.
POSE_RI = 0.01
# The scan-like copies of benchmarks/segmentation.py: this share of the faces removed at random.
HOLES_FRACTION = 0.03
# Gauss-Bonnet on the sheets of a closed surface made of two closed sheets: 2 x 4 pi.
GAUSS_BONNET_ATOL = 1e-9


def _truth_on(source: trimesh.Trimesh, truth: np.ndarray, target: trimesh.Trimesh) -> np.ndarray:
    """(F',) bool: the label of the nearest face centroid of ``source`` for each face of
    ``target``."""
    from scipy.spatial import cKDTree

    _, nearest = cKDTree(source.triangles_center).query(target.triangles_center)
    return truth[nearest]


def _old_pipeline(mesh: trimesh.Trimesh) -> np.ndarray:
    """The watershed as it ran before refinement and sheets: curvature on the welded graph."""
    s = WatershedSegmenter()
    g = MeshGraph.from_mesh(mesh)
    h = boundary_height(curvature(g, HeatSmoother(g, s.radius * g.diagonal)))
    faces = vertex_to_face_labels(g.faces, watershed(g, h, s.threshold, s.slope))
    return merge_on_height(g, faces, h, min_strength=s.min_strength, min_area=s.min_area,
                           max_parts=s.max_parts, contrast=s.contrast)


def _bundled_mug() -> trimesh.Trimesh:
    return trimesh.load(bundled_path("mug"), process=False)


def test_bundled_low_poly_mug_has_its_handle_as_a_part() -> None:
    mug = _bundled_mug()
    labels = segment(mug)
    assert labels.shape == (len(mug.faces),)
    assert labels.max() + 1 >= 2
    c = mug.triangles_center
    handle = np.hypot(c[:, 0], c[:, 1]) > MUG_WALL_RADIUS
    assert handle_iou(labels, handle, mug.area_faces) >= HANDLE_IOU


def test_synthetic_mug_clustered_to_low_poly_keeps_its_handle() -> None:
    obj = make_object("mug", 0)
    low = simplify(obj.mesh, LOW_FACES)
    assert 500 <= len(low.faces) <= LOW_FACES
    truth = _truth_on(obj.mesh, obj.face_labels == obj.handle, low)
    labels = segment(low)
    assert labels.shape == (len(low.faces),)
    assert labels.max() + 1 >= 2
    # The part holding most of the handle's area lies mostly on the handle and covers it.
    assert handle_iou(labels, truth, low.area_faces) >= HANDLE_IOU


@pytest.mark.parametrize("name", ["saw", "trowel"])
def test_thin_blade_clustered_at_bench_resolution_keeps_its_handle(name: str) -> None:
    # The clustering snaps the two sides of the blade together (edges of 3-6 faces); measured
    # on the welded mesh, the whole tool read as one saddle and came out as one segment.
    obj = make_novel(name, 0, resolution=FINE_RESOLUTION)
    mesh = simplify(obj.mesh, MAX_FACES)
    truth = _truth_on(obj.mesh, obj.face_labels == obj.handle, mesh)
    labels = segment(mesh)
    assert labels.max() + 1 >= 2
    assert handle_iou(labels, truth, mesh.area_faces) >= HANDLE_IOU


def test_fine_manifold_mesh_is_segmented_as_before() -> None:
    obj = make_object("mug", 40, resolution=FINE_MUG_RESOLUTION)
    graph = MeshGraph.from_mesh(obj.mesh)
    fine, parent = WatershedSegmenter().refined(graph)
    assert parent is None and fine is graph
    assert manifold_sheets(graph).is_identity
    np.testing.assert_array_equal(segment(obj.mesh), _old_pipeline(obj.mesh))


def test_twenty_thousand_face_mesh_is_not_refined() -> None:
    mesh = make_object("mug", 3, resolution=55).mesh
    assert len(mesh.faces) >= 20_000
    _, parent = WatershedSegmenter().refined(MeshGraph.from_mesh(mesh))
    assert parent is None


def test_refined_labels_follow_the_input_faces_and_pose() -> None:
    mug = _bundled_mug()
    labels = segment(mug)
    assert np.array_equal(segment(mug), labels)  # deterministic
    order = np.random.default_rng(0).permutation(len(mug.faces))
    shuffled = trimesh.Trimesh(mug.vertices, mug.faces[order], process=False)
    assert rand_index_error(segment(shuffled), labels[order]) < POSE_RI
    moved = mug.copy()
    moved.apply_transform(trimesh.transformations.random_rotation_matrix(
        np.random.default_rng(1).random(3)))
    moved.apply_scale(37.0)
    moved.apply_translation([5.0, -2.0, 11.0])
    assert rand_index_error(segment(moved), labels, mug.area_faces) < POSE_RI


def test_refine_splits_every_long_edge_and_keeps_the_surface() -> None:
    mug = _bundled_mug()
    g = MeshGraph.from_mesh(mug)
    limit = REFINE_EDGE * WatershedSegmenter().radius * g.diagonal
    v, f, parent = refine(g.vertices, g.faces, limit, 10**6)
    fine = MeshGraph.from_indexed(v, f)
    lengths = np.linalg.norm(v[fine.edges[:, 0]] - v[fine.edges[:, 1]], axis=1)
    assert lengths.max() <= limit
    # Children tile their parent: same total area per parent, same facing (winding kept).
    per_parent = np.bincount(parent, weights=fine.face_areas, minlength=len(g.faces))
    np.testing.assert_allclose(per_parent, g.face_areas, rtol=AREA_RTOL, atol=0)
    assert np.all(np.einsum("ij,ij->i", fine.face_normals, g.face_normals[parent]) > 0.999)
    # No T-junctions: the closed mug stays closed (every edge has two faces).
    assert trimesh.Trimesh(v, f, process=False).is_watertight


def test_refine_respects_the_face_budget_and_checks_its_input() -> None:
    g = MeshGraph.from_mesh(_bundled_mug())
    _, f, _ = refine(g.vertices, g.faces, 1e-3 * g.diagonal, 5000)
    assert len(f) <= 5000
    with pytest.raises(InputError):
        refine(g.vertices, g.faces, 0.0, 5000)


def test_to_parent_labels_takes_the_area_majority() -> None:
    parent = np.array([0, 0, 0, 1, 1, 2])
    labels = np.array([3, 1, 1, 2, 0, 4])
    areas = np.array([0.5, 0.3, 0.3, 1.0, 1.0, 0.0])
    # Face 0: label 1 has 0.6 > 0.5; face 1: a tie goes to the smaller label; face 2: its only.
    np.testing.assert_array_equal(to_parent_labels(parent, labels, areas, 3), [1, 0, 4])
    with pytest.raises(InputError):
        to_parent_labels(parent, labels, areas, 4)  # face 3 has no child


def _pinched_spheres() -> trimesh.Trimesh:
    """Two unit icospheres welded along one edge (what clustering does to two walls closer than
    its cell): that edge has four faces, its two vertices the corners of both spheres."""
    a = trimesh.creation.icosphere(2)
    edge = a.edges_unique[np.argmax(a.vertices[a.edges_unique].mean(axis=1)[:, 0])]
    b = a.copy()
    b.apply_translation([2.0, 0.0, 0.0])
    vb = b.vertices.copy()
    near = [int(np.argmin(np.linalg.norm(vb - a.vertices[i], axis=1))) for i in edge]
    assert sorted(near) in np.sort(b.edges_unique, axis=1).tolist()  # b's facing edge
    vb[near] = a.vertices[edge]
    return trimesh.Trimesh(np.vstack([a.vertices, vb]),
                           np.vstack([a.faces, b.faces + len(a.vertices)]), process=False)


def _faces_per_edge(faces: np.ndarray) -> np.ndarray:
    e = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    return np.unique(e, axis=0, return_counts=True)[1]


def test_sheets_part_surfaces_snapped_together() -> None:
    g = MeshGraph.from_mesh(_pinched_spheres())
    assert _faces_per_edge(g.faces).max() == 4
    assert angle_deficit(g).min() < -np.pi  # the shared vertices: a strong false saddle
    sheets = manifold_sheets(g)
    assert not sheets.is_identity
    np.testing.assert_array_equal(sheets.face, np.arange(len(g.faces)))
    assert len(sheets.graph.vertices) == len(g.vertices) + 2  # the two shared ones, twice
    assert _faces_per_edge(sheets.graph.faces).max() == 2
    # Each sphere is a closed sheet again: total curvature 2 x 4 pi, no false saddle.
    d = angle_deficit(sheets.graph)
    assert abs(d.sum() - 8 * np.pi) < GAUSS_BONNET_ATOL
    assert d.min() > -np.pi


def test_sheets_leave_a_manifold_mesh_with_holes_as_it_is() -> None:
    mesh = make_object("mug", 40).mesh
    keep = np.random.default_rng(0).random(len(mesh.faces)) > HOLES_FRACTION
    holed = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    assert manifold_sheets(MeshGraph.from_mesh(holed)).is_identity
