"""The 8-number part code: values, canonical order, invariance to pose and uniform scale."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from handlegrasp.coding import CODE_SIZE, part_codes
from handlegrasp.errors import InputError
from handlegrasp.superquadric import Superquadric, max_curvature
from handlegrasp.superquadric.rotation import euler_zyz_to_matrix

CODE_TOL = 1e-9  # codes of the same object in another pose/scale: float rounding only
SAME_SURFACE_TOL = 1e-6  # |F - 1| of one parameterisation at points sampled on the other
N_SURFACE = 500  # points used to check that two parameter vectors give the same surface


def _rz(angle: float) -> np.ndarray:
    return euler_zyz_to_matrix(angle, 0.0, 0.0)


def _rx_pi() -> np.ndarray:
    return np.diag([1.0, -1.0, -1.0])


def _same_surface(one: Superquadric, other: Superquadric) -> None:
    pts = one.sample_surface(N_SURFACE, np.random.default_rng(0))
    np.testing.assert_allclose(other.inside_outside(pts), 1.0, atol=SAME_SURFACE_TOL)


TAPERED_BENT = Superquadric.from_parts(
    size=(0.2, 0.35, 1.0),
    shape=(0.4, 0.8),
    taper=(0.3, -0.5),
    bend=(0.6, 0.4),
    rotation=(0.3, 1.1, -0.7),
    position=(0.5, 0.2, -1.0),
)


def test_code_values_for_a_two_part_object() -> None:
    big = Superquadric.from_parts(size=(2.0, 1.0, 0.5), shape=(0.3, 0.9), taper=(0.2, 0.1))
    small = Superquadric.from_parts(size=(0.1, 0.2, 0.8), shape=(1.0, 0.5), bend=(0.5, 0.0))
    codes = part_codes([big, small])
    assert codes.shape == (2, CODE_SIZE)
    # s = 2.0, the largest size of ALL parts: the small part's sizes are relative to the big one
    np.testing.assert_allclose(codes[0], [0.3, 0.9, 1.0, 0.5, 0.25, 0.2, 0.1, 0.0], atol=CODE_TOL)
    # a2 > a1 on the small part: swapped to a1 >= a2 (no taper to swap); bend = |k| a3 = 0.4
    np.testing.assert_allclose(codes[1], [1.0, 0.5, 0.1, 0.05, 0.4, 0.0, 0.0, 0.4], atol=CODE_TOL)


def test_quarter_turn_about_z_is_the_same_surface_and_code() -> None:
    a1, a2, a3 = TAPERED_BENT.size
    kx, ky = TAPERED_BENT.taper
    k, alpha = TAPERED_BENT.bend
    other = TAPERED_BENT.replace(
        size=(a2, a1, a3),
        taper=(ky, kx),
        bend=(k, alpha - np.pi / 2),
        rotation=TAPERED_BENT.rotation_matrix @ _rz(np.pi / 2),
    )
    _same_surface(TAPERED_BENT, other)
    np.testing.assert_allclose(part_codes([other]), part_codes([TAPERED_BENT]), atol=CODE_TOL)
    assert part_codes([other])[0, 2] >= part_codes([other])[0, 3]  # a1 >= a2


def test_half_turn_about_x_flips_both_tapers_and_keeps_the_code() -> None:
    kx, ky = TAPERED_BENT.taper
    k, alpha = TAPERED_BENT.bend
    other = TAPERED_BENT.replace(
        taper=(-kx, -ky), bend=(k, -alpha), rotation=TAPERED_BENT.rotation_matrix @ _rx_pi()
    )
    _same_surface(TAPERED_BENT, other)
    codes = part_codes([other])
    np.testing.assert_allclose(codes, part_codes([TAPERED_BENT]), atol=CODE_TOL)
    assert codes[0, 5] + codes[0, 6] >= 0.0


def test_negative_curvature_is_the_opposite_bending_plane() -> None:
    k, alpha = TAPERED_BENT.bend
    other = TAPERED_BENT.replace(bend=(-k, alpha + np.pi))
    _same_surface(TAPERED_BENT, other)
    np.testing.assert_allclose(part_codes([other]), part_codes([TAPERED_BENT]), atol=CODE_TOL)


def test_undeformed_equal_exponents_sort_all_three_axes() -> None:
    box = Superquadric.from_parts(size=(0.3, 0.5, 0.2), shape=(0.2, 0.2))
    perm = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # cyclic, det +1
    local = np.linalg.inv(perm) @ np.array([0.3, 0.5, 0.2])
    other = Superquadric.from_parts(size=np.abs(local), shape=(0.2, 0.2), rotation=perm)
    _same_surface(box, other)
    codes = part_codes([box])
    np.testing.assert_allclose(part_codes([other]), codes, atol=CODE_TOL)
    np.testing.assert_allclose(codes[0, 2:5], [0.6, 0.4, 1.0], atol=CODE_TOL)  # a3 largest


def test_z_stays_the_axis_of_a_cylinder() -> None:
    # e1 != e2: swapping z with x would change the surface, so the sizes keep their axes
    cyl = Superquadric.from_parts(size=(0.5, 0.5, 0.2), shape=(0.1, 1.0))
    np.testing.assert_allclose(part_codes([cyl])[0, 2:5], [1.0, 1.0, 0.4], atol=CODE_TOL)


_unit = st.floats(0.0, 1.0, allow_nan=False)
_part = st.tuples(
    st.tuples(st.floats(0.05, 2.0), st.floats(0.05, 2.0), st.floats(0.05, 2.0)),
    st.tuples(st.floats(0.1, 1.9), st.floats(0.1, 1.9)),
    st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)),
    st.tuples(st.floats(-0.95, 0.95), st.floats(-np.pi, np.pi)),
    st.tuples(st.floats(-np.pi, np.pi), st.floats(0.0, np.pi), st.floats(-np.pi, np.pi)),
    st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0), st.floats(-3.0, 3.0)),
)


def _build(spec: tuple) -> Superquadric:
    size, shape, taper, (bend_fraction, alpha), rotation, position = spec
    k = bend_fraction * max_curvature(*size, *taper, alpha)
    return Superquadric.from_parts(size, shape, taper, (k, alpha), rotation, position)


@settings(max_examples=60, deadline=None)
@given(
    parts=st.lists(_part, min_size=1, max_size=4),
    rotation=st.tuples(st.floats(-np.pi, np.pi), st.floats(0.0, np.pi), st.floats(-np.pi, np.pi)),
    shift=st.tuples(st.floats(-5.0, 5.0), st.floats(-5.0, 5.0), st.floats(-5.0, 5.0)),
    scale=st.floats(0.1, 10.0),
)
def test_codes_invariant_to_rigid_motion_and_uniform_scale(
    parts: list, rotation: tuple, shift: tuple, scale: float
) -> None:
    sqs = [_build(p) for p in parts]
    matrix = np.eye(4)
    matrix[:3, :3] = euler_zyz_to_matrix(*rotation)
    matrix[:3, 3] = shift
    moved = [sq.transformed(matrix).scaled(scale) for sq in sqs]
    codes = part_codes(sqs)
    assert codes.shape == (len(sqs), CODE_SIZE)
    np.testing.assert_allclose(part_codes(moved), codes, atol=CODE_TOL, rtol=CODE_TOL)
    assert np.max(codes[:, 2:5]) == pytest.approx(1.0)
    assert np.all(codes[:, 2] >= codes[:, 3]) and np.all(codes[:, 7] >= 0.0)


def test_empty_and_bad_inputs() -> None:
    assert part_codes([]).shape == (0, CODE_SIZE)
    with pytest.raises(InputError, match="Superquadric"):
        part_codes([np.ones(15)])
