"""Opposed pinches (``synthesis.pinch.opposed``): every finger squeezed against a finger facing
it, so each squeeze is balanced where it acts. The pinch search scores the widest two-pinch
sets whose squeezes balance and, among sets scoring alike, takes opposed pinches before
staggered sets (issue 14: on a long stick it was left with staggered sets only, which the
bench's shake dropped)."""

from __future__ import annotations

import numpy as np
import pytest

from handlegrasp import plan_grasp
from handlegrasp.synth import make_novel
from handlegrasp.synthesis.pinch import opposed

MU = 0.5
R = 0.01  # a round handle's radius (m)
#: a pinch line tilted by this share of the friction angle is opposed at mu, not at mu / 2
TILT_SHARE = 0.75


def _pinch(z: float, azimuth: float = 0.0, tilt: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Two contacts across a round handle (axis z) at height ``z``; the second ``tilt`` (rad)
    round the handle from the antipode."""
    a, b = azimuth, azimuth + np.pi + tilt
    n = np.array([[np.cos(a), np.sin(a), 0.0], [np.cos(b), np.sin(b), 0.0]])
    return R * n + [0.0, 0.0, z], n


def _set(*pinches: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    return np.vstack([p for p, _ in pinches]), np.vstack([n for _, n in pinches])


def test_two_pinches_are_opposed_and_a_staggered_set_is_not() -> None:
    assert opposed(*_set(_pinch(0.05), _pinch(-0.05, azimuth=1.0)), MU)
    # fingers on alternate sides at four heights: each line to another finger leaves the cones
    pts = np.array([[R, 0, 0.06], [-R, 0, 0.02], [R, 0, -0.02], [-R, 0, -0.06]])
    nrm = np.array([[1.0, 0, 0], [-1, 0, 0], [1, 0, 0], [-1, 0, 0]])
    assert not opposed(pts, nrm, MU)
    assert not opposed(pts[:1], nrm[:1], MU)


def test_a_tilted_pinch_is_opposed_within_the_friction_it_may_use() -> None:
    # a chord of a circle meets both ends at half the angle it subtends off the antipode
    tilt = 2.0 * TILT_SHARE * np.arctan(MU)
    tilted = _set(_pinch(0.05, tilt=tilt), _pinch(-0.05))
    assert opposed(*tilted, MU)
    assert not opposed(*tilted, 0.5 * MU)


@pytest.mark.parametrize("seed", [226660999, 1689048704])
def test_a_long_stick_is_held_by_opposed_pinches(seed: int) -> None:
    # the novel toilet brush (a 34 cm stick over its head): at these bench seeds the pinch
    # search took staggered sets before opposed pinches counted as balanced (and dropped it)
    brush = make_novel("toilet_brush", 0, posed=False)
    plan = plan_grasp(brush.mesh, seed=seed, gravity=(0.0, 0.0, -1.0), fingertip_radius=0.012)
    assert plan.strategy == "bar"
    assert opposed(plan.contacts, plan.normals, plan.mu)
