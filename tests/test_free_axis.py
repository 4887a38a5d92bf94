"""tools/free_axis.py: what two pinches resist about the line through them, against the shake."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
MU, FORCE = 0.5, 20.0
RHO, SPAN = 0.004, 0.03  # a 4 mm wire, pinches 6 cm apart
#: floating-point slack on moments of a few N m
ATOL = 1e-9


def _tool() -> ModuleType:
    if "free_axis" in sys.modules:
        return sys.modules["free_axis"]
    spec = importlib.util.spec_from_file_location("free_axis", REPO / "tools" / "free_axis.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["free_axis"] = module  # its dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


def _wire_pinches() -> tuple[np.ndarray, np.ndarray]:
    """Two pinches across a round wire along x at x = +-SPAN: normals +-y, through its axis."""
    c = np.array([[-SPAN, RHO, 0], [-SPAN, -RHO, 0], [SPAN, RHO, 0], [SPAN, -RHO, 0]], float)
    n = np.array([[0, 1, 0], [0, -1, 0], [0, 1, 0], [0, -1, 0]], float)
    return c, n


def test_about_the_wire_only_friction_at_its_radius_resists() -> None:
    tool = _tool()
    c, n = _wire_pinches()
    assert tool.pinches(c, n, MU) == [(0, 1), (2, 3)]
    plus, minus = tool.axis_capacity(c, n, MU, FORCE, np.zeros(3), np.array([1.0, 0, 0]))
    assert plus == pytest.approx(4 * MU * FORCE * RHO, abs=ATOL)
    assert minus == pytest.approx(4 * MU * FORCE * RHO, abs=ATOL)
    # torsional friction acts about the normals, across the wire: nothing about its axis
    twist = tool.axis_capacity(c, n, MU, FORCE, np.zeros(3), np.array([1.0, 0, 0]), 0.002)
    assert twist[0] == pytest.approx(plus, abs=ATOL)
    # about a line across the pinches (z), the normal forces have the pinches' span as lever
    across = tool.axis_capacity(c, n, MU, FORCE, np.zeros(3), np.array([0, 0, 1.0]))
    assert min(across) >= 2 * FORCE * SPAN


def test_a_body_hanging_below_the_line_asks_its_lever_and_inertia() -> None:
    tool = _tool()
    mass, h, accel, alpha = 0.65, 0.25, 7.9, 55.0
    inertia = np.diag([0.01, 0.02, 0.03])
    linear, angular = tool.shake_demand(mass, np.array([0, 0, -h]), inertia, np.zeros(3),
                                        np.array([1.0, 0, 0]), accel, alpha)
    assert linear == pytest.approx(mass * accel * h, rel=1e-12)  # the weight passes the line
    assert angular == pytest.approx(alpha * (0.01 + mass * h * h), rel=1e-12)
    # beside a vertical line the weight itself has no moment about it, the shake does
    linear_v, _ = tool.shake_demand(mass, np.array([h, 0, 0]), inertia, np.zeros(3),
                                    np.array([0, 0, 1.0]), accel, alpha)
    assert linear_v == pytest.approx(mass * accel * h, rel=1e-12)


def test_sets_that_are_not_two_pinches_are_refused() -> None:
    tool = _tool()
    c, n = _wire_pinches()
    # fingers on alternate sides at four places along the wire: each line to a facing finger
    # runs along the wire, outside the friction cones
    staggered = np.array([[-SPAN, RHO, 0], [-SPAN / 3, -RHO, 0], [SPAN / 3, RHO, 0],
                          [SPAN, -RHO, 0]], float)
    assert tool.pinches(staggered, n, MU) is None
    assert tool.pinches(c[:3], n[:3], MU) is None


def test_the_bucket_cannot_hang_from_two_pinches_on_its_bail() -> None:
    """The synthetic bucket's handle-only grasp (brace off) leaves a free axis along the bail
    that the fingers resist at under a fifth of what the shake asks (CHANGELOG, issue 14); the
    braced grasp's line passes near the centre of mass and resists more than it asks (both
    planned with the seed of the bench's first trial of the bucket)."""
    from benchmarks.corpora import get_corpus
    from benchmarks.mass import trial_mass
    from benchmarks.trial import fingertip_radius, trial_seed
    from envs.config import TrialConfig
    from envs.objects import mass_properties
    from handlegrasp.pipeline import plan_grasp
    from handlegrasp.synthesis.config import SynthesisConfig

    tool = _tool()
    obj = next(o for o in get_corpus("synthetic").objects(12) if o.name == "bucket-36")
    mesh = obj.mesh()
    cfg, _ = trial_mass(obj, mesh, TrialConfig(), "realistic")
    mass, com, inertia = mass_properties(mesh, (), cfg)  # watertight, in metres, +z up
    ratios = {}
    for name, brace_below in (("loop", 0.0), ("braced", SynthesisConfig().brace_below)):
        plan = plan_grasp(mesh, fingers=4, mu=MU, seed=trial_seed(0, obj.uid, 0),
                          gravity=np.array([0, 0, -1.0]), fingertip_radius=fingertip_radius(mesh),
                          synthesis=SynthesisConfig(brace_below=brace_below))
        assert plan.strategy == name
        s = tool.swing(plan.contacts, plan.normals, MU, cfg.force_limit(mass), mass, com,
                       inertia, cfg)
        assert s is not None
        ratios[name] = s.ratio
    assert ratios["loop"] < 0.2
    assert ratios["braced"] > 1.0


def test_the_whole_shake_score_asks_friction_for_the_moment_about_the_wire() -> None:
    """Two pinches across a wire, the centre of mass on the wire: about the wire only friction
    at its radius turns the object, so a large inertia about the wire bounds the score by
    ``4 mu rho`` over the moment asked (per weight); without inertia only the weight and the
    linear shake are asked, which the pinches' friction carries several times over."""
    from envs.config import TrialConfig

    tool = _tool()
    cfg = TrialConfig()
    c, n = _wire_pinches()
    mass, com = 0.5, np.zeros(3)
    omega = 2 * np.pi * cfg.shake_frequency
    alpha = cfg.shake_rotation * omega ** 2
    light = tool.shake_score(c, n, MU, mass, com, np.zeros((3, 3)), cfg)
    heavy_i = 2e-3  # kg m^2 about the wire: a broom head's width
    heavy = tool.shake_score(c, n, MU, mass, com, np.diag([heavy_i, 0.0, 0.0]), cfg)
    bound = 4 * MU * RHO * mass * 9.81 / (heavy_i * alpha)
    assert heavy <= bound * (1 + 1e-6)
    assert heavy < 0.5 * light
    # the weight alone, horizontal normals: friction mu per unit normal force on 4 fingers
    # carries 4 mu = 2 weights; the linear shake (0.8 g on every axis) asks more than that
    assert light < 4 * MU
    assert light > 0.5


def test_the_hand_squeezes_each_finger_with_2_4_weights_of_a_heavy_object() -> None:
    from envs.config import TrialConfig

    tool = _tool()
    cfg = TrialConfig()
    heavy = 10 * cfg.force_min / (cfg.force_weight * 9.81)  # its limit is force_weight weights
    assert tool.squeeze_weights(heavy, cfg) == pytest.approx(
        cfg.force_weight * cfg.squeeze_depth / cfg.finger_stiffness_gap, rel=1e-12)
    assert tool.squeeze_weights(heavy, cfg) == pytest.approx(2.4, rel=1e-12)
