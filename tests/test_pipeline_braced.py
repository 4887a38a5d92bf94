"""The braced strategy: a handle too weak to hold its body alone (the synthetic bag's thin
arch over a 30 cm body) gets a pinch on the handle and the rest of the contacts on the body;
a handle that holds its object (a hammer's shaft) keeps every contact."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from handlegrasp import SynthesisConfig, plan_grasp
from handlegrasp.synth import make_object

DOWN = (0.0, 0.0, -1.0)
BRACE = SynthesisConfig()


def _on_handle(obj, plan) -> int:
    """Contacts of ``plan`` on the object's labelled handle faces (nearest face)."""
    from handlegrasp.geometry import closest_point

    _, _, face = closest_point(obj.mesh, plan.contacts)
    return int(np.count_nonzero(obj.face_labels[face] == obj.handle))


@pytest.fixture(scope="module")
def bag():
    return make_object("bag", 36)


@pytest.mark.parametrize("seed", [0, 1])
def test_a_weak_handle_is_braced_on_the_body(bag, seed: int) -> None:
    plan = plan_grasp(bag.mesh, seed=seed, gravity=DOWN)
    assert plan.strategy == "braced" and plan.handle_found
    assert BRACE.brace_on <= _on_handle(bag, plan) < plan.fingers
    note = next(n for n in plan.notes if "braced on the body" in n)
    assert f"below {BRACE.brace_below:g}" in note
    assert plan.force_closure["hull"]


def test_without_the_brace_the_bag_keeps_every_contact_on_its_loop(bag) -> None:
    off = dataclasses.replace(BRACE, brace_below=0.0)
    plan = plan_grasp(bag.mesh, seed=0, gravity=DOWN, synthesis=off)
    assert plan.strategy == "loop"
    assert _on_handle(bag, plan) == plan.fingers


def test_a_strong_handle_is_not_braced() -> None:
    hammer = make_object("hammer", 36)
    plan = plan_grasp(hammer.mesh, seed=0, gravity=DOWN)
    assert plan.strategy == "bar"
    assert not any("braced" in n for n in plan.notes)


def test_without_gravity_nothing_is_braced(bag) -> None:
    # the brace is decided on the weight held; with no weight there is nothing to hold
    assert plan_grasp(bag.mesh, seed=0).strategy == "loop"
