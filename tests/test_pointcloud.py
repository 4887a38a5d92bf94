"""Point clouds and depth views as input: the value types refuse bad input with clear errors,
normals are estimated towards the camera, depth images back-project where they should,
point-cloud files load, and the command line plans from them (exit 2 on bad input)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from handlegrasp import PointCloud, load_mesh
from handlegrasp.cli import main
from handlegrasp.depth import DepthView, load_depth
from handlegrasp.errors import HandleGraspError, InputError, MeshError
from handlegrasp.pointcloud import (
    MIN_POINTS,
    estimate_normals,
    is_point_cloud_file,
    load_point_cloud,
)

# PCA normals of points exactly on a plane are its normal up to rounding.
PLANE_NORMAL_ATOL = 1e-9
# Back-projection is a few float operations per pixel: exact up to rounding (metres).
BACKPROJECT_ATOL = 1e-12
# Float32 PLY coordinates round-trip to ~6e-8 relative; points are ~1 m from the origin here.
PLY_ATOL = 1e-6


def _grid(n: int = 12) -> np.ndarray:
    """(n*n, 3) points of a 10 cm square at z = 0.5, seen from the origin."""
    x, y = np.meshgrid(np.linspace(-0.05, 0.05, n), np.linspace(-0.05, 0.05, n))
    return np.stack([x.ravel(), y.ravel(), np.full(n * n, 0.5)], axis=1)


def _view(h: int = 24, w: int = 32, z: float = 0.5) -> DepthView:
    f = 30.0
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1.0]])
    pose = np.eye(4)
    pose[:3, :3] = trimesh.transformations.rotation_matrix(0.7, [1, 2, 3])[:3, :3]
    pose[:3, 3] = [0.1, -0.2, 0.3]
    return DepthView(np.full((h, w), z), K, pose)


@pytest.mark.parametrize("points, match", [
    (np.zeros((0, 3)), "empty"),
    (np.full((100, 3), np.nan), "finite"),
    (np.vstack([_grid(), [[np.inf, 0, 0]]]), "finite: 1 of 145"),
    (_grid(5), f"fewer than the {MIN_POINTS}"),
    (np.zeros((100, 2)), r"shape \(N, 3\)"),
    (np.zeros((100, 3)), "same point"),
])
def test_point_cloud_refuses_bad_points(points: np.ndarray, match: str) -> None:
    with pytest.raises(InputError, match=match):
        PointCloud(points)


def test_point_cloud_refuses_bad_normals_and_camera() -> None:
    pts = _grid()
    with pytest.raises(InputError, match=r"normals must have shape \(144, 3\)"):
        PointCloud(pts, normals=np.zeros((10, 3)))
    with pytest.raises(InputError, match="unit vectors"):
        PointCloud(pts, normals=np.full((144, 3), 2.0))
    with pytest.raises(InputError, match=r"camera must have shape \(3,\)"):
        PointCloud(pts, camera=[0, 0])
    assert isinstance(InputError("x"), HandleGraspError)


def test_normals_of_a_plane_point_at_the_camera() -> None:
    pts = _grid()
    towards = PointCloud(pts).with_normals().normals          # camera at the origin: -z
    np.testing.assert_allclose(towards, np.tile([0, 0, -1.0], (len(pts), 1)),
                               atol=PLANE_NORMAL_ATOL)
    away = estimate_normals(pts, np.array([0, 0, 2.0]))        # camera behind the plane: +z
    np.testing.assert_allclose(away, np.tile([0, 0, 1.0], (len(pts), 1)), atol=PLANE_NORMAL_ATOL)


def test_rigid_motion_moves_points_normals_and_camera() -> None:
    cloud = PointCloud(_grid(), camera=[0, 0, 0]).with_normals()
    m = trimesh.transformations.rotation_matrix(1.1, [0, 1, 1], point=[0.2, 0, 0])
    moved = cloud.transformed(m)
    np.testing.assert_allclose(moved.camera, m[:3, 3], atol=BACKPROJECT_ATOL)
    np.testing.assert_allclose(moved.with_normals().normals, cloud.normals @ m[:3, :3].T,
                               atol=PLANE_NORMAL_ATOL)


def test_depth_back_projects_a_fronto_parallel_plane() -> None:
    view = _view()
    cam = view.camera_points()
    np.testing.assert_allclose(cam[..., 2], 0.5, atol=BACKPROJECT_ATOL)
    # the principal point's pixel row and column: x grows with the column, y with the row
    assert cam[0, -1, 0] > 0 > cam[0, 0, 0] and cam[-1, 0, 1] > 0 > cam[0, 0, 1]
    cloud = view.point_cloud()
    world = cam.reshape(-1, 3) @ view.camera_to_world[:3, :3].T + view.camera_to_world[:3, 3]
    np.testing.assert_allclose(cloud.points, world, atol=BACKPROJECT_ATOL)
    np.testing.assert_allclose(cloud.camera, [0.1, -0.2, 0.3], atol=0)


def test_depth_treats_zero_and_nan_as_missing() -> None:
    good = _view()
    depth = np.array(good.depth)
    depth[:5] = 0.0
    depth[5, :] = np.nan
    view = DepthView(depth, good.K, good.camera_to_world)
    assert view.valid.sum() == depth.size - 6 * depth.shape[1]


def test_depth_refuses_bad_views() -> None:
    good = _view()
    with pytest.raises(InputError, match="does not match its intrinsics"):
        DepthView(good.depth.T, good.K, good.camera_to_world)     # a transposed image
    bad_k = np.array(good.K)
    bad_k[0, 0] = -1
    with pytest.raises(InputError, match="fx, fy > 0"):
        DepthView(good.depth, bad_k, good.camera_to_world)
    scaled = np.array(good.camera_to_world)
    scaled[:3, :3] *= 1.5
    with pytest.raises(InputError, match="rigid transform"):
        DepthView(good.depth, good.K, scaled)
    mirrored = np.array(good.camera_to_world)
    mirrored[:3, 0] *= -1
    with pytest.raises(InputError, match="determinant"):
        DepthView(good.depth, good.K, mirrored)
    with pytest.raises(InputError, match="negative"):
        DepthView(-good.depth, good.K, good.camera_to_world)
    with pytest.raises(InputError, match="valid pixels"):
        DepthView(np.zeros_like(good.depth), good.K, good.camera_to_world)


def test_point_cloud_files(tmp_path) -> None:
    pts = _grid() + [0.3, 0.2, 0.4]
    normals = np.tile([0, 0, -1.0], (len(pts), 1))
    np.save(tmp_path / "a.npy", np.hstack([pts, normals]))
    np.savetxt(tmp_path / "a.xyz", pts, header="x y z")
    trimesh.PointCloud(pts).export(tmp_path / "a.ply")
    trimesh.creation.box().export(tmp_path / "box.ply")
    six = load_point_cloud(tmp_path / "a.npy")
    np.testing.assert_allclose(six.normals, normals, atol=0)
    np.testing.assert_allclose(load_point_cloud(tmp_path / "a.xyz").points, pts, atol=1e-15)
    np.testing.assert_allclose(load_point_cloud(tmp_path / "a.ply").points, pts, atol=PLY_ATOL)
    assert is_point_cloud_file(tmp_path / "a.ply") and not is_point_cloud_file(
        tmp_path / "box.ply")
    with pytest.raises(MeshError, match="point cloud"):   # load_mesh still needs faces
        load_mesh(tmp_path / "a.ply")
    np.save(tmp_path / "bad.npy", np.zeros((100, 4)))
    with pytest.raises(MeshError, match=r"\(N, 3\) points or \(N, 6\)"):
        load_point_cloud(tmp_path / "bad.npy")
    np.savez(tmp_path / "v.npz", depth=np.ones((4, 4)))
    with pytest.raises(MeshError, match=r"missing array\(s\) \['K', 'camera_to_world'\]"):
        load_depth(tmp_path / "v.npz")


def _ball_view(h: int = 24, w: int = 32) -> DepthView:
    """A 5 cm ball 0.4 m in front of a camera at the origin, ray-cast exactly."""
    f = 90.0
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1.0]])
    v, u = np.mgrid[0:h, 0:w].astype(float)
    d = np.stack([(u - K[0, 2]) / f, (v - K[1, 2]) / f, np.ones_like(u)], axis=-1)
    centre, r = np.array([0, 0, 0.4]), 0.05
    a, b = (d * d).sum(-1), -2 * d @ centre
    disc = b * b - 4 * a * (centre @ centre - r * r)
    z = np.where(disc > 0, (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a), 0.0)
    return DepthView(z, K, np.eye(4))


def test_cli_plans_from_cloud_files_and_depth(tmp_path, capsys) -> None:
    cloud = np.asarray(_ball_view().point_cloud().points)  # the camera at the origin
    trimesh.PointCloud(cloud).export(tmp_path / "cap.ply")
    assert main(["grasp", str(tmp_path / "cap.ply"), "--json", "-"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert len(plan["observed"]) == 4   # a ball's cap: fingers on it and on its fitted back
    assert any(n.startswith("single view: a cloud of") for n in plan["notes"])
    assert any("seen from the origin" in n for n in plan["notes"])
    _ball_view().to_npz(tmp_path / "ball.npz")
    assert main(["grasp", "--depth", str(tmp_path / "ball.npz"), "--json", "-"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["input_path"] == str(tmp_path / "ball.npz") and len(plan["observed"]) == 4
    assert any(n.startswith("single view: a 32x24 depth image, ") for n in plan["notes"])
    view = _view()
    np.savez(tmp_path / "bad.npz", depth=view.depth.T, K=view.K,
             camera_to_world=view.camera_to_world)
    capsys.readouterr()
    assert main(["grasp", "--depth", str(tmp_path / "bad.npz")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and "intrinsics" in err[0]
    np.save(tmp_path / "nan.npy", np.full((100, 3), np.nan))
    assert main(["grasp", str(tmp_path / "nan.npy")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and "finite" in err[0]
    np.save(tmp_path / "few.npy", cloud[:10])
    assert main(["grasp", str(tmp_path / "few.npy")]) == 2
    assert "fewer than" in capsys.readouterr().err
