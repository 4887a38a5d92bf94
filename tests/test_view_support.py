"""The plane a viewed object rests on: it travels with its view, and is refused when malformed.

Known answers: the plane moves with its cloud; a depth ``.npz`` keeps it and a bare one has
none; the bench's views carry their table; a plane that is not four finite numbers with a
normal is refused with one clear error, in the library and on the command line.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from benchmarks.views import look_at, rasterise, render_view
from handlegrasp import PointCloud
from handlegrasp.depth import DepthView, load_depth
from handlegrasp.errors import InputError
from handlegrasp.frame import ObjectFrame
from handlegrasp.parts import take_apart
from handlegrasp.support import check_support, height_above, support_in_frame

EXACT = 1e-12  # plane arithmetic on a few points


def _view(mesh: trimesh.Trimesh, eye: object, support: object) -> DepthView:
    h, w, f = 120, 160, 150.0
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1.0]])
    pose = look_at(np.asarray(eye, float), np.asarray(mesh.bounds, float).mean(axis=0))
    return DepthView(rasterise(mesh.vertices, mesh.faces, pose, K, (h, w)), K, pose, support)


def test_the_plane_is_made_unit() -> None:
    np.testing.assert_allclose(check_support([0, 0, 2, -1]), [0, 0, 1, -0.5], atol=EXACT)
    np.testing.assert_allclose(height_above(check_support([0, 0, 2, -1]), [[0, 0, 3.0]]),
                               [2.5], atol=EXACT)
    assert check_support(None) is None


def test_the_plane_moves_with_its_cloud() -> None:
    rng = np.random.default_rng(4)
    cloud = PointCloud(rng.normal(size=(100, 3)), camera=[0.0, 0.0, 2.0], support=[0, 0, 2, 1])
    on_plane = np.array([[0.3, -0.2, -0.5], [1.0, 2.0, -0.5]])
    np.testing.assert_allclose(height_above(cloud.support, on_plane), 0.0, atol=EXACT)
    rot = trimesh.transformations.rotation_matrix(0.7, [1, 2, 3])
    rot[:3, 3] = [0.1, -0.4, 2.0]
    moved = cloud.transformed(rot)
    there = on_plane @ rot[:3, :3].T + rot[:3, 3]
    np.testing.assert_allclose(height_above(moved.support, there), 0.0, atol=EXACT)
    above = np.array([[0.0, 0.0, 0.5]]) @ rot[:3, :3].T + rot[:3, 3]  # 1 above the plane
    np.testing.assert_allclose(height_above(moved.support, above), 1.0, atol=EXACT)
    np.testing.assert_allclose(moved.with_normals().support, moved.support, atol=EXACT)


def test_a_depth_npz_keeps_its_support(tmp_path: Path) -> None:
    ball = trimesh.creation.icosphere(3, radius=0.05)
    view = _view(ball, (0.3, 0.0, 0.25), [0, 0, 1, 0.05])
    view.to_npz(tmp_path / "view.npz")
    loaded = load_depth(tmp_path / "view.npz")
    np.testing.assert_allclose(loaded.support, [0, 0, 1, 0.05], atol=EXACT)
    np.testing.assert_allclose(loaded.point_cloud().support, [0, 0, 1, 0.05], atol=EXACT)
    _view(ball, (0.3, 0.0, 0.25), None).to_npz(tmp_path / "bare.npz")
    assert load_depth(tmp_path / "bare.npz").support is None


def test_the_bench_views_carry_their_table() -> None:
    box = trimesh.creation.box([0.1, 0.1, 0.1])
    view = render_view(box, np.random.default_rng(0))
    np.testing.assert_allclose(view.support, [0, 0, 1, 0.05], atol=EXACT)  # z = -0.05


@pytest.mark.parametrize("bad", [[0, 0, 1], [0, 0, 0, 1], [0, 0, np.nan, 0], "table"])
def test_a_bad_plane_is_refused(bad: object) -> None:
    with pytest.raises(InputError, match="support"):
        check_support(bad)
    with pytest.raises(InputError, match="support"):
        PointCloud(np.random.default_rng(0).normal(size=(100, 3)), support=bad)


def test_the_cli_refuses_a_bad_plane_in_one_line(tmp_path: Path) -> None:
    ball = trimesh.creation.icosphere(3, radius=0.05)
    view = _view(ball, (0.3, 0.0, 0.25), None)
    np.savez(tmp_path / "view.npz", depth=view.depth, K=view.K,
             camera_to_world=view.camera_to_world, support=np.array([0.0, 0.0, 0.0, 1.0]))
    run = subprocess.run([sys.executable, "-m", "handlegrasp", "grasp", "--depth",
                          str(tmp_path / "view.npz")], capture_output=True, text=True, check=False)
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "support" in lines[0]


def test_the_plane_goes_into_the_object_frame() -> None:
    rng = np.random.default_rng(6)
    frame = ObjectFrame.from_points(rng.normal(size=(200, 3)) * [3.0, 2.0, 1.0] + [1, 2, 3])
    plane = check_support([0.3, -0.2, 0.9, 0.4])
    size = 2.5
    local = support_in_frame(plane, frame.to_local, frame.directions_to_local, size)
    points = rng.normal(size=(20, 3))
    np.testing.assert_allclose(height_above(local, frame.to_local(points) / size),
                               height_above(plane, points) / size, atol=EXACT)


def test_a_camera_under_the_plane_is_refused() -> None:
    ball = trimesh.creation.icosphere(3, radius=0.05)
    view = _view(ball, (0.3, 0.0, 0.25), None)
    cloud = view.point_cloud()
    with pytest.raises(InputError, match="flip the plane"):
        take_apart(cloud.points, camera=cloud.camera, support=[0, 0, -1, -0.05], partial=True)
