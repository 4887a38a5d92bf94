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


def test_the_brace_keeps_as_many_contacts_on_the_handle_as_score_enough(bag) -> None:
    # brace_enough 0: the first braced grasp (all but one contact on the handle) is taken
    first = dataclasses.replace(BRACE, brace_enough=0.0)
    plan = plan_grasp(bag.mesh, seed=0, gravity=DOWN, synthesis=first)
    assert plan.strategy == "braced"
    assert _on_handle(bag, plan) == plan.fingers - 1
    assert f"{plan.fingers - 1} of the {plan.fingers} contacts on the handle" in " ".join(
        plan.notes)


def test_a_braced_grasp_that_gains_too_little_is_not_taken(bag) -> None:
    picky = dataclasses.replace(BRACE, brace_gain=1e9)
    plan = plan_grasp(bag.mesh, seed=0, gravity=DOWN, synthesis=picky)
    assert plan.strategy == "loop"
    assert any("so the grasp stays on the handle" in n for n in plan.notes)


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


def test_a_single_view_of_the_bag_is_braced_too(bag) -> None:
    # seen from the front and above, the strap and the body's front: the braced search runs
    # on the observed surface with every part's fitted unseen side. Which of three such views
    # is braced depends on the fits (the view-aware fit moved it from the middle one to the
    # left one): at least one is, and a braced plan keeps contacts on and off the strap.
    from benchmarks.views import look_at, rasterise
    from handlegrasp.depth import DepthView

    h, w, f = 120, 160, 150.0
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1.0]])
    braced = []
    for eye in ([0.0, -0.5, 0.3], [0.2, -0.45, 0.3], [-0.2, -0.45, 0.3]):
        pose = look_at(np.array(eye), bag.mesh.centroid)
        view = DepthView(rasterise(bag.mesh.vertices, bag.mesh.faces, pose, K, (h, w)), K, pose)
        plan = plan_grasp(view, seed=0, gravity=DOWN)
        assert plan.observed is not None and plan.observed.shape == (plan.fingers,)
        if plan.strategy == "braced":
            braced.append(plan)
    assert braced
    # the view's handle part and its fitted back side are not the labelled strap face for
    # face: a contact on the fitted back may lie nearer the body, so only one is required
    for plan in braced:
        assert 1 <= _on_handle(bag, plan) < plan.fingers


def test_the_command_line_says_the_grasp_is_braced(bag, tmp_path) -> None:
    import subprocess
    import sys

    from handlegrasp.plan import STRATEGIES

    path = tmp_path / "bag.ply"
    bag.mesh.export(path)
    out = subprocess.run([sys.executable, "-m", "handlegrasp", "grasp", str(path), "--gravity",
                          "0", "0", "-1"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert f"strategy    braced: {STRATEGIES['braced']}" in out.stdout.splitlines()
    assert any(line.startswith("note        ") and "braced on the body" in line
               for line in out.stdout.splitlines())


def test_brace_below_is_the_inverse_of_the_hands_squeeze_in_weights() -> None:
    # a heavy object's fingers each press with squeeze_depth / finger_stiffness_gap of a limit
    # of force_weight weights: a handle grasp holding less per unit finger force needs more
    from envs import TrialConfig

    hand = TrialConfig()
    squeeze = hand.force_weight * hand.squeeze_depth / hand.finger_stiffness_gap
    assert BRACE.brace_below == pytest.approx(1.0 / squeeze, abs=0.005)
