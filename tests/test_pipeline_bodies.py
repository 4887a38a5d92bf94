"""Several bodies in one mesh: the plan is made on the largest and says so; pieces of one object
(interpenetrating shells, specks) stay one body."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp import load_mesh, plan_grasp
from handlegrasp.assets import bundled_path
from handlegrasp.bodies import MIN_BODY_SHARE, choose_body, split_bodies

# The largest body is planned on exactly as if it were alone: same vertices, same faces, so the
# same plan up to float rounding relative to the object's size.
ALONE_RTOL = 1e-9


@pytest.fixture(scope="module")
def mug() -> trimesh.Trimesh:
    return load_mesh(bundled_path("mug"))


@pytest.fixture(scope="module")
def mug_alone(mug):
    return plan_grasp(mug, seed=0)


def _beside(mesh: trimesh.Trimesh, other: trimesh.Trimesh, gap: float) -> trimesh.Trimesh:
    """``other`` moved to sit ``gap`` beyond ``mesh`` along x, concatenated after it."""
    moved = other.copy()
    moved.apply_translation([mesh.bounds[1, 0] - moved.bounds[0, 0] + gap, 0.0, 0.0])
    return trimesh.util.concatenate([mesh, moved])


def test_two_mugs_plan_on_one_and_say_so(mug, mug_alone) -> None:
    two = _beside(mug, mug, gap=float(mug.extents[0]))
    plan = plan_grasp(two, seed=0)
    n = len(mug.faces)
    assert plan.body.count == 2 and plan.body.fragments == 0
    assert any("2 separate bodies" in note and "largest" in note for note in plan.notes)
    faces = np.concatenate([p.faces for p in plan.parts])
    assert np.array_equal(np.sort(faces), np.arange(n))  # the first copy (a tie: first in file)
    size = float(np.linalg.norm(mug.extents))
    np.testing.assert_allclose(plan.contacts, mug_alone.contacts, atol=ALONE_RTOL * size)
    assert mug_alone.body.count == 1 and mug_alone.body.note is None


def test_a_mug_and_a_box_plan_on_the_larger_mug(mug) -> None:
    box = trimesh.creation.box(mug.extents * 0.5)  # first in the file, a quarter of the area
    both = _beside(box, mug, gap=float(mug.extents[0]))
    plan = plan_grasp(both, seed=0)
    assert plan.body.count == 2 and plan.body.area_share > 0.5
    faces = np.concatenate([p.faces for p in plan.parts])
    assert np.array_equal(np.sort(faces), np.arange(len(box.faces), len(both.faces)))
    from handlegrasp.geometry import closest_point

    _, _, nearest = closest_point(both, plan.contacts)
    assert (nearest >= len(box.faces)).all()  # every contact is on the mug


def test_pieces_of_one_object_stay_one_body(mug) -> None:
    # a handle-like cylinder pushed into a box, concatenated, not unioned: overlapping shells
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    bar = trimesh.creation.cylinder(radius=0.01, height=0.12)
    bar.apply_translation([0.05, 0.0, 0.0])
    bodies, fragments = split_bodies(trimesh.util.concatenate([box, bar]))
    assert len(bodies) == 1 and not fragments
    # a speck off to one side is a fragment, not a body: the mesh is planned whole, as before
    speck = trimesh.creation.icosphere(1, radius=0.002)
    with_speck = _beside(mug, speck, gap=float(mug.extents[0]))
    assert speck.area / with_speck.area < MIN_BODY_SHARE
    body, choice = choose_body(load_mesh(with_speck))
    assert choice.count == 1 and len(body.faces) == len(with_speck.faces)


def test_fragments_beside_several_bodies_are_counted(mug) -> None:
    two = _beside(mug, mug, gap=float(mug.extents[0]))
    three = _beside(two, trimesh.creation.icosphere(1, radius=0.002), gap=float(mug.extents[0]))
    body, choice = choose_body(load_mesh(three))
    assert choice.count == 2 and choice.fragments == 1 and "1 small fragment" in choice.note
    assert np.array_equal(body.metadata["face_index"], np.arange(len(mug.faces)))
