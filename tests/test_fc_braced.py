"""Synthesis with contacts kept on a sub-region (``on``, ``at_least``): the braced grasp of a
handle too weak to hold its body alone (pipeline strategy ``braced``)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp import forceclosure as fc
from handlegrasp.errors import InputError

MU = 0.5
RADIUS = 0.006  # fingertip radius (m): fits the 1.6 cm bar and the gap beside the box
DOWN = np.array([0.0, 0.0, -1.0])


def _body_and_bar() -> tuple[trimesh.Trimesh, np.ndarray, np.ndarray]:
    """A 12 x 8 x 10 cm box and, 4 cm beside it, a 10 cm bar of 1.6 cm square section (a
    handle's stand-in); returns the mesh, the bar's faces and all faces."""
    box = trimesh.creation.box((0.12, 0.08, 0.10))
    bar = trimesh.creation.box((0.016, 0.016, 0.10))
    bar.apply_translation([0.108, 0.0, 0.0])
    mesh = trimesh.util.concatenate([box, bar])
    bar_faces = np.arange(len(box.faces), len(mesh.faces))
    return mesh, bar_faces, np.arange(len(mesh.faces))


@pytest.mark.parametrize("at_least", [2, 4])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_grasp_keeps_at_least_that_many_contacts_on_the_region(at_least: int,
                                                                    seed: int) -> None:
    mesh, bar, everything = _body_and_bar()
    grasp = fc.synthesize(mesh, everything, 4, MU, np.random.default_rng(seed), gravity=DOWN,
                          center=mesh.center_mass, fingertip_radius=RADIUS, on=bar,
                          at_least=at_least)
    assert np.count_nonzero(np.isin(grasp.faces, bar)) >= at_least
    assert fc.is_force_closure(grasp.contacts, grasp.normals, MU, method="lp")


def test_two_on_the_bar_and_two_on_the_body_hold_more_than_the_bar_alone() -> None:
    # the box's weight acts 11 cm from the bar: a pinch on the box takes the moment
    mesh, bar, everything = _body_and_bar()
    kwargs = dict(gravity=DOWN, center=mesh.center_mass, fingertip_radius=RADIUS)
    alone = fc.synthesize(mesh, bar, 4, MU, np.random.default_rng(0), **kwargs)
    braced = fc.synthesize(mesh, everything, 4, MU, np.random.default_rng(0), on=bar,
                           at_least=2, **kwargs)
    assert braced.quality > alone.quality
    assert 2 <= np.count_nonzero(np.isin(braced.faces, bar)) < 4


@pytest.mark.parametrize("kwargs, needle", [
    ({"at_least": 2}, "needs `on`"),
    ({"on": np.array([10_000]), "at_least": 2}, "none of the 1 faces"),
    ({"on": "bar", "at_least": 5}, "at_least must be an integer in [1, fingers=4]"),
    ({"on": "bar", "at_least": 0}, "at_least must be an integer in [1, fingers=4]"),
    ({"on": np.array([0.5]), "at_least": 1}, "integer array"),
])
def test_bad_constraints_say_what_is_valid(kwargs: dict, needle: str) -> None:
    mesh, bar, everything = _body_and_bar()
    if isinstance(kwargs.get("on"), str):
        kwargs = {**kwargs, "on": bar}
    with pytest.raises(InputError) as info:
        fc.synthesize(mesh, everything, 4, MU, np.random.default_rng(0), **kwargs)
    assert needle in str(info.value)
