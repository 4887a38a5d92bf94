"""Superquadric recovery: known answers, rigid-motion invariance, Jacobian, bad inputs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from handlegrasp.errors import FitError
from handlegrasp.superquadric import (
    FitConfig,
    Superquadric,
    bbox_diagonal,
    chamfer_distance,
    fit,
    fit_with_info,
    max_curvature,
)
from handlegrasp.superquadric.axes import normal_axes, principal_axes, smallest_eigenvectors
from handlegrasp.superquadric.lm import project
from handlegrasp.superquadric.residual import residuals
from handlegrasp.superquadric.rotation import euler_zyz_to_matrix, rotvec_to_matrix

N_POINTS = 1000  # points sampled for a fit
N_CHECK = 20000  # samples per surface for the Chamfer distance (floor ~3e-5 of the diagonal)
CLEAN_TOL = 2e-4  # Chamfer/diagonal of a fit to exact surface points (fits are exact)
NOISE = 0.005  # Gaussian noise, fraction of the bounding-box diagonal (the benchmark's case)
NOISY_TOL = 5e-3  # Chamfer/diagonal with that noise: half the 1% target (measured ~0.1%)
MOTION_TOL = 1e-3  # Chamfer/diagonal between fit(moved points) and the moved fit(points)
OUTLIER_TOL = 5e-3  # Chamfer/diagonal with 10% uniform outliers in the bounding box
METRIC_TOL = 0.03  # relative error of the Chamfer distance of two concentric spheres
MISSING_TOL = 5e-3  # Chamfer/diagonal with 30% of the surface unseen (beyond a plane)
AXIS_TOL_DEG = 10.0  # normals' axes vs a box's axes, 250 points, 8 neighbours (measured ~6)
EIGEN_TOL = 1e-9  # 1 - |cos| between closed-form and LAPACK smallest eigenvectors
JAC_TOL = 1e-5  # median relative error analytic vs central differences (h = 1e-6)

KNOWN = {
    "sphere": Superquadric.from_parts(size=(0.5, 0.5, 0.5), shape=(1.0, 1.0)),
    "cylinder": Superquadric.from_parts(size=(0.3, 0.3, 1.0), shape=(0.1, 1.0)),
    "box": Superquadric.from_parts(size=(0.6, 0.4, 0.2), shape=(0.1, 0.1)),
    "tapered": Superquadric.from_parts(size=(0.4, 0.3, 0.8), shape=(0.3, 0.8), taper=(0.6, 0.4)),
    "bent": Superquadric.from_parts(size=(0.15, 0.2, 1.0), shape=(0.5, 1.0), bend=(0.9, 0.5)),
}
# a mug handle: thin tube bent by 2 x 1.75 rad (~200 degrees), beyond a parabola seed's reach
HANDLE = Superquadric.from_parts(size=(0.1, 0.1, 1.0), shape=(0.1, 1.0), bend=(1.75, 0.0))
POSE = {"rotation": (0.4, 1.1, -0.3), "position": (0.3, -2.0, 1.5)}


def error(a: Superquadric, b: Superquadric) -> float:
    """Two-way Chamfer distance over the bounding-box diagonal of ``b`` (the truth)."""
    return chamfer_distance(a, b, n=N_CHECK, rng=0) / bbox_diagonal(b)


def noisy_points(truth: Superquadric, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    points = truth.sample_surface(N_POINTS, rng)
    return points + rng.normal(scale=NOISE * bbox_diagonal(truth), size=points.shape)


def test_chamfer_distance_of_concentric_spheres() -> None:
    # radius r vs 1.01 r: every point is 0.01 r from the other surface; diagonal 2 sqrt(3) r
    small = KNOWN["sphere"]
    big = small.replace(size=small.size * 1.01)
    assert error(big, small) == pytest.approx(0.01 / (2 * np.sqrt(3)), rel=METRIC_TOL)
    assert error(small, small) < CLEAN_TOL / 2


@pytest.mark.parametrize("name", sorted(KNOWN))
def test_known_answers_from_exact_points(name: str) -> None:
    truth = KNOWN[name].replace(**POSE)
    points = truth.sample_surface(N_POINTS, np.random.default_rng(1))
    got = fit(points, rng=0)
    assert error(got, truth) < CLEAN_TOL
    assert got.shape_class == truth.shape_class


@pytest.mark.parametrize("name", ["cylinder", "tapered", "bent"])
def test_known_answers_with_noise(name: str) -> None:
    truth = KNOWN[name].replace(**POSE)
    assert error(fit(noisy_points(truth, 2), rng=0), truth) < NOISY_TOL


def test_strongly_bent_handle() -> None:
    truth = HANDLE.replace(**POSE)
    assert error(fit(noisy_points(truth, 13), rng=0), truth) < NOISY_TOL
    got = fit(truth.sample_surface(N_POINTS, np.random.default_rng(14)), rng=0)
    assert error(got, truth) < CLEAN_TOL


def test_outliers_are_ignored() -> None:
    truth = KNOWN["tapered"].replace(**POSE)
    rng = np.random.default_rng(3)
    points = truth.sample_surface(N_POINTS, rng)
    lo, hi = points.min(0), points.max(0)
    points[: N_POINTS // 10] = rng.uniform(lo, hi, size=(N_POINTS // 10, 3))
    assert error(fit(points, rng=0), truth) < OUTLIER_TOL


@pytest.mark.parametrize("name", ["box", "tapered", "bent"])
def test_one_side_unseen(name: str) -> None:
    truth = KNOWN[name].replace(**POSE)
    points = truth.sample_surface(int(N_POINTS / 0.7), np.random.default_rng(8))
    seen = points[np.argsort(points @ np.array([0.3, -0.8, 0.5]))[:N_POINTS]]
    assert error(fit(seen, rng=0), truth) < MISSING_TOL


def test_closed_form_smallest_eigenvectors() -> None:
    a = np.random.default_rng(9).normal(size=(500, 3, 3))
    c = a @ a.transpose(0, 2, 1)
    got = smallest_eigenvectors(c)
    want = np.linalg.eigh(c)[1][:, :, 0]
    assert np.max(1.0 - np.abs(np.einsum("mi,mi->m", got, want))) < EIGEN_TOL


def test_normal_axes_find_a_box_seen_from_one_side() -> None:
    rot = euler_zyz_to_matrix(0.5, 0.9, -0.4)
    box = KNOWN["box"].replace(rotation=rot)
    points = box.sample_surface(3000, np.random.default_rng(10))
    points = points[points @ rot[:, 0] + points @ rot[:, 1] < 0.3]  # a corner region unseen
    axes = normal_axes(points[np.random.default_rng(11).permutation(len(points))])
    moments = principal_axes(points)[2]
    # every box axis is near one of the normals' axes; the moments' axes turn by ~30 degrees
    assert np.all(np.max(np.abs(rot.T @ axes), axis=1) > np.cos(np.radians(AXIS_TOL_DEG)))
    assert not np.all(np.max(np.abs(rot.T @ moments), axis=1) > np.cos(np.radians(AXIS_TOL_DEG)))


def test_fit_moves_with_a_rigid_motion_of_the_points() -> None:
    truth = KNOWN["bent"].replace(taper=(0.3, -0.2), **POSE)
    points = noisy_points(truth, 4)
    motion = np.eye(4)
    motion[:3, :3] = euler_zyz_to_matrix(2.0, 0.7, -1.3)
    motion[:3, 3] = (5.0, -3.0, 0.5)
    moved = points @ motion[:3, :3].T + motion[:3, 3]
    direct = fit(moved, rng=0)
    carried = fit(points, rng=0).transformed(motion)
    assert error(direct, carried) < MOTION_TOL


@pytest.mark.parametrize("factor", [1e-4, 1e4])
def test_fit_scales_with_the_points(factor: float) -> None:
    truth = KNOWN["tapered"].replace(**POSE)
    points = noisy_points(truth, 12)
    direct = fit(points * factor, rng=0)
    carried = fit(points, rng=0).scaled(factor)
    assert error(direct, carried) < MOTION_TOL


def test_fit_is_deterministic_given_the_rng() -> None:
    points = KNOWN["tapered"].sample_surface(N_POINTS, np.random.default_rng(5))
    np.testing.assert_array_equal(fit(points, rng=7).params, fit(points, rng=7).params)


def test_fit_with_info_reports_a_small_residual_for_exact_points() -> None:
    truth = KNOWN["box"].replace(**POSE)
    info = fit_with_info(truth.sample_surface(N_POINTS, np.random.default_rng(6)), rng=0)
    assert info.rms < CLEAN_TOL * bbox_diagonal(truth)
    assert info.seconds > 0 and info.iterations >= 1 and info.config == FitConfig()


@pytest.mark.parametrize("cost", ["radial", "solina"])
def test_jacobian_matches_finite_differences(cost: str) -> None:
    rng = np.random.default_rng(7)
    shape = np.array(
        [
            [0.8, 0.6, 1.1, 0.5, 0.7, 0.3, -0.2, 0.2, -0.1],
            [0.4, 0.9, 0.7, 1.4, 0.3, -0.6, 0.5, 0.0, 0.0],  # straight: k = 0 exactly
            [0.5, 0.5, 1.2, 0.2, 1.2, 0.8, 0.4, -0.3, 0.4],
        ]
    )
    project(shape, (1e-3, 20.0))
    rot = rotvec_to_matrix(rng.normal(size=(3, 3)))
    trans = rng.normal(scale=0.1, size=(3, 3))
    points = rng.normal(scale=0.7, size=(300, 3))
    _, jac = residuals(shape, rot, trans, points, cost=cost)
    h = 1e-6

    def r_at(s: np.ndarray, rr: np.ndarray, t: np.ndarray) -> np.ndarray:
        return residuals(s, rr, t, points, cost=cost, jacobian=False)[0]

    for col in range(15):
        step = np.zeros((3, 3))
        if col < 9:
            d = np.zeros_like(shape)
            d[:, col] = h
            plus, minus = r_at(shape + d, rot, trans), r_at(shape - d, rot, trans)
        elif col < 12:
            step[:, col - 9] = h
            plus = r_at(shape, rot @ rotvec_to_matrix(step), trans)
            minus = r_at(shape, rot @ rotvec_to_matrix(-step), trans)
        else:
            step[:, col - 12] = h
            shift = np.einsum("sij,sj->si", rot, step)
            plus, minus = r_at(shape, rot, trans + shift), r_at(shape, rot, trans - shift)
        fd = (plus - minus) / (2 * h)
        scale = np.abs(fd) + np.abs(jac[:, col]) + 1e-8
        assert np.median(np.abs(fd - jac[:, col]) / scale) < JAC_TOL, col


@pytest.mark.parametrize(
    ("points", "reason"),
    [
        (np.random.default_rng(0).normal(size=(19, 3)), "at least 20 points"),
        (np.full((50, 3), np.nan), "finite"),
        (np.random.default_rng(0).normal(size=(50, 2)), r"shape \(n, 3\)"),
        ("not points", "array of numbers|shape"),
        (np.ones((50, 3)), "same point"),
        (np.outer(np.linspace(0, 1, 50), [1.0, 2.0, 3.0]), "collinear"),
        (np.c_[np.random.default_rng(0).normal(size=(50, 2)), np.zeros(50)], "coplanar"),
    ],
)
def test_bad_inputs_raise_fit_error_with_reason(points: object, reason: str) -> None:
    with pytest.raises(FitError, match=reason):
        fit(points)  # type: ignore[arg-type]


def test_bad_config_raises() -> None:
    with pytest.raises(FitError, match="cost"):
        FitConfig(cost="euclid")
    with pytest.raises(FitError, match="bend_seeds"):
        FitConfig(bend_seeds=("spiral",))
    for planes in (((0, 1),), ((0, 0, 1),), ()):
        with pytest.raises(FitError, match="arc_planes"):
            FitConfig(arc_planes=planes)
    assert FitConfig(arc_planes=((1, 2, 0),)).arc_planes == ((1, 2, 0),)


@settings(max_examples=15, deadline=None)
@given(
    size=st.tuples(*[st.floats(0.1, 1.0)] * 3),
    shape=st.tuples(st.floats(0.1, 1.9), st.floats(0.1, 1.9)),
    taper=st.tuples(st.floats(-0.8, 0.8), st.floats(-0.8, 0.8)),
    bend=st.tuples(st.floats(0.0, 0.9), st.floats(-np.pi, np.pi)),
    rotvec=st.tuples(*[st.floats(-3.0, 3.0)] * 3),
    seed=st.integers(0, 2**16),
)
def test_never_fails_on_valid_input(
    size: tuple, shape: tuple, taper: tuple, bend: tuple, rotvec: tuple, seed: int
) -> None:
    k = bend[0] * max_curvature(*size, *taper, bend[1])
    truth = Superquadric.from_parts(
        size, shape, taper, (k, bend[1]), rotvec_to_matrix(np.array(rotvec)), (1.0, 2.0, 3.0)
    )
    rng = np.random.default_rng(seed)
    points = truth.sample_surface(300, rng)
    points += rng.normal(scale=0.01 * bbox_diagonal(truth), size=points.shape)
    got = fit(points, rng=rng)  # raises nothing; the result is a valid Superquadric
    assert np.all(np.isfinite(got.params))
