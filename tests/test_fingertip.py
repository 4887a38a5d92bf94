"""The fingertip rule has one home (handlegrasp.fingertip): its numbers, and the harness and the
benchmark asking it instead of keeping copies."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import envs
from benchmarks.trial import fingertip_radius as bench_radius
from handlegrasp import fingertip
from handlegrasp.errors import InputError

# The rule is arithmetic on a few floats: equal to float rounding.
RULE_RTOL = 1e-12


@pytest.mark.parametrize("extent, expected", [
    (0.1, 0.008),     # 8 % of a 10 cm mug
    (0.02, 0.004),    # a 2 cm object: clipped up to 4 mm
    (1.0, 0.012),     # a 1 m object: clipped down to 12 mm
    (0.1125, 0.009),  # the README's 9 mm
])
def test_the_rule_in_metres(extent: float, expected: float) -> None:
    assert fingertip.RADIUS_FRACTION == 0.08 and fingertip.RADIUS_RANGE == (0.004, 0.012)
    assert fingertip.fingertip_radius(extent) == pytest.approx(expected, rel=RULE_RTOL)


def test_mesh_units_and_a_fixed_radius() -> None:
    # a 100 mm object in millimetres: 8 mm, answered in millimetres
    assert fingertip.fingertip_radius(100.0, scale=0.001) == pytest.approx(8.0, rel=RULE_RTOL)
    assert fingertip.fingertip_radius(100.0, scale=0.001, fixed=0.005) == pytest.approx(5.0)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(InputError, match="extent"):
            fingertip.fingertip_radius(bad)


def test_thinner_finger_fallback_numbers() -> None:
    tries = fingertip.fallback_tries(0.009, standoff=0.004, penetration_tolerance=0.0005)
    radii = 0.009 * (0.004 / 0.009) ** (np.arange(4) / 3)  # geometric, 9 mm down to 4 mm
    expected = [(r, 0.004) for r in radii[1:]] + [(r, 0.001) for r in radii]
    assert len(tries) == 2 * fingertip.THINNER_STEPS - 1
    np.testing.assert_allclose(np.array(tries), np.array(expected), rtol=RULE_RTOL)
    # a nominal finger already thinner than the range's lower end is not made thicker
    thin = [r for r, _ in fingertip.fallback_tries(0.003, 0.004, 0.0005)]
    np.testing.assert_allclose(thin, 0.003, rtol=RULE_RTOL)
    assert fingertip.tight_standoff(0.004, 0.002) == 0.004  # never beyond the normal standoff


def test_the_harness_and_the_bench_ask_the_rule() -> None:
    config = envs.TrialConfig()
    assert config.radius_fraction == fingertip.RADIUS_FRACTION
    assert config.radius_range == fingertip.RADIUS_RANGE
    for extent in (0.02, 0.1, 0.1125, 1.0):
        assert envs.fingertip_radius(extent, config) == fingertip.fingertip_radius(extent)
    assert envs.fingertip_radius(0.1, config.replace(fingertip_radius=0.006)) == 0.006
    mug_mm = trimesh.creation.box((120.0, 80.0, 100.0))  # in millimetres
    mm = config.replace(scale=0.001)
    assert bench_radius(mug_mm, mm) == pytest.approx(0.08 * 120.0, rel=RULE_RTOL)
    assert bench_radius(mug_mm, mm.replace(fingertip_radius=0.005)) == pytest.approx(5.0)


def test_the_starts_a_hand_tries_come_from_its_settings() -> None:
    config = envs.TrialConfig()
    radius = envs.fingertip_radius(0.1125, config)
    tries = fingertip.start_tries(radius, config)
    assert tries[0] == (radius, config.standoff)  # the nominal start first
    assert tries[1:] == fingertip.fallback_tries(radius, config.standoff,
                                                 config.penetration_tolerance,
                                                 config.radius_range[0])
    assert fingertip.start_tries(radius, config.replace(adapt_radius=False)) == tries[:1]
    # the radius in mesh units: the same rule through the hand's settings and scale
    mm = config.replace(scale=0.001)
    assert fingertip.hand_radius(120.0, mm, scale=mm.scale) == bench_radius(
        trimesh.creation.box((120.0, 80.0, 100.0)), mm)
