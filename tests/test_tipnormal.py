"""The fingertip's contact normal (handlegrasp.synthesis.tipnormal): known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from handlegrasp.synthesis.config import SynthesisConfig
from handlegrasp.synthesis.contacts import sample_contacts
from handlegrasp.synthesis.pinch import flatness
from handlegrasp.synthesis.tipnormal import (
    centre_flatness,
    face_cloud,
    fingertip_normals,
    patch_normals,
)

BISECT_TOL = math.radians(2.0)  # the mean on a ridge vs the bisector of its two faces
SMOOTH_TOL = math.radians(1.0)  # the mean on a fine cylinder vs the face normal
ON = SynthesisConfig(tip_angle=math.radians(8.0))  # the normals rule on (off by default)
FLAT_TOL = 0.01  # a patch's flatness vs its bound (a few hundred samples in the patch)


def _cloud(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """The mesh's (m, 3, 3) triangles and (m, 3) face normals."""
    return np.asarray(mesh.triangles, dtype=float), np.asarray(mesh.face_normals, dtype=float)


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.arccos(np.clip(np.einsum("ij,ij->i", a, b), -1.0, 1.0))


def test_prism_ridge_bisects_its_two_faces() -> None:
    """On an 8-sided prism (radius 13 mm, faces 45 degrees apart) a sample on a ridge between
    two faces, with either face's normal, gets the bisector of the two."""
    sides, radius, patch = 8, 0.013, 0.003  # the patch reaches only the ridge's two faces
    prism = trimesh.creation.cylinder(radius, 0.2, sections=sides)
    cloud, cloud_n = _cloud(prism)
    corner = np.array([radius, 0.0, 0.0])  # a vertex of the polygon: a ridge along z
    step = 2 * math.pi / sides
    faces = np.array([[math.cos(a), math.sin(a), 0.0] for a in (step / 2, -step / 2)])
    points = np.vstack([corner, corner])
    got = fingertip_normals(points, faces, cloud, cloud_n, patch, config=ON)
    assert np.all(_angle(got, np.array([[1.0, 0.0, 0.0]] * 2)) < BISECT_TOL)


def test_fine_cylinder_keeps_the_face_normal() -> None:
    """On a 256-sided cylinder the patch's mean is the face normal within a tolerance, and the
    tip_angle rule keeps the face normals bit for bit."""
    cyl = trimesh.creation.cylinder(0.013, 0.2, sections=256)
    cloud, cloud_n = _cloud(cyl)
    rng = np.random.default_rng(1)
    tri = np.asarray(cyl.triangles, dtype=float)
    pts, nrm, _ = sample_contacts(tri, np.asarray(cyl.face_normals), 400, rng)
    side = np.abs(nrm[:, 2]) < 0.5
    side &= np.abs(pts[:, 2]) < 0.08  # away from the caps' edges
    pts, nrm = pts[side], nrm[side]
    mean = patch_normals(pts, nrm, cloud, cloud_n, 0.0044)
    assert np.all(_angle(mean, nrm) < SMOOTH_TOL)
    got = fingertip_normals(pts, nrm, cloud, cloud_n, 0.0044, config=ON)
    assert np.array_equal(got, nrm)


def test_thin_plate_sides_are_never_averaged() -> None:
    """A 1 mm plate: a patch 5 mm wide covers both sides, yet each side keeps its own normal
    (the far side faces away by far more than sharp_angle)."""
    plate = trimesh.creation.box([0.1, 0.1, 0.001])
    cloud, cloud_n = _cloud(plate)
    points = np.array([[0.0, 0.0, 0.0005], [0.01, 0.0, -0.0005]])
    faces = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    mean = patch_normals(points, faces, cloud, cloud_n, 0.005)
    assert np.allclose(mean, faces, atol=1e-9)


def test_box_edge_stays_sharp() -> None:
    """Next to a box's 90-degree edge the other face is not averaged in."""
    box = trimesh.creation.box([0.05, 0.05, 0.05])
    cloud, cloud_n = _cloud(box)
    point = np.array([[0.025, 0.0, 0.024]])  # on the +x face, 1 mm below the top edge
    face = np.array([[1.0, 0.0, 0.0]])
    assert np.allclose(patch_normals(point, face, cloud, cloud_n, 0.005), face, atol=1e-9)


def test_face_cloud_keeps_area_and_bounds_pieces() -> None:
    """face_cloud cuts a long thin strip into pieces no longer than asked, area kept."""
    strip = np.array([[[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.0, 0.001, 0.0]]])
    centres, area, rows = face_cloud(strip, 0.01)
    assert area.sum() == pytest.approx(0.5 * 0.2 * 0.001, rel=1e-9)
    assert np.all(rows == 0) and len(centres) >= 20
    assert np.all((centres[:, 0] >= 0) & (centres[:, 0] <= 0.2))


def test_off_switch_and_config_range() -> None:
    """tip_angle = pi keeps every face normal; out of [0, pi] is refused."""
    prism = trimesh.creation.cylinder(0.013, 0.2, sections=8)
    cloud, cloud_n = _cloud(prism)
    point, face = np.array([[0.013, 0.0, 0.0]]), np.array([[math.cos(0.39), math.sin(0.39), 0]])
    off = SynthesisConfig(tip_angle=math.pi)
    assert np.array_equal(fingertip_normals(point, face, cloud, cloud_n, 0.003, config=off),
                          face)
    from handlegrasp.errors import InputError

    with pytest.raises(InputError):
        SynthesisConfig(tip_angle=-0.1)


def _samples(mesh: trimesh.Trimesh, count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    pts, nrm, _ = sample_contacts(*_cloud(mesh), count, np.random.default_rng(seed))
    return pts, nrm


def test_centre_flatness_on_a_thin_rod() -> None:
    """A 3 mm rod under a 8.8 mm fingertip (patch 4.4 mm): the surface patch wraps a third of
    the way round (flatness under cos 30 degrees), while the fingertip's centre, moved 4.4 mm
    over the offset surface of radius 11.8 mm, turns the normal by at most ~21 degrees: its
    flatness is at least cos(4.4 / 11.8)."""
    rod = trimesh.creation.cylinder(0.003, 0.2, sections=128)
    cloud, cloud_n = _samples(rod, 20000, 0)
    pts, nrm = _samples(rod, 200, 1)
    keep = (np.abs(nrm[:, 2]) < 0.5) & (np.abs(pts[:, 2]) < 0.08)
    pts, nrm = pts[keep], nrm[keep]
    tip, patch = 0.0088, 0.0044
    surface = flatness(pts, nrm, cloud, cloud_n, patch)
    centre = centre_flatness(pts, nrm, cloud, cloud_n, tip, patch)
    assert np.median(surface) < math.cos(math.radians(30.0))
    assert np.all(centre >= math.cos(patch / (0.003 + tip)) - FLAT_TOL)


def test_centre_flatness_on_a_flat_face_and_a_thin_plate() -> None:
    """On a 1 mm plate's face the centre flatness is 1 (the far side's centres lie 2 r + 1 mm
    away and never enter), as is the surface flatness."""
    plate = trimesh.creation.box([0.1, 0.1, 0.001])
    cloud, cloud_n = _samples(plate, 20000, 0)
    points = np.array([[0.0, 0.0, 0.0005], [0.01, 0.0, -0.0005]])
    faces = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    got = centre_flatness(points, faces, cloud, cloud_n, 0.0088, 0.0044)
    assert np.allclose(got, 1.0, atol=1e-9)
