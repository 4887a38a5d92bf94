"""The finger-limited task reach: known loads of simple grasps."""

from __future__ import annotations

import numpy as np

from handlegrasp.forceclosure.quality import finger_limited_reach, task_directions

MU = 0.5
EDGES = 8
#: linear-program optimum to this absolute tolerance.
LP_TOL = 1e-6
#: an inscribed pyramid gives between mu cos(pi / edges) and mu of friction per unit normal force
#: in any tangent direction.
PYRAMID_LOW = np.cos(np.pi / EDGES)

# two pinch pairs across y on a 6 x 6 x 12 cm box, the weight along -z at the centre
PINCH = np.array([[0, -0.03, 0.03], [0, 0.03, 0.03], [0, -0.03, -0.03], [0, 0.03, -0.03]])
PINCH_N = np.array([[0, -1.0, 0], [0, 1, 0], [0, -1, 0], [0, 1, 0]])
UP = np.array([[0, 0, 1.0, 0, 0, 0]])
SCALE = 0.07


def test_pinches_hold_the_weight_by_friction_alone() -> None:
    t = finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE, UP)
    assert 4 * MU * PYRAMID_LOW - LP_TOL <= t <= 4 * MU + LP_TOL


def test_a_finger_under_the_part_carries_the_weight_with_its_normal_force() -> None:
    # add a finger under the box: its unit normal force adds one weight to the friction
    under = np.vstack([PINCH, [[0, 0, -0.06]]])
    under_n = np.vstack([PINCH_N, [[0, 0, -1.0]]])
    t_pinch = finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE, UP)
    t_under = finger_limited_reach(under, under_n, MU, EDGES, np.zeros(3), SCALE, UP)
    assert abs(t_under - (t_pinch + 1.0)) <= LP_TOL


def test_the_worst_task_direction_decides_and_more_friction_never_hurts() -> None:
    dirs = task_directions(np.array([0, 0, -1.0]))
    both = finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE, dirs)
    each = [finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE, d[None])
            for d in dirs]
    assert abs(both - min(each)) <= LP_TOL
    assert finger_limited_reach(PINCH, PINCH_N, 2 * MU, EDGES, np.zeros(3), SCALE, dirs) >= both


def test_contacts_on_one_face_cannot_hold_a_pull_away_from_it() -> None:
    face = PINCH[[0, 2]] + np.array([[0.02, 0, 0], [-0.02, 0, 0]])
    pts = np.vstack([PINCH[[0, 2]], face])
    nrm = np.repeat([[0, -1.0, 0]], 4, axis=0)
    pull = np.array([[0, -1.0, 0, 0, 0, 0]])  # fingers on the -y face only push toward +y
    assert finger_limited_reach(pts, nrm, MU, EDGES, np.zeros(3), SCALE, pull) <= LP_TOL


def test_task_quality_per_finger_is_the_finger_limited_reach() -> None:
    from handlegrasp import forceclosure as fc

    down = np.array([0, 0, -1.0])
    centre = PINCH.mean(axis=0)
    scale = float(np.max(np.linalg.norm(PINCH - centre, axis=1)))
    want = finger_limited_reach(PINCH, PINCH_N, MU, EDGES, centre, scale,
                                task_directions(down))
    assert abs(fc.task_quality(PINCH, PINCH_N, MU, down, per_finger=True) - want) <= LP_TOL
    # a total force bound s = sqrt(1 + mu^2) per edge set lies inside the per-finger bound,
    # which lies inside n times it: s * total <= per finger <= n * s * total (here the four
    # fingers share the load equally, the upper end)
    total = fc.task_quality(PINCH, PINCH_N, MU, down)
    s = np.sqrt(1 + MU**2)
    assert s * total - LP_TOL <= want <= len(PINCH) * s * total + LP_TOL


def test_the_shake_along_every_axis_at_once_is_harder_than_along_each_alone() -> None:
    down = np.array([0, 0, -1.0])
    corners = task_directions(down, 0.5)
    assert corners.shape == (9, 6)
    both = finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE, corners)
    faces = np.zeros((7, 6))
    faces[:, 2] = 1.0
    faces[1:, :3] += 0.5 * np.vstack([np.eye(3), -np.eye(3)])
    each = finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE, faces)
    # the six face accelerations lie inside the cube whose corners are held: never easier, and
    # for two pinches (friction along x and z, the y shake taken by the normal forces) harder
    assert both < each - 0.05


def test_holding_the_cube_corners_holds_every_shake_inside_the_cube() -> None:
    rng = np.random.default_rng(0)
    down = np.array([0, 0, -1.0])
    t = finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE,
                             task_directions(down, 0.5))
    inside = np.zeros((12, 6))
    inside[:, :3] = -down + 0.5 * rng.uniform(-1.0, 1.0, size=(12, 3))
    for d in inside:
        assert finger_limited_reach(PINCH, PINCH_N, MU, EDGES, np.zeros(3), SCALE,
                                    d[None]) >= t - LP_TOL
