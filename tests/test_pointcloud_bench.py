"""The bench's single-view mode: the view a trial plans on is drawn from its seed, the noise
model does what it states, hull baselines get the hull of the visible points, and the records
of both views sit side by side."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from benchmarks.errors import BenchError
from benchmarks.runner import BenchConfig, make_tasks
from benchmarks.view_mode import planning_mesh, seen_on_hull, side_by_side, views_of
from benchmarks.views import (
    DISTANCE_M,
    ELEVATION_DEG,
    NoiseModel,
    add_noise,
    intrinsics,
    look_at,
    rasterise,
    sample_camera,
)
from handlegrasp.depth import DepthView
from handlegrasp.view_surface import grid_mesh

# The sampled noise's standard deviation matches the model's to this share (10,000 pixels:
# the standard error of a standard deviation is 1/sqrt(2n) = 0.7%).
SIGMA_RTOL = 0.05
# Camera draws must stay inside the stated ranges, up to rounding.
RANGE_ATOL = 1e-9


def _object() -> trimesh.Trimesh:
    box = trimesh.creation.box((0.08, 0.06, 0.1))
    box.apply_translation([0, 0, 0.05])   # resting on the table, z = 0
    return box


def test_camera_draws_stay_in_the_stated_ranges() -> None:
    rng = np.random.default_rng(0)
    centre = np.array([0.0, 0.0, 0.05])
    for _ in range(50):
        eye = sample_camera(centre, rng)[:3, 3] - centre
        distance = np.linalg.norm(eye)
        elevation = np.degrees(np.arcsin(eye[2] / distance))
        assert DISTANCE_M[0] - RANGE_ATOL <= distance <= DISTANCE_M[1] + RANGE_ATOL
        assert ELEVATION_DEG[0] - RANGE_ATOL <= elevation <= ELEVATION_DEG[1] + RANGE_ATOL


def test_noise_grows_with_depth_and_drops_grazing_pixels() -> None:
    shape = (100, 100)
    K = intrinsics(shape)
    for z in (0.4, 1.0):
        flat = DepthView(np.full(shape, z), K, np.eye(4))
        noisy = add_noise(flat, NoiseModel(edge_dropout=0.0), np.random.default_rng(1))
        inner = noisy.depth[1:-1, 1:-1]
        model = NoiseModel()
        np.testing.assert_allclose(np.std(inner - z), model.a + model.b * (z - 0.4) ** 2,
                                   rtol=SIGMA_RTOL)
    # a plane seen 10 degrees above it, 80 from its normal, is past the 75-degree grazing
    # limit near the optical axis (the centre 20x20 pixels span +-4.5 degrees)
    pose = look_at(np.array([0.0, -np.cos(np.radians(10)), np.sin(np.radians(10))]) * 0.6,
                   np.zeros(3))
    plane = trimesh.creation.box((2.0, 2.0, 1e-3)).subdivide_to_size(0.05)  # none behind the camera
    centre = slice(40, 60)
    depth = rasterise(plane.vertices, plane.faces, pose, K, shape)
    assert (depth[centre, centre] > 0).all()
    noisy = add_noise(DepthView(depth, K, pose), NoiseModel(), np.random.default_rng(1))
    assert not noisy.valid[centre, centre].any()


def test_single_view_is_drawn_from_the_trial_seed() -> None:
    mesh = _object()
    a, info_a = planning_mesh(mesh, "handle-hull", seed=7)
    b, _ = planning_mesh(mesh, "handle-hull", seed=7)
    c, _ = planning_mesh(mesh, "handle-hull", seed=8)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    assert info_a["camera"] != planning_mesh(mesh, "handle-hull", seed=8)[1]["camera"]
    assert not a.is_watertight and len(c.faces) > 0
    # the handle planner gets the depth view itself (plan_grasp completes it), the same one
    view, info_v = planning_mesh(mesh, "handle", seed=7)
    assert isinstance(view, DepthView) and info_v["camera"] == info_a["camera"]
    np.testing.assert_array_equal(grid_mesh(view).vertices, a.vertices)
    hull, info = planning_mesh(mesh, "hull-best", seed=7)
    assert hull.is_watertight and info["surface"] == "convex hull of the visible points"
    assert hull.volume < mesh.volume * 1.01   # the hull of what was seen, within the object
    # its contacts on visible points were seen; those on faces bridging the unseen side are
    # guesses, as the handle planner's on a fitted unseen side (executed alike)
    points = hull.metadata["view_points"]
    far_side = hull.vertices[np.argmax((hull.vertices - points.mean(axis=0)) @ -np.asarray(
        info["camera"]))]  # the hull vertex farthest from the camera: a visible point
    flags = seen_on_hull(hull, np.stack([points[0], far_side, points.mean(axis=0)]))
    assert flags.tolist() == [True, True, False]  # the points' centroid: behind what was seen
    assert seen_on_hull(a, points[:2]) is None  # the open view surface: all seen


def test_view_modes_make_paired_tasks(tmp_path) -> None:
    with pytest.raises(BenchError, match="unknown view mode 'side'"):
        views_of("side")
    with pytest.raises(BenchError, match="view mode"):
        BenchConfig(view="side")
    from benchmarks.corpora.base import BenchObject

    mesh = _object()
    obj = BenchObject("test", "box", "box", np.asarray(mesh.vertices), np.asarray(mesh.faces))
    tasks = make_tasks(BenchConfig(planners=("handle",), trials=1, view="both", replays=False),
                       [obj], tmp_path)
    assert [t.key for t in tasks] == ["test/box|handle|0", "test/box|handle@single|0"]
    assert tasks[0].seed == tasks[1].seed and [t.extra["view"] for t in tasks] == [
        "full", "single"]


def test_side_by_side_table() -> None:
    records = [{"planner": "handle", "corpus": "c", "success": True, "status": "ok",
                "handle_contact_rate": 1.0},
               {"planner": "handle@single", "corpus": "c", "success": False,
                "status": "plan_failed", "handle_contact_rate": None}]
    row = side_by_side(records).splitlines()[-1]
    assert row == "| handle | c | 100.0% (1) | 0.0% (1) | 0.00 | 100.0% | - | 1 |"
