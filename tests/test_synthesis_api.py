"""The synthesis package's interfaces: the frozen config, the generators, the grasp value."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh

import handlegrasp
from benchmarks.errors import BenchError
from benchmarks.planners.base import PlannedGrasp
from handlegrasp import forceclosure as fc
from handlegrasp.errors import GraspError, InputError
from handlegrasp.grasp import UNIT_TOL, Grasp, check_contacts
from handlegrasp.synthesis import (
    Problem,
    SampledSets,
    SynthesisConfig,
    SynthesizedGrasp,
    check_synthesis,
    synthesize,
)

MU = 0.5
RADIUS = 0.008
#: the normals a grasp is made unit to (far above round-off, far below any real error)
NORMAL_TOL = 1e-12


def _bar() -> tuple[trimesh.Trimesh, np.ndarray]:
    mesh = trimesh.creation.box((0.2, 0.03, 0.03))
    return mesh, np.arange(len(mesh.faces))


def test_config_defaults_are_the_tuned_values_and_it_is_frozen() -> None:
    cfg = SynthesisConfig()
    assert (cfg.budget, cfg.pool, cfg.evaluate, cfg.score_edges, cfg.pinch_pool) == \
        (24, 300, 4, 4, 500)
    assert cfg.searches == ("pinch", "random")
    assert cfg.flat_min == pytest.approx(np.cos(np.radians(30.0)), abs=0.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.pool = 10  # type: ignore[misc]
    assert SynthesisConfig(**{**cfg.to_dict(), "searches": ("random",),
                              "approach": (0.0, 1.0)}).searches == ("random",)


@pytest.mark.parametrize(("change", "needle"), [
    ({"pool": 0}, "pool must be an integer >= 1"),
    ({"budget": 2.5}, "budget must be an integer"),
    ({"searches": ("pinch", "walk")}, "searches must name distinct searches"),
    ({"searches": ()}, "searches"),
    ({"end_margin": 0.7}, "end_margin must lie in"),
    ({"shake": float("nan")}, "shake must be a finite number"),
    ({"score_edges": 2}, "score_edges must be >= 3"),
    ({"approach": (-1.0,)}, "approach"),
])
def test_a_bad_config_says_which_field_and_what_is_valid(change: dict, needle: str) -> None:
    with pytest.raises(InputError, match=needle):
        SynthesisConfig(**change)


def test_the_config_changes_the_search_and_is_recorded_with_the_grasp() -> None:
    mesh, faces = _bar()
    down = np.array([0.0, 0.0, -1.0])
    pinch = synthesize(mesh, faces, 4, MU, np.random.default_rng(0), gravity=down,
                       fingertip_radius=RADIUS)
    assert isinstance(pinch, SynthesizedGrasp) and isinstance(pinch, Grasp)
    assert pinch.tries == 0 and pinch.config == SynthesisConfig()  # the pinch search answered
    only_random = SynthesisConfig(searches=("random",), budget=6)
    grasp = fc.synthesize(mesh, faces, 4, MU, np.random.default_rng(0), gravity=down,
                          fingertip_radius=RADIUS, config=only_random)
    assert 1 <= grasp.tries <= 6 and grasp.config is only_random
    assert fc.is_force_closure(grasp.contacts, grasp.normals, MU)
    # the budget argument overrides the config's, and is recorded
    again = synthesize(mesh, faces, 4, MU, np.random.default_rng(0), gravity=down,
                       fingertip_radius=RADIUS, config=only_random, budget=3)
    assert again.config.budget == 3 and again.tries <= 3


def test_when_no_generator_proposes_the_error_says_what_was_tried() -> None:
    # a flat square alone: no pinch across it, and no closing n-th finger on one plane
    plate = trimesh.Trimesh([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0, 0.1, 0]],
                            [[0, 1, 2], [0, 2, 3]])
    with pytest.raises(GraspError, match="in 2 tries of 300 samples"):
        synthesize(plate, np.arange(2), 4, MU, np.random.default_rng(0), budget=2)
    with pytest.raises(GraspError, match="no balanced pinch set"):
        synthesize(plate, np.arange(2), 4, MU, np.random.default_rng(0),
                   config=SynthesisConfig(searches=("pinch",)))


def test_check_synthesis_returns_one_frozen_problem() -> None:
    mesh, faces = _bar()
    problem = check_synthesis(mesh, faces, 4, MU, np.random.default_rng(0), gravity=[0, 0, -2],
                              center=None, edges=8, fingertip_radius=RADIUS,
                              config=SynthesisConfig())
    assert isinstance(problem, Problem)
    np.testing.assert_allclose(problem.gravity, [0.0, 0.0, -1.0], atol=NORMAL_TOL)
    assert problem.spacing == 2 * RADIUS and problem.reach is not None
    assert problem.triangles.shape == (len(faces), 3, 3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        problem.mu = 1.0  # type: ignore[misc]
    with pytest.raises(InputError, match="config must be a SynthesisConfig"):
        synthesize(mesh, faces, 4, MU, np.random.default_rng(0), config={"pool": 3})


@pytest.mark.parametrize("rule", ["first-closure", "best-epsilon", "unchecked"])
def test_sampled_sets_rank_by_their_rule(rule: str) -> None:
    mesh, faces = _bar()
    search = SampledSets(40, rule)
    points, normals = search.draw(mesh, 4, np.random.default_rng(1), faces[:8])
    assert points.shape == normals.shape == (40, 4, 3)
    found = search.rank(points, normals, MU)
    assert len(found.candidates) == 1
    best = found.candidates[0]
    k = int(best.rows[0])
    np.testing.assert_array_equal(best.contacts, points[k])
    if rule == "unchecked":
        assert k == 0 and found.tries == 1
        return
    closed = [fc.is_force_closure(p, n, MU, method="hull") for p, n in zip(points, normals,
                                                                             strict=True)]
    if rule == "first-closure":
        assert closed[k] and not any(closed[:k]) and found.tries == k + 1
    else:
        eps = [fc.epsilon_quality(p, n, MU) for p, n in zip(points, normals, strict=True)]
        assert best.quality == max(eps) > 0 and found.closing == sum(e > 0 for e in eps)
    with pytest.raises(InputError, match="rule must be one of"):
        SampledSets(3, "best")


def test_one_validator_for_every_grasp_boundary() -> None:
    contacts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    long = np.array([[0.0, 0, 2], [3, 0, 0], [0, 4, 0], [0, 0, 5]])
    grasp = Grasp.normalised(contacts, long)
    np.testing.assert_allclose(np.linalg.norm(grasp.normals, axis=1), 1.0, atol=NORMAL_TOL)
    c, n = grasp
    assert c is grasp.contacts and n is grasp.normals and grasp.fingers == 4
    with pytest.raises(InputError, match="unit length"):
        Grasp(contacts, long)
    assert Grasp(contacts, grasp.normals * (1 + UNIT_TOL / 2)).fingers == 4
    planned = PlannedGrasp(contacts, long)
    np.testing.assert_array_equal(planned.normals, grasp.normals)
    assert isinstance(planned.grasp, Grasp)
    for bad, needle in [(np.zeros((4, 3)), "non-zero"), (long[:3], "same shape"),
                        (np.full((4, 3), np.nan), "NaN")]:
        with pytest.raises(BenchError, match=needle):
            PlannedGrasp(contacts, bad)
        with pytest.raises(InputError, match=needle):
            check_contacts(contacts, bad)
    assert handlegrasp.Grasp is Grasp and handlegrasp.SynthesisConfig is SynthesisConfig
