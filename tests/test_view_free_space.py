"""A one-sided part's fit keeps out of the space its view saw empty.

Known answers: every free point of a view lies outside the object seen (in front of the seen
surface, on lines of sight that met nothing, or under the table); free points a model already
keeps outside change nothing in its fit; and on noisy views of a bar and a box lying on a
table, the fits come out far closer to the true surfaces with the view's free space than
without (a bar's fit swelled 8 cm under the table without it).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from benchmarks.views import render_view
from handlegrasp.geometry import signed_distance
from handlegrasp.superquadric import fit
from handlegrasp.superquadric.free_space import free_points
from handlegrasp.superquadric.parts import VIEW_FIT, fit_parts_explained
from handlegrasp.support import height_above
from handlegrasp.view_surface import single_view_input

# A free point above the table lies at least this far outside the object on an exact view
# (measured: 5.8 mm at the least, on these views).
OUTSIDE_M = 1e-3
# On the noisy views, a fit's mean distance to the true surface stays under this with the free
# space (measured: 17.9 mm at worst, 61 mm without it).
FIT_WORST_M = 0.025
SEEDS = range(4)
# The same fit up to the rounding of longer sums (the free points' zero rows join every product).
SAME_RTOL = 1e-9


def _bar() -> trimesh.Trimesh:
    bar = trimesh.creation.cylinder(radius=0.015, height=0.3, sections=64)
    bar.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    bar.apply_translation([0.0, 0.0, 0.015])  # lying on z = 0
    return bar


def _box() -> trimesh.Trimesh:
    box = trimesh.creation.box([0.12, 0.08, 0.05])
    box.apply_translation([0.0, 0.0, 0.025])
    return box


@pytest.mark.parametrize("make", [_bar, _box])
def test_free_points_lie_outside_the_object(make) -> None:
    obj = make()
    for seed in SEEDS:
        depth = render_view(obj, np.random.default_rng(seed), noise=None)
        seen = np.asarray(single_view_input(depth).world_mesh().vertices)  # as the object is
        free = free_points(seen[::3], seen, depth.camera, np.random.default_rng(0),
                           depth.support)
        under = height_above(depth.support, free) < 0
        assert under.any() and (~under).sum() > 100
        assert (signed_distance(obj, free[~under]) > OUTSIDE_M).all()


def test_free_points_outside_the_model_change_nothing() -> None:
    rng = np.random.default_rng(5)
    points = rng.normal(size=(400, 3))
    points /= np.linalg.norm(points, axis=1)[:, None]
    points *= [0.05, 0.03, 0.02]  # an ellipsoid's surface
    far = rng.normal(size=(200, 3)) + [1.0, 0.0, 0.0]  # a metre away
    plain = fit(points, rng=np.random.default_rng(0))
    beside = fit(points, rng=np.random.default_rng(0), free=far)
    np.testing.assert_allclose(beside.params, plain.params, rtol=SAME_RTOL, atol=SAME_RTOL)


def test_fits_of_noisy_views_keep_close_to_the_true_surface() -> None:
    errors = {"plain": [], "free": []}
    for obj in (_bar(), _box()):
        for seed in SEEDS:
            depth = render_view(obj, np.random.default_rng(seed))
            mesh = single_view_input(depth).world_mesh()  # fitted as the object is
            whole = [np.arange(len(mesh.faces))]
            for kind, camera in (("plain", None), ("free", depth.camera)):
                (sq, why), = fit_parts_explained(mesh, whole, np.random.default_rng(0),
                                                 config=VIEW_FIT, trim=True, camera=camera,
                                                 support=depth.support)
                assert sq is not None, why
                surface = sq.sample_surface(2000, np.random.default_rng(0))
                errors[kind].append(float(np.abs(signed_distance(obj, surface)).mean()))
    assert max(errors["free"]) <= FIT_WORST_M, errors
    assert np.mean(errors["free"]) < np.mean(errors["plain"]), errors


@pytest.mark.parametrize("bad", [np.zeros((5, 2)), np.full((5, 3), np.nan), "empty"])
def test_bad_free_points_are_refused(bad: object) -> None:
    from handlegrasp.errors import FitError

    points = np.random.default_rng(7).normal(size=(100, 3))
    with pytest.raises(FitError, match="free points"):
        fit(points, rng=np.random.default_rng(0), free=bad)
