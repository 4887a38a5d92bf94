"""The superquadric model: contract formulas, inverse deformation, sampling, mesh, validation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from handlegrasp.errors import InputError
from handlegrasp.superquadric import (
    SHAPE_NAMES,
    Superquadric,
    max_curvature,
    representative_shapes,
)
from handlegrasp.superquadric.rotation import euler_zyz_to_matrix, matrix_to_euler_zyz

ON_SURFACE_TOL = 1e-9  # |F - 1| for exact surface points: only float rounding remains
ROUNDTRIP_TOL = 1e-10  # to_canonical(to_world(q)) == q: closed-form inverse, rounding only
AREA_FRACTION_TOL = 0.02  # box face shares from 20k points: binomial sd ~0.004, margin 5 sd
SPHERE_VOLUME_TOL = 0.01  # relative; a 48-ring inscribed polyhedron loses ~0.3% volume

DEFORMED = Superquadric.from_parts(
    size=(0.3, 0.2, 1.0),
    shape=(0.5, 0.7),
    taper=(0.4, -0.3),
    bend=(1.2, 0.7),
    rotation=(0.2, 0.4, 0.6),
    position=(1.0, -1.0, 0.5),
)


def _design_forward(sq: Superquadric, q: np.ndarray) -> np.ndarray:
    """docs/ARCHITECTURE.md, "Superquadric parameters", written out literally (with 1/k), as
    the reference for to_world."""
    a1, a2, a3, e1, e2, kx, ky, k, alpha, phi, theta, psi, px, py, pz = sq.params
    x = (kx * q[:, 2] / a3 + 1) * q[:, 0]
    y = (ky * q[:, 2] / a3 + 1) * q[:, 1]
    z = q[:, 2]
    beta = np.arctan2(y, x)
    r = np.cos(alpha - beta) * np.hypot(x, y)
    gamma = z * k
    big_r = 1 / k - np.cos(gamma) * (1 / k - r)
    bx = x + np.cos(alpha) * (big_r - r)
    by = y + np.sin(alpha) * (big_r - r)
    bz = np.sin(gamma) * (1 / k - r)
    rot = euler_zyz_to_matrix(phi, theta, psi)
    return np.stack([bx, by, bz], 1) @ rot.T + np.array([px, py, pz])


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _ry(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def test_forward_matches_design_formulas():
    q = np.random.default_rng(1).uniform(-0.3, 0.3, size=(200, 3))
    np.testing.assert_allclose(DEFORMED.to_world(q), _design_forward(DEFORMED, q), atol=1e-12)


def test_rotation_is_rz_ry_rz():
    phi, theta, psi = 0.3, -1.1, 2.0
    expected = _rz(phi) @ _ry(theta) @ _rz(psi)
    np.testing.assert_allclose(euler_zyz_to_matrix(phi, theta, psi), expected, atol=1e-15)


@pytest.mark.parametrize("angles", [(0.3, 1.1, -2.0), (1.0, 0.0, 0.5), (-2.0, np.pi, 0.7)])
def test_euler_roundtrip(angles):
    r = euler_zyz_to_matrix(*angles)
    np.testing.assert_allclose(euler_zyz_to_matrix(*matrix_to_euler_zyz(r)), r, atol=1e-12)


def test_inverse_deformation_is_exact():
    q = np.random.default_rng(2).uniform(-0.25, 0.25, size=(500, 3)) * [1, 1, 4]
    back = DEFORMED.to_canonical(DEFORMED.to_world(q))
    np.testing.assert_allclose(back, q, atol=ROUNDTRIP_TOL)


def test_straight_limit_of_bending_is_continuous():
    q = np.random.default_rng(3).uniform(-0.3, 0.3, size=(50, 3))
    straight = DEFORMED.replace(bend=(0.0, 0.7)).to_world(q)
    tiny = DEFORMED.replace(bend=(1e-9, 0.7)).to_world(q)
    np.testing.assert_allclose(tiny, straight, atol=1e-8)


@pytest.mark.parametrize("name", SHAPE_NAMES)
def test_samples_and_mesh_vertices_lie_on_surface(name):
    sq = representative_shapes()[name].replace(rotation=(0.3, 1.0, -0.5), position=(1, 2, 3))
    pts = sq.sample_surface(1000, np.random.default_rng(0))
    assert pts.shape == (1000, 3)
    assert np.max(np.abs(sq.inside_outside(pts) - 1.0)) < ON_SURFACE_TOL
    mesh = sq.to_mesh(24)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    assert np.max(np.abs(sq.inside_outside(mesh.vertices) - 1.0)) < ON_SURFACE_TOL
    assert sq.shape_class == name


def test_inside_outside_sign():
    rng = np.random.default_rng(4)
    surf = DEFORMED.to_canonical(DEFORMED.sample_surface(300, rng))
    inner = DEFORMED.inside_outside(DEFORMED.to_world(0.8 * surf))
    outer = DEFORMED.inside_outside(DEFORMED.to_world(1.2 * surf))
    assert np.all(inner < 1.0) and np.all(outer > 1.0)
    assert DEFORMED.inside_outside(DEFORMED.position[None])[0] == 0.0


def test_sphere_mesh_volume_and_defaults():
    sphere = Superquadric.from_parts()
    np.testing.assert_allclose(sphere.params[:5], 1.0)
    mesh = sphere.to_mesh(48)
    assert mesh.volume == pytest.approx(4 / 3 * np.pi, rel=SPHERE_VOLUME_TOL)


def test_box_sampling_is_area_uniform():
    a = np.array([0.5, 0.3, 1.0])
    box = Superquadric.from_parts(size=a, shape=(0.1, 0.1))
    pts = box.sample_surface(20000, np.random.default_rng(5))
    face_area = 8 * np.array([a[1] * a[2], a[0] * a[2], a[0] * a[1]])  # faces normal to x, y, z
    expected = face_area / face_area.sum()
    # assign each point to the face it is closest to (relative distance to the size)
    face = np.argmax(np.abs(pts) / a, axis=1)
    got = np.bincount(face, minlength=3) / len(pts)
    np.testing.assert_allclose(got, expected, atol=AREA_FRACTION_TOL)


def test_sampling_is_deterministic_under_seed():
    a = DEFORMED.sample_surface(100, np.random.default_rng(7))
    b = DEFORMED.sample_surface(100, 7)
    np.testing.assert_array_equal(a, b)


def test_rigid_transform_and_scale_move_the_solid():
    rng = np.random.default_rng(8)
    pts = DEFORMED.sample_surface(200, rng)
    m = np.eye(4)
    m[:3, :3] = euler_zyz_to_matrix(0.4, 2.0, -1.0)
    m[:3, 3] = [0.3, -2.0, 1.0]
    moved = DEFORMED.transformed(m)
    np.testing.assert_allclose(moved.inside_outside(pts @ m[:3, :3].T + m[:3, 3]), 1.0, atol=1e-9)
    scaled = DEFORMED.scaled(2.5)
    np.testing.assert_allclose(scaled.inside_outside(2.5 * pts), 1.0, atol=1e-9)
    np.testing.assert_allclose(DEFORMED.transform[:3, 3], DEFORMED.position)


def test_params_are_read_only():
    with pytest.raises(ValueError):
        DEFORMED.params[0] = 2.0


@pytest.mark.parametrize(
    "params, reason",
    [
        (np.ones(14), "shape"),
        (np.r_[np.nan, np.ones(14)], "finite"),
        (np.r_[0.0, 1, 1, 1, 1, np.zeros(10)], "> 0"),
        (np.r_[1, 1, 1, 0.05, 1, np.zeros(10)], "e1"),
        (np.r_[1, 1, 1, 1, 2.5, np.zeros(10)], "e2"),
        (np.r_[1, 1, 1, 1, 1, 1.5, np.zeros(9)], "kx"),
        (np.r_[1, 1, 1, 1, 1, 0, 0, 1.5, np.zeros(7)], "folds"),
    ],
)
def test_invalid_params_raise(params, reason):
    with pytest.raises(InputError, match=reason):
        Superquadric(params)


def test_bad_arguments_raise():
    with pytest.raises(InputError, match="resolution"):
        DEFORMED.to_mesh(2)
    with pytest.raises(InputError, match="points"):
        DEFORMED.inside_outside(np.ones((4, 2)))
    with pytest.raises(InputError, match="n must"):
        DEFORMED.sample_surface(-1)
    with pytest.raises(InputError, match="rigid"):
        DEFORMED.transformed(np.diag([1.0, 1.0, -1.0, 1.0]))


def test_star_import():
    ns: dict = {}
    exec("from handlegrasp.superquadric import *", ns)
    assert "Superquadric" in ns


@settings(max_examples=25, deadline=None)
@given(
    size=st.tuples(*[st.floats(0.05, 2.0)] * 3),
    shape=st.tuples(*[st.floats(0.1, 1.9)] * 2),
    taper=st.tuples(*[st.floats(-1.0, 1.0)] * 2),
    bend_frac=st.floats(0.0, 0.95),
    alpha=st.floats(-np.pi, np.pi),
    euler=st.tuples(*[st.floats(-3.0, 3.0)] * 3),
)
def test_random_valid_superquadrics(size, shape, taper, bend_frac, alpha, euler):
    k = bend_frac * max_curvature(*size, *taper, alpha)
    sq = Superquadric.from_parts(size, shape, taper, (k, alpha), euler, (0.1, 0.2, 0.3))
    pts = sq.sample_surface(200, np.random.default_rng(0))
    assert np.all(np.isfinite(pts))
    assert np.max(np.abs(sq.inside_outside(pts) - 1.0)) < 1e-7
    mesh = sq.to_mesh(8)
    assert mesh.is_watertight and mesh.volume > 0
