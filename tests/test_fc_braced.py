"""Synthesis with exactly so many contacts on a sub-region (``on``, ``count_on``): the braced
grasp of a handle too weak to hold its body alone (pipeline strategy ``braced``)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp import forceclosure as fc
from handlegrasp.errors import InputError
from handlegrasp.synthesis import SynthesisConfig

MU = 0.5
RADIUS = 0.006  # fingertip radius (m): fits the 1.6 cm bar and the gap beside the box
DOWN = np.array([0.0, 0.0, -1.0])
BRACE_GAIN = SynthesisConfig().brace_gain


def _body_and_bar() -> tuple[trimesh.Trimesh, np.ndarray, np.ndarray]:
    """A 12 x 8 x 10 cm box and, 4 cm beside it, a 10 cm bar of 1.6 cm square section (a
    handle's stand-in); returns the mesh, the bar's faces and all faces."""
    box = trimesh.creation.box((0.12, 0.08, 0.10))
    bar = trimesh.creation.box((0.016, 0.016, 0.10))
    bar.apply_translation([0.108, 0.0, 0.0])
    mesh = trimesh.util.concatenate([box, bar])
    bar_faces = np.arange(len(box.faces), len(mesh.faces))
    return mesh, bar_faces, np.arange(len(mesh.faces))


def _synth(fingers: int = 4, seed: int = 0, **kwargs: object) -> tuple[object, np.ndarray]:
    mesh, bar, everything = _body_and_bar()
    grasp = fc.synthesize(mesh, everything, fingers, MU, np.random.default_rng(seed),
                          gravity=DOWN, center=mesh.center_mass, fingertip_radius=RADIUS,
                          **kwargs)
    return grasp, bar


@pytest.mark.parametrize("count_on", [2, 3, 4])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_grasp_has_exactly_that_many_contacts_on_the_region(count_on: int,
                                                                 seed: int) -> None:
    _, bar, _ = _body_and_bar()
    grasp, bar = _synth(seed=seed, on=bar, count_on=count_on)
    assert np.count_nonzero(np.isin(grasp.faces, bar)) == count_on
    assert fc.is_force_closure(grasp.contacts, grasp.normals, MU, method="lp")


def test_five_fingers_grow_their_sets_and_keep_the_count() -> None:
    _, bar, _ = _body_and_bar()
    grasp, bar = _synth(fingers=5, on=bar, count_on=4)
    assert len(grasp.contacts) == 5
    assert np.count_nonzero(np.isin(grasp.faces, bar)) == 4


def test_two_on_the_bar_and_two_on_the_body_hold_more_than_the_bar_alone() -> None:
    # the box's weight acts 11 cm from the bar: a pinch on the box takes the moment
    mesh, bar, everything = _body_and_bar()
    kwargs = dict(gravity=DOWN, center=mesh.center_mass, fingertip_radius=RADIUS)
    alone = fc.synthesize(mesh, bar, 4, MU, np.random.default_rng(0), **kwargs)
    braced = fc.synthesize(mesh, everything, 4, MU, np.random.default_rng(0), on=bar,
                           count_on=2, **kwargs)
    assert braced.quality >= BRACE_GAIN * alone.quality


@pytest.mark.parametrize("kwargs, needle", [
    ({"count_on": 2}, "needs `on`"),
    ({"on": np.array([10_000]), "count_on": 2}, "on must index the mesh's"),
    ({"on": np.array([-1]), "count_on": 2}, "on must index the mesh's"),
    ({"on": "bar", "count_on": 5}, "count_on must be an integer in [1, fingers=4]"),
    ({"on": "bar", "count_on": 0}, "count_on must be an integer in [1, fingers=4]"),
    ({"on": "bar", "count_on": "2"}, "count_on must be an integer in [1, fingers=4]"),
    ({"on": "bar", "count_on": None}, "count_on must be an integer in [1, fingers=4]"),
    ({"on": np.array([0.5]), "count_on": 1}, "integer array"),
])
def test_bad_constraints_say_what_is_valid(kwargs: dict, needle: str) -> None:
    mesh, bar, everything = _body_and_bar()
    if isinstance(kwargs.get("on"), str):
        kwargs = {**kwargs, "on": bar}
    with pytest.raises(InputError) as info:
        fc.synthesize(mesh, everything, 4, MU, np.random.default_rng(0), **kwargs)
    assert needle in str(info.value)


def test_the_box_alone_cannot_keep_contacts_on_faces_it_does_not_search() -> None:
    mesh, bar, _ = _body_and_bar()
    box_faces = np.setdiff1d(np.arange(len(mesh.faces)), bar)
    with pytest.raises(InputError, match="none of the"):
        fc.synthesize(mesh, box_faces, 4, MU, np.random.default_rng(0), on=bar, count_on=2)
