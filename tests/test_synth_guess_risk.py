"""Single-view ranking by the reach that holds when guessed contacts' normals are off."""

from __future__ import annotations

import math

import numpy as np
import trimesh

from handlegrasp.forceclosure.quality import finger_limited_reach, task_directions
from handlegrasp.synthesis import synthesize
from handlegrasp.synthesis.guess_risk import (
    GUESS_TRUST,
    robust_limited_reach,
    robust_mu,
)

MU = 0.5
EDGES = 8
#: linear-program optimum to this absolute tolerance.
LP_TOL = 1e-6
SCALE = 0.07
# two pinch pairs across y on a 6 x 6 x 12 cm box, the weight along -z at the centre
PINCH = np.array([[0, -0.03, 0.03], [0, 0.03, 0.03], [0, -0.03, -0.03], [0, 0.03, -0.03]])
PINCH_N = np.array([[0, -1.0, 0], [0, 1, 0], [0, -1, 0], [0, 1, 0]])
UP = np.array([[0, 0, 1.0, 0, 0, 0]])
#: the +y contacts are guesses (a camera on the -y side)
FAR_SIDE = np.array([False, True, False, True])


def test_the_shrunk_cone_has_the_trusted_share_of_the_half_angle() -> None:
    assert abs(math.atan(robust_mu(MU, 0.5)) - 0.5 * math.atan(MU)) <= 1e-12
    assert abs(robust_mu(MU, 1.0) - MU) <= 1e-12
    assert 0 < robust_mu(MU, 0.0) <= 1e-3  # the floor: a nearly frictionless contact
    assert robust_mu(MU) == robust_mu(MU, GUESS_TRUST)


def test_without_guesses_or_with_full_trust_it_is_the_nominal_reach() -> None:
    dirs = task_directions(np.array([0, 0, -1.0]))
    nominal = finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE, dirs)
    none = robust_limited_reach(PINCH, PINCH_N, np.zeros(4, bool), MU, EDGES, np.zeros(3),
                                SCALE, dirs)
    trusted = robust_limited_reach(PINCH, PINCH_N, FAR_SIDE, MU, EDGES, np.zeros(3), SCALE,
                                   dirs, trust=1.0)
    assert abs(none - nominal) <= LP_TOL and abs(trusted - nominal) <= LP_TOL


def test_pinches_held_by_friction_lose_reach_as_the_guesses_lose_trust() -> None:
    # a pinch holding a weight beside its line needs friction at both ends (the moment about
    # the line): shrinking the guesses' cones costs reach, the more the less they are trusted
    reach = [robust_limited_reach(PINCH, PINCH_N, FAR_SIDE, MU, EDGES, np.zeros(3), SCALE, UP,
                                  trust=t) for t in (0.0, 0.5, 1.0)]
    nominal = finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE, UP)
    assert reach[0] < reach[1] < reach[2] - LP_TOL
    assert abs(reach[2] - nominal) <= LP_TOL


def test_a_guess_under_the_part_carries_the_weight_with_its_normal_force() -> None:
    # a guessed finger under the box pushes up with its normal force: distrusting its friction
    # costs nothing against the weight, while guesses that hold by friction lose
    under = np.array([[0, -0.03, 0.0], [0, 0.03, 0.0], [0, 0, -0.06], [0, 0, 0.06]])
    under_n = np.array([[0, -1.0, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]])
    guess = np.array([False, False, True, False])
    nominal = finger_limited_reach(under, under_n, MU, EDGES, np.zeros(3), SCALE, UP)
    robust = robust_limited_reach(under, under_n, guess, MU, EDGES, np.zeros(3), SCALE, UP)
    assert abs(robust - nominal) <= LP_TOL
    side = robust_limited_reach(PINCH, PINCH_N, FAR_SIDE, MU, EDGES, np.zeros(3), SCALE, UP)
    assert side < finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE, UP)


def _bar() -> trimesh.Trimesh:
    """A 3 x 20 x 5 cm bar: the natural pinch is across its thin x."""
    return trimesh.creation.box(extents=(0.03, 0.2, 0.05))


def test_no_guessed_faces_give_the_mesh_grasp_exactly() -> None:
    bar = _bar()
    faces = np.arange(len(bar.faces))
    down = np.array([0, 0, -1.0])
    plain = synthesize(bar, faces, 4, MU, np.random.default_rng(3), gravity=down,
                       fingertip_radius=0.008)
    empty = synthesize(bar, faces, 4, MU, np.random.default_rng(3), gravity=down,
                       fingertip_radius=0.008, guessed=np.zeros(0, dtype=int))
    assert np.array_equal(plain.contacts, empty.contacts)
    assert np.array_equal(plain.normals, empty.normals)


def test_a_view_keeps_its_fingers_off_an_unseen_side_that_would_hold_by_friction() -> None:
    # a 3 x 20 x 5 cm bar seen from +x: its -x face is a guess. The mesh grasp pinches across
    # x (holding the weight by friction, half of it at the unseen face) and across z; the
    # view's grasp trusts no friction at a guess and pinches across z twice, all four contacts
    # seen, so it holds as planned whatever the unseen face does
    bar = trimesh.creation.box(extents=(0.03, 0.2, 0.05))
    faces = np.arange(len(bar.faces))
    down = np.array([0, 0, -1.0])
    guessed = np.flatnonzero(bar.face_normals[:, 0] < -0.9)
    plain = synthesize(bar, faces, 4, MU, np.random.default_rng(3), gravity=down,
                       fingertip_radius=0.008)
    view = synthesize(bar, faces, 4, MU, np.random.default_rng(3), gravity=down,
                      fingertip_radius=0.008, guessed=guessed)
    assert np.isin(plain.faces, guessed).any()
    assert not np.isin(view.faces, guessed).any()
    assert np.allclose(np.abs(view.normals[:, 2]), 1.0, atol=1e-9)
    dirs = task_directions(down)
    held = robust_limited_reach(view.contacts, view.normals, np.zeros(4, bool), MU, EDGES,
                                view.center, view.scale, dirs)
    leaned = robust_limited_reach(plain.contacts, plain.normals, np.isin(plain.faces, guessed),
                                  MU, EDGES, plain.center, plain.scale, dirs)
    assert held > leaned
