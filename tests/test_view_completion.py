"""Contacts from one view on known answers: the unseen side kept from a fitted superquadric is
the side behind what was seen, a box seen from most corners and a cylinder seen from one side
are grasped across with a finger on the unseen side (marked fitted), and the depth smoothing takes
noise out without mixing the two sides of a depth edge.

Views are rendered exactly by the benchmark's numpy z-buffer (:func:`benchmarks.views.rasterise`).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from benchmarks.views import look_at, rasterise
from handlegrasp import PointCloud, plan_grasp
from handlegrasp.depth import DepthView
from handlegrasp.geometry import closest_point, line_crossings
from handlegrasp.superquadric import Superquadric
from handlegrasp.view_completion import complete_view
from handlegrasp.view_denoise import EDGE_SHARE, smooth_cloud, smooth_depth
from handlegrasp.view_surface import grid_mesh

# A kept fitted face of a ball seen from +z faces away from the camera by at least this much
# (the margin behind the observed cap keeps the faces near the silhouette out too).
BACK_COS = 0.0
# Fitted contacts are guesses: the line of a fitted contact's normal meets the true surface
# within this share of the object's largest extent (the bench's hand closes along that line).
FITTED_REACH_SHARE = 0.3
# Observed contacts lie on the seen surface: the rendering is exact, but the depth smoothing
# rounds a crease over its 2-pixel Gaussian (about a millimetre here).
OBSERVED_SURFACE_M = 2e-3
# Smoothing a plane with 1.5 mm noise: the residual shrinks at least this many times.
NOISE_REDUCTION = 3.0
# The wall 5 cm behind a plate keeps its depth: no pixel moves by more than this (metres).
EDGE_KEEP_M = 1e-3
# A box seen from 12 corners about (0.30, 0.25, 0.20): the plans pass every check of
# _plan_problems on at least half (measured: 8 of 12 planned in the camera's frame, 7 of 12
# when views were planned in the world's).
CORNER_VIEWS = 12
CORNER_PASS_SHARE = 0.5


def _render(mesh: trimesh.Trimesh, eye: object, target: object, h: int = 120, w: int = 160,
            f: float = 150.0) -> DepthView:
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1.0]])
    pose = look_at(np.asarray(eye, float), np.asarray(target, float))
    return DepthView(rasterise(mesh.vertices, mesh.faces, pose, K, (h, w)), K, pose)


def _ball(radius: float) -> Superquadric:
    return Superquadric.from_parts(size=(radius, radius, radius), shape=(1.0, 1.0))


def test_the_unseen_side_of_a_ball_is_its_back() -> None:
    ball = trimesh.creation.icosphere(4, radius=0.05)
    view = _render(ball, (0.0, 0.01, 0.4), (0, 0, 0))
    seen = grid_mesh(view)
    done = complete_view(seen, [np.arange(len(seen.faces))], [_ball(0.05)], view.camera)
    fitted = done.fitted_faces(0)
    assert done.observed.sum() == len(seen.faces) and len(fitted) > 0
    normals = np.asarray(done.mesh.face_normals)[fitted]
    towards = view.camera - np.asarray(done.mesh.triangles_center)[fitted]
    assert (np.einsum("ij,ij->i", normals, towards) < BACK_COS).all()   # all face away
    # and they cover the back: their centres span the ball's whole width
    assert np.ptp(np.asarray(done.mesh.triangles_center)[fitted][:, 0]) > 0.08


def test_a_fit_where_the_camera_saw_nothing_adds_nothing() -> None:
    ball = trimesh.creation.icosphere(4, radius=0.05)
    view = _render(ball, (0.0, 0.01, 0.4), (0, 0, 0))
    seen = grid_mesh(view)
    aside = Superquadric.from_parts(size=(0.03, 0.03, 0.03), shape=(1.0, 1.0),
                                    position=(0.25, 0.0, 0.0))   # beside the ball, in free space
    done = complete_view(seen, [np.arange(len(seen.faces)), np.zeros(0, int)],
                         [None, aside], view.camera)
    assert len(done.fitted_faces(1)) == 0 and len(done.mesh.faces) == len(seen.faces)


def _plan_problems(plan, mesh: trimesh.Trimesh, camera: np.ndarray) -> list[str]:
    """What is wrong with a single-view plan of ``mesh`` (empty: nothing)."""
    extent = float(np.max(mesh.extents))
    _, dist, _ = closest_point(mesh, plan.contacts)
    obs = plan.observed
    if not (obs.any() and (~obs).any()):
        return [f"seen and unseen sides do not both carry fingers: observed {obs.tolist()}"]
    problems = []
    if not (dist[obs] <= OBSERVED_SURFACE_M).all():
        problems.append(f"observed contacts off the surface: {dist[obs]}")
    # a fitted contact is a guess, but the finger closing along its normal meets the object
    hits, _ = line_crossings(mesh, plan.contacts[~obs], plan.normals[~obs],
                             FITTED_REACH_SHARE * extent)
    if np.isnan(hits).any():
        problems.append("a fitted contact's closing line misses the object")
    facing = np.einsum("ij,ij->i", plan.normals, camera - plan.contacts)
    if not (facing[~obs] < 0).all():
        problems.append("a fitted contact faces the camera")
    if not plan.force_closure["hull"]:
        problems.append("no force closure")
    if not any(n.startswith("single view: ") and "on the fitted superquadric's unseen side" in n
               for n in plan.notes):
        problems.append("no note on the fitted contacts")
    return problems


def _check_plan(plan, mesh: trimesh.Trimesh, camera: np.ndarray) -> None:
    problems = _plan_problems(plan, mesh, camera)
    assert not problems, problems


def test_a_box_seen_from_a_corner_is_mostly_grasped_across() -> None:
    # An exact render of a box segments into several flat pieces whose fits nearly tie, and
    # which piece's search closes first turns on rounding: the planned frame (the camera's, or
    # before it the world's) decides it, not the geometry.
    box = trimesh.creation.box((0.10, 0.08, 0.06))
    rng = np.random.default_rng(0)
    passed = 0
    for k in range(CORNER_VIEWS):
        eye = np.array([0.30, 0.25, 0.20]) + (0.0 if k == 0 else rng.normal(scale=0.02, size=3))
        view = _render(box, eye, (0, 0, 0))
        passed += not _plan_problems(plan_grasp(view, seed=0, fingertip_radius=0.008), box,
                                     view.camera)
    assert passed >= CORNER_PASS_SHARE * CORNER_VIEWS


def test_a_ball_view_says_no_handle_is_visible() -> None:
    ball = trimesh.creation.icosphere(4, radius=0.05)
    plan = plan_grasp(_render(ball, (0.0, 0.01, 0.4), (0, 0, 0)), seed=0,
                      fingertip_radius=0.008)
    assert not plan.handle_found
    assert any(n.startswith("single view: no handle is visible") for n in plan.notes)


def test_cylinder_seen_from_one_side_gets_contacts_on_both_sides() -> None:
    bar = trimesh.creation.cylinder(radius=0.012, height=0.14, sections=64)
    bar.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))  # along x
    view = _render(bar, (0.0, -0.35, 0.08), (0, 0, 0))
    plan = plan_grasp(view, seed=0, fingertip_radius=0.008)
    _check_plan(plan, bar, view.camera)
    # a pinch across the bar: some seen and some fitted contact push against each other
    opposed = plan.normals[plan.observed] @ plan.normals[~plan.observed].T
    assert opposed.min() < -0.5


def _noisy_plane(rng: np.random.Generator) -> tuple[DepthView, np.ndarray]:
    wall = trimesh.creation.box((0.4, 0.4, 0.01))
    view = _render(wall, (0.05, -0.1, 0.6), (0, 0, 0))
    noisy = np.where(view.valid, view.depth + 0.0015 * rng.normal(size=view.depth.shape), 0.0)
    return DepthView(noisy, view.K, view.camera_to_world), view.depth


def test_depth_smoothing_takes_out_noise() -> None:
    noisy, exact = _noisy_plane(np.random.default_rng(0))
    smooth = smooth_depth(noisy)
    inside = noisy.valid
    before = np.std((noisy.depth - exact)[inside])
    after = np.std((smooth.depth - exact)[inside])
    assert after * NOISE_REDUCTION < before
    assert (smooth.valid == noisy.valid).all()


def test_depth_smoothing_keeps_the_two_sides_of_an_edge() -> None:
    plate = trimesh.creation.box((0.06, 0.06, 0.01))
    wall = trimesh.creation.box((0.3, 0.3, 0.01))
    wall.apply_translation([0, 0, -0.05])
    view = _render(trimesh.util.concatenate([plate, wall]), (0, -0.05, 0.5), (0, 0, 0))
    assert 0.05 > 2 * EDGE_SHARE * 0.5                    # the step is far over the edge share
    moved = np.abs(smooth_depth(view).depth - view.depth)[view.valid]
    assert moved.max() < EDGE_KEEP_M


def test_cloud_smoothing_takes_out_noise() -> None:
    noisy, exact = _noisy_plane(np.random.default_rng(1))
    keep = noisy.valid
    exact_points = DepthView(np.where(keep, exact, 0.0), noisy.K,
                             noisy.camera_to_world).world_points()[keep]
    cloud = noisy.point_cloud()
    smooth = smooth_cloud(cloud)
    before = np.linalg.norm(cloud.points - exact_points, axis=1)
    after = np.linalg.norm(smooth.points - exact_points, axis=1)
    assert np.sqrt(np.mean(after**2)) * NOISE_REDUCTION < np.sqrt(np.mean(before**2))
    rays = cloud.points - cloud.camera                # points moved along their own rays only
    moved = smooth.points - cloud.points
    side = np.cross(rays / np.linalg.norm(rays, axis=1, keepdims=True), moved)
    assert np.abs(side).max() < 1e-9


@pytest.mark.parametrize("bad", [np.zeros(2), np.array([np.nan, 0, 0])])
def test_complete_view_refuses_a_bad_camera(bad) -> None:
    seen = grid_mesh(_render(trimesh.creation.icosphere(3, radius=0.05), (0, 0.01, 0.4),
                             (0, 0, 0)))
    with pytest.raises(ValueError, match="camera must be a finite"):
        complete_view(seen, [np.arange(len(seen.faces))], [None], bad)


def test_a_cloud_plan_marks_its_fitted_contacts() -> None:
    bar = trimesh.creation.cylinder(radius=0.012, height=0.14, sections=64)
    bar.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    view = _render(bar, (0.0, -0.35, 0.08), (0, 0, 0))
    cloud = view.point_cloud()
    plan = plan_grasp(PointCloud(cloud.points, camera=cloud.camera), seed=0,
                      fingertip_radius=0.008)
    _check_plan(plan, bar, view.camera)
