"""Bent tubes (mug handles) are fitted as bent tubes, not as tapered blobs through their points."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.tubes import Tube, points_chamfer, random_tube, tube_points
from handlegrasp.errors import FitError
from handlegrasp.superquadric import FitConfig, Superquadric, fit
from handlegrasp.superquadric.arc import arc_start
from handlegrasp.superquadric.axes import principal_axes
from handlegrasp.superquadric.rotation import euler_zyz_to_matrix
from handlegrasp.superquadric.select import surface_cells, two_way
from handlegrasp.synth.primitives import bent_handle

N_POINTS = 1500  # points per part, as find_handle samples them (FIT_POINTS)
NOISE = 0.002  # Gaussian noise, fraction of the points' bounding-box diagonal
# A C (circular arc) is a bent superquadric up to its closed ends: measured 0.17-0.23% of the
# diagonal on 18 random C tubes; tapered blobs through the same points measure 5-8%.
C_CHAMFER_TOL = 0.005
# A U's flat bottom is no circle, so even the best bent tube is off: measured 1.1-1.4% on 12
# random U tubes, 2.1% on the flattest here (seed 4: a bottom as long as the bend radius);
# the blobs the one-way cost preferred measure 6-9%.
U_CHAMFER_TOL = 0.03
# The code's bend |k| a3 (half the turning angle, radians): true 1.2-2.2 for these C tubes
# (fits within ~0.05 of it), 1.4-1.7 for the U tubes (fits 0.7-1.0, the circle through a U is
# flatter); the blobs had 0.01-0.24.
C_MIN_BEND = 1.0
U_MIN_BEND = 0.5
SECTION_RATIO = (0.5, 2.0)  # the arc start's tube semi-axes over the true ones
GRID_AREA_TOL = 0.05  # relative error of the coarse grid's area (12 x 24 cells) vs a fine mesh
OPEN_END = 0.85  # a handle cut where it joins the body: points with |z| > this * a3 unseen


def noisy_tube(tube: Tube, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    p, n = tube_points(tube, N_POINTS, rng)
    return p + rng.normal(scale=NOISE * np.linalg.norm(np.ptp(p, axis=0)), size=p.shape), n


def relative_chamfer(points: np.ndarray, normals: np.ndarray, sq: Superquadric) -> float:
    diag = float(np.linalg.norm(np.ptp(points, axis=0)))
    return points_chamfer(points, normals, sq, np.random.default_rng(1)) / diag


def bend_of(sq: Superquadric) -> float:
    return abs(float(sq.params[7])) * float(sq.params[2])


@pytest.mark.parametrize("seed", range(6))
def test_c_tube_is_a_bent_tube(seed: int) -> None:
    tube = random_tube(np.random.default_rng(seed), "C")
    points, normals = noisy_tube(tube, 100 + seed)
    got = fit(points, rng=0)
    assert bend_of(got) > C_MIN_BEND
    assert relative_chamfer(points, normals, got) < C_CHAMFER_TOL


@pytest.mark.parametrize("seed", range(6))
def test_u_tube_is_a_bent_tube(seed: int) -> None:
    tube = random_tube(np.random.default_rng(seed), "U")
    points, normals = noisy_tube(tube, 200 + seed)
    got = fit(points, rng=0)
    assert bend_of(got) > U_MIN_BEND
    assert abs(got.params[5]) < 0.5 and abs(got.params[6]) < 0.5  # not a tapered blob
    assert relative_chamfer(points, normals, got) < U_CHAMFER_TOL


def test_handle_cut_open_where_it_joins_the_body() -> None:
    """A synth mug handle (bent superquadric) seen without the ends that join the cup."""
    truth = Superquadric(bent_handle(apex=(0.3, 0.0, 0.1), out=(1.0, 0.0, 0.0),
                                     tangent=(0.0, 0.0, 1.0), radius=0.12, half_angle=1.7,
                                     cross=(0.02, 0.03)))
    rng = np.random.default_rng(7)
    dense = truth.sample_surface(4 * N_POINTS, rng)
    local = (dense - truth.position) @ euler_zyz_to_matrix(*truth.params[9:12])
    # the arc's local z runs along the bend: keep the points whose bending angle is inside
    angle = np.arctan2(local[:, 2], 1.0 / truth.params[7] - local[:, 0]) / truth.params[7]
    points = dense[np.abs(angle) < OPEN_END * truth.params[2]][:N_POINTS]
    got = fit(points, rng=0)
    assert bend_of(got) > C_MIN_BEND
    # one-way here (the truth's closed ends are unseen): the points lie on the fit
    assert np.median(np.abs(got.inside_outside(points) - 1.0)) < 0.05


def test_arc_start_sizes_the_tube_not_the_u() -> None:
    tube = random_tube(np.random.default_rng(3), "U")
    points, _ = noisy_tube(tube, 3)
    centre, scale, axes = principal_axes(points)
    start = arc_start((points - centre) / scale, axes)
    assert start is not None
    section = np.sort(start[2][:2] * scale)
    true = np.sort([tube.r_in, tube.r_across])
    assert np.all((section / true > SECTION_RATIO[0]) & (section / true < SECTION_RATIO[1]))


def test_surface_cells_cover_the_surface() -> None:
    for size, shape, taper, bend in [((0.5, 0.5, 0.5), (1.0, 1.0), (0, 0), (0, 0)),
                                     ((0.6, 0.4, 0.2), (0.1, 0.1), (0, 0), (0, 0)),
                                     ((0.1, 0.1, 1.0), (0.3, 1.0), (0.2, 0.1), (1.5, 0.3))]:
        sq = Superquadric.from_parts(size=size, shape=shape, taper=taper, bend=bend)
        fit_shape = np.r_[size, shape, taper, bend[0] * np.cos(bend[1]), bend[0] * np.sin(bend[1])]
        _, _, areas = surface_cells(fit_shape[None], np.eye(3)[None], np.zeros((1, 3)))
        assert areas.sum() == pytest.approx(sq.to_mesh(64).area, rel=GRID_AREA_TOL)


def test_two_way_prefers_the_tube_to_a_blob_through_its_points() -> None:
    """The cause of the blobs: a dome tapered to its apex also passes near a U's points."""
    tube = random_tube(np.random.default_rng(0), "U")
    points, _ = noisy_tube(tube, 9)
    blob = fit(points, rng=0, config=FitConfig(select="cost", arc=False))
    bent = fit(points, rng=0)
    cand = [s.params for s in (blob, bent)]
    shape = np.array([[*c[:7], c[7] * np.cos(c[8]), c[7] * np.sin(c[8])] for c in cand])
    rot = np.array([euler_zyz_to_matrix(*c[9:12]) for c in cand])
    trans = np.array([c[12:15] for c in cand])
    score = two_way(shape, rot, trans, points)
    assert bend_of(blob) < U_MIN_BEND  # without the arc, the one-way cost takes a blob
    assert score[1] < 0.5 * score[0]


def test_config_rejects_an_unknown_selection() -> None:
    with pytest.raises(FitError, match="select"):
        FitConfig(select="nearest")
    with pytest.raises(FitError, match="refine_keep"):
        FitConfig(refine_keep=0)
