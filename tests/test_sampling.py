"""Area-weighted triangle sampling (handlegrasp.sampling): points inside their triangles, spread
by area, and the draws every caller relied on before it had one home."""

from __future__ import annotations

import numpy as np
import pytest

from handlegrasp.errors import InputError
from handlegrasp.sampling import sample_triangles, triangle_areas

# Barycentric coordinates of a point inside its triangle, up to float rounding.
INSIDE_ATOL = 1e-12
# 40000 samples on triangles of areas 1:3: the share of each is within 4 standard errors.
SAMPLES = 40_000
SHARE_ATOL = 4 * np.sqrt(0.25 * 0.75 / SAMPLES)

TRIANGLES = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],  # area 0.5
                      [[0.0, 0.0, 1.0], [3.0, 0.0, 1.0], [0.0, 1.0, 1.0]]])  # area 1.5


def test_points_lie_in_their_triangles_spread_by_area() -> None:
    points, rows = sample_triangles(TRIANGLES, SAMPLES, np.random.default_rng(0))
    assert points.shape == (SAMPLES, 3) and rows.shape == (SAMPLES,)
    np.testing.assert_allclose(triangle_areas(TRIANGLES), [0.5, 1.5])
    assert abs(np.mean(rows == 1) - 0.75) < SHARE_ATOL
    a, b, c = (TRIANGLES[rows, i] for i in range(3))
    # barycentric (u, v) of each point in its (right-angled, axis-aligned) triangle
    u = (points[:, 0] - a[:, 0]) / (b[:, 0] - a[:, 0])
    v = (points[:, 1] - a[:, 1]) / (c[:, 1] - a[:, 1])
    assert (u >= -INSIDE_ATOL).all() and (v >= -INSIDE_ATOL).all()
    assert (u + v <= 1 + INSIDE_ATOL).all()
    np.testing.assert_array_equal(points[:, 2], a[:, 2])


def test_the_draws_are_the_face_picks_then_u_then_v() -> None:
    # the order the fits, the bench planners and the harness drew in before sharing this rule
    count = 17
    points, rows = sample_triangles(TRIANGLES, count, np.random.default_rng(5))
    rng = np.random.default_rng(5)
    want_rows = rng.choice(2, size=count, p=np.array([0.5, 1.5]) / 2.0)
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    t = TRIANGLES[want_rows]
    np.testing.assert_array_equal(rows, want_rows)
    np.testing.assert_array_equal(
        points, t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0]))
    # given areas are used as they are (a caller's mesh.area_faces)
    _, by_given = sample_triangles(TRIANGLES, count, np.random.default_rng(5), areas=[1.0, 0.0])
    assert (by_given == 0).all()


def test_triangles_without_area_raise() -> None:
    flat = np.zeros((2, 3, 3))
    with pytest.raises(InputError, match="no area"):
        sample_triangles(flat, 3, np.random.default_rng(0))
