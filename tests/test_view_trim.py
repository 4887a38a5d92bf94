"""A part seen from one side keeps a model no longer than what was seen of it.

The single view's radial fit of a strip seen from one side (a handle whose side the camera saw
and whose end caps it did not) runs on past the strip's ends; :func:`trim_to_seen` cuts it back
to the points, keeping the seen face's depth and the section at every seen height, and a
hammer seen from one side is grasped on its handle (without the trim, its handle had no model
and the plan went to the head).
"""

from __future__ import annotations

import numpy as np
import trimesh

from benchmarks.placement import closest_faces
from benchmarks.views import NoiseModel, render_view
from handlegrasp import plan_grasp
from handlegrasp.superquadric import Superquadric
from handlegrasp.superquadric.parts import (
    CURVED_SHARE,
    SEEN_MARGIN,
    VIEW_FIT,
    fit_parts_explained,
    trim_to_seen,
)

RADIUS, LENGTH = 0.02, 0.4
# A recovered size is within this share of the true one (the fit's own error on clean points).
SIZE_RTOL = 0.1
# A trimmed fit's length is within this share of the strip's: SEEN_MARGIN past the farthest
# point, and the fit's centre off along the strip by up to 3% of its length on clean points.
LENGTH_RTOL = SEEN_MARGIN + 0.06
# Of a plan's 4 contacts on the seen hammer, at least this share lie on its true handle.
HANDLE_CONTACTS = 0.75
# The trimmed model's section at a seen height moves by at most this (the same tapering).
SECTION_ATOL = 1e-9


def _front_strip(arc_deg: float = 160.0) -> trimesh.Trimesh:
    """The side of a cylinder along x that a camera on -y sees, ``arc_deg`` of its section
    round the line of sight: an open strip, no end caps."""
    bar = trimesh.creation.cylinder(radius=RADIUS, height=LENGTH, sections=128)
    bar = bar.subdivide().subdivide()
    bar.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    facing = -bar.face_normals[:, 1] > np.cos(np.radians(arc_deg / 2))
    return bar.submesh([np.flatnonzero(facing)], append=True)


def _fit(mesh: trimesh.Trimesh, trim: bool) -> tuple[Superquadric | None, str | None]:
    (sq, why), = fit_parts_explained(mesh, [np.arange(len(mesh.faces))],
                                     np.random.default_rng(0), config=VIEW_FIT, trim=trim)
    return sq, why


def _cylinder(a3: float, taper: tuple[float, float] = (0.0, 0.0)) -> Superquadric:
    return Superquadric.from_parts(size=(RADIUS, RADIUS, a3), shape=(0.2, 1.0), taper=taper)


def test_a_model_past_the_ends_of_its_points_is_cut_back_to_them() -> None:
    seen = _cylinder(LENGTH / 2)
    rng = np.random.default_rng(0)
    points = seen.sample_surface(2000, rng)
    points = points[points[:, 1] < 0]  # the front half: the back is unseen
    long = _cylinder(3 * LENGTH / 2)
    trimmed = trim_to_seen(long, points)
    assert abs(trimmed.size[2] - LENGTH / 2 * (1 + SEEN_MARGIN)) <= SIZE_RTOL * LENGTH / 2
    # the seen face lies at -a2 and the sides at +-a1: the section is kept whole
    np.testing.assert_allclose(trimmed.size[:2], long.size[:2], rtol=SIZE_RTOL)


def test_trimming_keeps_the_section_at_every_seen_height() -> None:
    long = _cylinder(0.6, taper=(0.3, -0.2))
    heights = np.linspace(-0.15, 0.15, 7)
    ring = np.stack([np.full(7, RADIUS), np.zeros(7), heights], axis=1)
    points = long.to_world(np.concatenate([ring, ring * [-1, 1, 1]]))
    trimmed = trim_to_seen(long, points)
    assert trimmed.size[2] < 0.2
    # no point reaches along y (all lie in the plane y = 0): never thinner than its thickness
    np.testing.assert_array_equal(trimmed.size[:2], long.size[:2])
    np.testing.assert_allclose(trimmed.to_world(long.to_canonical(points)), points,
                               atol=SECTION_ATOL)


def test_a_model_its_points_reach_on_every_axis_is_kept() -> None:
    ball = Superquadric.from_parts(size=(0.05, 0.05, 0.05), shape=(1.0, 1.0))
    points = ball.sample_surface(500, np.random.default_rng(1))
    assert trim_to_seen(ball, points) is ball


def test_a_strip_seen_from_one_side_keeps_a_model_of_its_length() -> None:
    strip = _front_strip()
    untrimmed, why = _fit(strip, trim=False)
    assert untrimmed is None and "spans" in why  # the radial fit runs on past the ends
    sq, why = _fit(strip, trim=True)
    assert sq is not None, why
    assert LENGTH <= 2 * sq.size.max() <= (1 + LENGTH_RTOL) * LENGTH
    np.testing.assert_allclose(np.sort(sq.size)[:2], RADIUS, rtol=SIZE_RTOL)


def test_only_a_strip_seen_curved_across_is_trimmed() -> None:
    # the sagitta over the chord of a 60-degree arc is the threshold: 90 degrees seen is a
    # round part's side, a flat patch is no evidence of what lies behind it
    assert np.isclose(CURVED_SHARE, (1 - np.cos(np.radians(30))) / (2 * np.sin(np.radians(30))))
    sq, why = _fit(_front_strip(90.0), trim=True)
    assert sq is not None, why
    flat = trimesh.creation.box((LENGTH, 4 * RADIUS, 0.001)).subdivide().subdivide()
    top = flat.submesh([np.flatnonzero(flat.face_normals[:, 2] > 0.9)], append=True)
    kept, _ = _fit(top, trim=False)
    trimmed, _ = _fit(top, trim=True)
    assert (kept is None) == (trimmed is None)
    if kept is not None:
        np.testing.assert_array_equal(kept.params, trimmed.params)


def test_a_hammer_seen_from_one_side_is_grasped_on_its_handle() -> None:
    from handlegrasp.synth import make_object

    hammer = make_object("hammer", 0)
    view = render_view(hammer.mesh, np.random.default_rng(0), NoiseModel())
    plan = plan_grasp(view, seed=0)
    assert plan.handle_found and plan.parts[plan.handle].superquadric is not None
    _, faces = closest_faces(hammer.mesh, plan.contacts)
    assert np.mean(hammer.face_labels[faces] == hammer.handle) >= HANDLE_CONTACTS
