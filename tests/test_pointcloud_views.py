"""Single views on known answers: a box seen from a corner shows exactly three faces, a ball's
view fits a ball, and a depth view moved rigidly with its camera gives the same grasp, moved
(it is planned in its camera's frame).

Views are rendered exactly by the benchmark's z-buffer rasteriser in numpy
(:func:`benchmarks.views.rasterise`: the perspective-correct depth of each pixel centre), so the
tests need no OpenGL."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from benchmarks.views import look_at, rasterise
from handlegrasp import PointCloud, plan_grasp
from handlegrasp.depth import EXACT_ROTATION_ATOL, RIGID_TOLERANCE, DepthView
from handlegrasp.forceclosure import force_closure_report
from handlegrasp.superquadric import fit
from handlegrasp.synth import make_object
from handlegrasp.view_surface import MAX_EDGE_FACTOR, cloud_mesh, grid_mesh

# A reconstructed face of a flat box side is flat: its normal is the side's up to rounding;
# only triangles straddling an edge of the box (a 2x2 pixel block over the crease) lean.
FACE_ANGLE_TOL = np.radians(2.0)
# Those crease triangles are a thin band one pixel wide: at most this share of the area.
CREASE_AREA_SHARE = 0.1
# A cluster is a face of the box when it holds at least this share of the seen area.
MIN_CLUSTER_SHARE = 0.05
# The ball's view: exponents within this of 1 (a ball), the two radii across the line of sight
# within this share of the truth.
EXPONENT_ATOL = 0.1
RADIUS_RTOL = 0.05
# The plan is computed in a frame normalised from the view itself: a rigid motion changes it
# only by rounding, relative to the object's size.
POSE_RTOL = 1e-6
# Sideways jitter of the cloud's points (pixels): breaks the grid's cocircular quadruples, so
# the Delaunay triangulation is unique and cannot flip under a rotation.
JITTER_PIXELS = 0.2


def _render(mesh: trimesh.Trimesh, eye: object, target: object, h: int = 72, w: int = 96,
            f: float = 90.0) -> DepthView:
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1.0]])
    pose = look_at(np.asarray(eye, float), np.asarray(target, float))
    return DepthView(rasterise(mesh.vertices, mesh.faces, pose, K, (h, w)), K, pose)


def _clusters(mesh: trimesh.Trimesh) -> list[tuple[np.ndarray, float]]:
    """Directions of the face normals, greedily clustered within FACE_ANGLE_TOL, with the
    share of the area each holds, largest first."""
    normals, area = np.asarray(mesh.face_normals), np.asarray(mesh.area_faces)
    left, found = np.ones(len(normals), bool), []
    cos_tol = np.cos(FACE_ANGLE_TOL)
    while left.any():
        near = (normals[left] @ normals[left].T) >= cos_tol
        support = near @ area[left]
        seed = normals[left][np.argmax(support)]
        member = left & (normals @ seed >= cos_tol)
        found.append((seed, float(area[member].sum() / area.sum())))
        left &= ~member
    return found


@pytest.mark.parametrize("reconstruct", [grid_mesh, lambda v: cloud_mesh(v.point_cloud())],
                         ids=["grid", "cloud"])
def test_box_from_a_corner_shows_three_faces(reconstruct) -> None:
    box = trimesh.creation.box((0.10, 0.08, 0.06))
    mesh = reconstruct(_render(box, (0.30, 0.25, 0.20), (0, 0, 0)))
    faces = [(d, share) for d, share in _clusters(mesh) if share >= MIN_CLUSTER_SHARE]
    assert len(faces) == 3
    assert sum(share for _, share in faces) >= 1 - CREASE_AREA_SHARE
    seen = sorted(tuple(np.round(d).astype(int)) for d, _ in faces)
    assert seen == [(0, 0, 1), (0, 1, 0), (1, 0, 0)]   # the three sides facing the camera
    assert not mesh.is_watertight                        # left open, not closed into a solid


def test_depth_edges_are_not_bridged() -> None:
    # a plate 5 cm in front of a wall: no triangle may join the plate to the wall behind it
    plate = trimesh.creation.box((0.06, 0.06, 0.01))
    wall = trimesh.creation.box((0.3, 0.3, 0.01))
    wall.apply_translation([0, 0, -0.05])
    view = _render(trimesh.util.concatenate([plate, wall]), (0, -0.05, 0.5), (0, 0, 0))
    mesh = grid_mesh(view)
    heights = np.asarray(mesh.vertices)[np.asarray(mesh.faces)][:, :, 2]
    assert MAX_EDGE_FACTOR * 0.55 / 90.0 < 0.05          # the 5 cm step is over the limit
    assert (np.ptp(heights, axis=1) < 0.01).all()        # so no triangle spans it
    assert (heights > 0).any() and (heights < -0.04).any()  # and both sides were seen


def test_ball_view_fits_a_ball() -> None:
    ball = trimesh.creation.icosphere(4, radius=0.05)
    view = _render(ball, (0.4, 0.1, -0.1), (0, 0, 0))
    sq = fit(view.point_cloud().points, rng=0)
    a1, a2, a3, e1, e2 = sq.params[:5]
    np.testing.assert_allclose([e1, e2], 1.0, atol=EXPONENT_ATOL)
    np.testing.assert_allclose([a1, a2], 0.05, rtol=RADIUS_RTOL)
    assert a3 > 0


@pytest.mark.xfail(strict=True, reason="known limitation: from other viewpoints the fitter "
                   "trades the unseen half for a taper; the radius along the line of sight "
                   "comes out ~23% short (0.038 for 0.05)")
def test_ball_view_fits_a_ball_from_any_side() -> None:
    ball = trimesh.creation.icosphere(4, radius=0.05)
    view = _render(ball, (0.0, -0.3, 0.2), (0, 0, 0))
    sq = fit(view.point_cloud().points, rng=0)
    np.testing.assert_allclose(sq.params[:3], 0.05, rtol=RADIUS_RTOL)


@pytest.fixture(scope="module")
def mug_view() -> DepthView:
    mug = make_object("mug", 40).mesh
    centre = np.asarray(mug.vertices).mean(axis=0)
    return _render(mug, centre + [0.05, -0.35, 0.2], centre)


def _moved(plan_a, plan_b, matrix: np.ndarray, size: float) -> None:
    np.testing.assert_allclose(plan_b.contacts, plan_a.contacts @ matrix[:3, :3].T
                               + matrix[:3, 3], atol=POSE_RTOL * size)
    np.testing.assert_allclose(plan_b.normals, plan_a.normals @ matrix[:3, :3].T, atol=1e-6)
    assert plan_b.handle == plan_a.handle and plan_b.grasp_part == plan_a.grasp_part
    np.testing.assert_array_equal(plan_b.observed, plan_a.observed)
    for part_a, part_b in zip(plan_a.parts, plan_b.parts, strict=True):
        if part_a.superquadric is not None:  # the parts' models moved with the view
            probe = part_a.superquadric.sample_surface(50, 0)
            np.testing.assert_allclose(
                part_b.superquadric.inside_outside(probe @ matrix[:3, :3].T + matrix[:3, 3]),
                1.0, atol=POSE_RTOL * 100)


@pytest.mark.parametrize("motion", [0, 1, 2])
def test_depth_view_moved_with_its_camera_gives_the_same_grasp(mug_view, motion) -> None:
    rng = np.random.default_rng(motion)
    m = trimesh.transformations.rotation_matrix(rng.uniform(-np.pi, np.pi), rng.normal(size=3))
    m[:3, 3] = rng.uniform(-2.0, 2.0, 3)
    table = np.array([0.0, 0.0, 1.0, -float(make_object("mug", 40).mesh.bounds[0, 2])])
    moved_table = np.r_[m[:3, :3] @ table[:3], table[3] - (m[:3, :3] @ table[:3]) @ m[:3, 3]]
    gravity = np.array([0.0, 0.0, -1.0])
    a = plan_grasp(DepthView(mug_view.depth, mug_view.K, mug_view.camera_to_world, table),
                   seed=0, gravity=gravity)
    b = plan_grasp(DepthView(mug_view.depth, mug_view.K, m @ mug_view.camera_to_world,
                             moved_table), seed=0, gravity=m[:3, :3] @ gravity)
    assert a.observed.shape == (4,)
    assert any(n.startswith("single view: a 96x72 depth image") for n in a.notes)
    _moved(a, b, m, float(np.ptp(mug_view.point_cloud().points, axis=0).max()))
    np.testing.assert_allclose(b.gravity, m[:3, :3] @ gravity, atol=1e-12)
    # the reported force closure is the moved contacts' own (the cones' tangents follow axes)
    assert b.force_closure == force_closure_report(b.contacts, b.normals, b.mu,
                                                   b.config.edges)
    np.testing.assert_allclose(b.frame.origin, m[:3, :3] @ a.frame.origin + m[:3, 3],
                               atol=POSE_RTOL)


def _jittered_cloud(view: DepthView) -> PointCloud:
    cloud = view.point_cloud()
    rng = np.random.default_rng(3)
    rays = cloud.points - cloud.camera
    side = rng.normal(size=rays.shape)
    side -= (side * rays).sum(1, keepdims=True) * rays / (rays * rays).sum(1, keepdims=True)
    pixel = np.linalg.norm(rays, axis=1, keepdims=True) / view.K[0, 0]
    return PointCloud(cloud.points + JITTER_PIXELS * pixel * side, camera=cloud.camera)


CLOUD_MOTION = trimesh.transformations.rotation_matrix(-1.2, [1, 1, 0], point=[0, 0.3, 0])


def test_cloud_moved_with_its_camera_gives_the_same_surface(mug_view) -> None:
    cloud = _jittered_cloud(mug_view)
    a, b = cloud_mesh(cloud), cloud_mesh(cloud.transformed(CLOUD_MOTION))
    np.testing.assert_array_equal(a.faces, b.faces)      # same triangles, in the same order
    size = float(np.ptp(cloud.points, axis=0).max())
    np.testing.assert_allclose(b.vertices, a.vertices @ CLOUD_MOTION[:3, :3].T
                               + CLOUD_MOTION[:3, 3], atol=POSE_RTOL * size)


@pytest.mark.xfail(strict=True, reason="known limitation: the segmentation of this "
                   "jittered surface moves 1-2 of ~1300 faces between parts under the rounding "
                   "a rotation brings (the surface and its frame agree to 1e-6), and the "
                   "contact search then lands elsewhere. A depth view is planned in its "
                   "camera's frame, where a moved copy is the same image (the test above); a "
                   "cloud carries its camera's position but not its orientation")
def test_cloud_moved_with_its_camera_gives_the_same_grasp(mug_view) -> None:
    cloud = _jittered_cloud(mug_view)
    a, b = plan_grasp(cloud, seed=1), plan_grasp(cloud.transformed(CLOUD_MOTION), seed=1)
    _moved(a, b, CLOUD_MOTION, float(np.ptp(cloud.points, axis=0).max()))


def test_a_nearly_rigid_camera_pose_is_planned_with_an_exact_rotation(mug_view) -> None:
    # DepthView accepts rotations off by up to RIGID_TOLERANCE; the plan's frames must stay
    # rotations when moved by it
    skew = np.eye(4)
    skew[:3, :3] += 0.4 * RIGID_TOLERANCE * np.array([[0, 1, 0], [1, 0, 0], [0, 0, 1]])
    view = DepthView(mug_view.depth, mug_view.K, mug_view.camera_to_world @ skew)
    rot = view.rigid_pose[:3, :3]
    np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=EXACT_ROTATION_ATOL)
    plan = plan_grasp(view, seed=0)
    np.testing.assert_allclose(plan.frame.rotation.T @ plan.frame.rotation, np.eye(3),
                               atol=EXACT_ROTATION_ATOL)
