"""Walls cut from a cup (open, thin, curved patches) are fitted as thin bent slabs, not as fat
blobs through their points; the ``"normal"`` residual that keeps them thin."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.tubes import points_chamfer
from handlegrasp.errors import FitError
from handlegrasp.superquadric import FitConfig, Superquadric, fit
from handlegrasp.superquadric.arc import arc_start
from handlegrasp.superquadric.axes import principal_axes
from handlegrasp.superquadric.residual import residuals

N_POINTS = 1500  # points per part, as find_handle samples them (FIT_POINTS)
NOISE = 0.002  # Gaussian noise, fraction of the points' bounding-box diagonal
# Two-way Chamfer over the diagonal: measured 0.26-1.7% on the 12 walls of seeds 0-11 (60-180
# degrees, single or double with a 5% gap); the blobs the radial cost preferred: 4.2-11%.
WALL_CHAMFER_TOL = 0.025
THIN = 0.1  # the slab's smallest semi-axis over the wall's radius: measured <= 0.04, blobs >= 0.3
# The code's bend |k| a3 against the wall's half-span: measured 0.87-1.56 times it, blobs ~0
MIN_BEND_SHARE = 0.5
COSINE_TOL = 1e-9  # the "normal" residual on a sphere is the radial one (the ray is normal)
SLAB_DISTANCE_TOL = 0.05  # relative error of the "normal" residual next to a box's face


def cup_wall(seed: int) -> tuple[np.ndarray, np.ndarray, float]:
    """A cylinder wall of radius 1 cut to a random span and height, single or double (a thin
    shell's two faces), with noise: (points (n, 3), true normals (n, 3), half-span)."""
    rng = np.random.default_rng(seed)
    span, height = rng.uniform(np.radians(60), np.radians(180)), rng.uniform(0.5, 2.5)
    gap = float(rng.choice([0.0, 0.05]))
    th = rng.uniform(-span / 2, span / 2, N_POINTS)
    radius = 1.0 + 0.5 * gap * rng.choice([-1.0, 1.0], N_POINTS)
    points = np.c_[radius * np.cos(th), rng.uniform(-height / 2, height / 2, N_POINTS),
                   radius * np.sin(th)]
    normals = np.c_[np.cos(th), np.zeros(N_POINTS), np.sin(th)]
    diag = float(np.linalg.norm(np.ptp(points, axis=0)))
    return points + rng.normal(scale=NOISE * diag, size=points.shape), normals, span / 2


@pytest.mark.parametrize("seed", range(6))
def test_a_cup_wall_is_a_thin_bent_slab(seed: int) -> None:
    points, normals, half_span = cup_wall(seed)
    got: Superquadric = fit(points, rng=0)
    diag = float(np.linalg.norm(np.ptp(points, axis=0)))
    assert points_chamfer(points, normals, got, np.random.default_rng(1)) / diag < WALL_CHAMFER_TOL
    assert min(got.size) < THIN
    assert abs(float(got.params[7])) * float(got.params[2]) > MIN_BEND_SHARE * half_span


def _one(shape: list[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.array([shape], dtype=float), np.eye(3)[None], np.zeros((1, 3))


def test_normal_residual_is_the_radial_one_on_a_sphere() -> None:
    shape, rot, trans = _one([1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    points = np.random.default_rng(0).normal(size=(200, 3))
    radial, _ = residuals(shape, rot, trans, points, cost="radial", jacobian=False)
    normal, _ = residuals(shape, rot, trans, points, cost="normal", jacobian=False)
    assert np.allclose(normal, radial, rtol=COSINE_TOL, atol=COSINE_TOL)


def test_normal_residual_is_the_distance_next_to_a_thin_slab_face() -> None:
    """A point 0.01 off the big face of a 0.02-thick box: the ray from the centre meets the
    face at a grazing angle, so the radial residual is many times the distance."""
    shape, rot, trans = _one([0.02, 1.0, 1.0, 0.1, 0.1, 0.0, 0.0, 0.0, 0.0])
    yz = np.random.default_rng(1).uniform(-0.7, 0.7, size=(100, 2))
    points = np.c_[np.full(100, 0.03), yz]
    radial, _ = residuals(shape, rot, trans, points, cost="radial", jacobian=False)
    normal, _ = residuals(shape, rot, trans, points, cost="normal", jacobian=False)
    assert np.all(np.abs(normal[0] - 0.01) < SLAB_DISTANCE_TOL * 0.01)
    assert np.median(radial[0]) > 10 * 0.01


def test_one_batch_of_radial_and_normal_candidates_is_each_alone() -> None:
    rng = np.random.default_rng(2)
    shape = np.array([[0.8, 0.6, 1.1, 0.5, 0.7, 0.3, -0.2, 0.2, -0.1],
                      [0.05, 0.9, 0.7, 0.3, 0.3, 0.0, 0.0, 0.5, 0.0]])
    rot, trans = np.stack([np.eye(3)] * 2), rng.normal(scale=0.1, size=(2, 3))
    points = rng.normal(scale=0.7, size=(100, 3))
    mixed, jac = residuals(shape, rot, trans, points, cost="radial", normal=np.array([False, True]))
    radial, jac_r = residuals(shape[:1], rot[:1], trans[:1], points, cost="radial")
    normal, jac_n = residuals(shape[1:], rot[1:], trans[1:], points, cost="normal")
    assert np.array_equal(mixed, np.r_[radial, normal])
    assert np.array_equal(jac, np.r_[jac_r, jac_n])


def test_arc_start_refuses_points_around_a_closed_section() -> None:
    """A ball's points surround every circle's centre: no superquadric bends that far."""
    ball = Superquadric.from_parts(size=(1.0, 0.9, 0.8), shape=(1.0, 1.0))
    points = ball.sample_surface(N_POINTS, np.random.default_rng(3))
    centre, scale, axes = principal_axes(points)
    for plane in ((0, 1, 2), (0, 2, 1), (1, 2, 0)):
        assert arc_start((points - centre) / scale, axes, plane) is None


def test_bad_residual_names_raise() -> None:
    for name in ("refine_cost", "arc_cost"):
        with pytest.raises(FitError, match=name):
            FitConfig(**{name: "euclid"})
