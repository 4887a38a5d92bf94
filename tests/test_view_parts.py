"""A single view's parts on known answers: a strip of a cylinder seen from one side gets a
superquadric of the cylinder's radius, a part's seams on an open surface are its two ends, and a
cloud thinned then smoothed is the cloud smoothed then thinned."""

from __future__ import annotations

import numpy as np
import trimesh

from handlegrasp.handle.nohandle import boundary_curves
from handlegrasp.pointcloud import PointCloud
from handlegrasp.superquadric.parts import fit_parts_explained
from handlegrasp.view_denoise import smooth_cloud
from handlegrasp.view_surface import thin

# The strip's fitted radii: within this share of the cylinder's.
RADIUS_RTOL = 0.05


def _cylinder_strip(degrees: float) -> trimesh.Trimesh:
    """The side of a cylinder (radius 0.05, length 1 along z) where its outward normal lies
    within degrees / 2 of +y: what a camera on the +y axis sees of it, less the grazing rim."""
    cyl = trimesh.creation.cylinder(radius=0.05, height=1.0, sections=96)
    n = cyl.face_normals
    keep = (n[:, 1] > np.cos(np.radians(degrees / 2))) & (np.abs(n[:, 2]) < 0.5)
    return trimesh.Trimesh(cyl.vertices, cyl.faces[keep], process=False)


def test_a_third_of_a_cylinder_fits_its_radius_when_seen_from_one_side() -> None:
    strip = _cylinder_strip(120.0)
    faces = [np.arange(len(strip.faces))]
    (closed_fit, why), = fit_parts_explained(strip, faces, np.random.default_rng(0))
    assert closed_fit is None and "spans" in why        # the radial fit swells behind the strip
    (sq, why), = fit_parts_explained(strip, faces, np.random.default_rng(0), partial=True)
    assert why is None
    np.testing.assert_allclose(sorted(sq.params[:3])[:2], 0.05, rtol=RADIUS_RTOL)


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
