"""A single view's parts on known answers: a part's seams on an open surface are its two ends,
and a cloud thinned then smoothed is the cloud smoothed then thinned."""

from __future__ import annotations

import numpy as np
import trimesh

from handlegrasp.handle.nohandle import boundary_curves
from handlegrasp.pointcloud import PointCloud
from handlegrasp.view_denoise import smooth_cloud
from handlegrasp.view_surface import thin


def _grid(n: int = 12) -> trimesh.Trimesh:
    """An open square of n x n cells, two triangles each, in the z = 0 plane."""
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0), indexing="ij")
    vertices = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[:-1, 1:], idx[1:, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                            np.stack([b, d, c], -1).reshape(-1, 3)])
    return trimesh.Trimesh(vertices, faces, process=False)


def test_the_seams_of_a_strip_across_an_open_surface_are_its_two_ends() -> None:
    mesh = _grid(12)
    centres = np.asarray(mesh.triangles_center)
    strip = np.flatnonzero((centres[:, 0] > 4) & (centres[:, 0] < 8))   # x in [4, 8], all y
    np.testing.assert_allclose(boundary_curves(mesh, strip), [32.0])   # one loop round it
    np.testing.assert_allclose(boundary_curves(mesh, strip, shared=True), [12.0, 12.0])


def test_shared_curves_of_a_closed_mesh_are_all_its_curves() -> None:
    ball = trimesh.creation.icosphere(3)
    cap = np.flatnonzero(np.asarray(ball.triangles_center)[:, 2] > 0.3)
    np.testing.assert_array_equal(boundary_curves(ball, cap, shared=True),
                                  boundary_curves(ball, cap))


def test_thin_keeps_each_point_no_earlier_kept_point_is_near() -> None:
    from scipy.spatial.distance import cdist

    points = np.random.default_rng(4).random((600, 2))
    keep = thin(points, 150)
    assert 100 < len(keep) < 300
    d = cdist(points, points[keep])
    radius = d[keep][~np.eye(len(keep), dtype=bool)].min()
    for i in np.setdiff1d(np.arange(len(points)), keep):   # each dropped point: near an
        assert (d[i, keep < i] <= radius + 1e-12).any()     # earlier kept one


def test_a_subset_smoothed_against_the_whole_cloud_is_the_whole_smoothed() -> None:
    rng = np.random.default_rng(2)
    uv = rng.uniform(-0.05, 0.05, (3000, 2))
    points = np.column_stack([uv, 0.5 + 0.2 * uv[:, 0] + rng.normal(0, 0.001, len(uv))])
    cloud = PointCloud(points, camera=np.zeros(3))
    subset = np.arange(0, len(points), 7)
    np.testing.assert_array_equal(smooth_cloud(cloud, subset).points,
                                  smooth_cloud(cloud).points[subset])
