"""PlanConfig: the settings of a plan, validated on construction, recorded with the plan and in
its JSON; plan_grasp's keyword options build the same config."""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest
import trimesh

from handlegrasp import PlanConfig, plan_grasp
from handlegrasp.config import LOAD_OPTIONS, OPTIONS
from handlegrasp.errors import InputError, choices
from handlegrasp.methods import HANDLE_METHODS

# the box plans in well under a second: a few faces, one part
BOX = trimesh.creation.box((0.06, 0.04, 0.10)).subdivide()


@pytest.mark.parametrize("kwargs, match", [
    ({"handle_method": "vote"}, "valid: " + re.escape(choices(HANDLE_METHODS))),
    ({"segment": {"method": "kmeans"}}, "valid: 'coacd' or 'watershed'"),
    ({"segment": {"threshhold": 0.3}}, "bad options for segmentation method 'watershed'"),
    ({"segment": ["watershed"]}, "segment must be a dict"),
    ({"fit_points": 5}, "fit_points must be an integer >= 20"),
    ({"fit_points": 1500.0}, "fit_points must be an integer"),
    ({"fit_seed": -1}, "fit_seed must be an integer >= 0"),
    ({"edges": 2}, "edges must be an integer >= 3"),
    ({"budget": 0}, "budget must be an integer >= 1"),
    ({"load": {"max_face": 10}}, "valid: " + re.escape(choices(LOAD_OPTIONS))),
    ({"weights": 3}, "weights must be a path"),
    ({"fingertip_radius": -0.01}, "fingertip_radius must be a finite length >= 0"),
    ({"fingertip_radius": float("inf")}, "fingertip_radius"),
    ({"synthesis": {"searches": ["random"]}}, "synthesis must be a handlegrasp.SynthesisConfig"),
])
def test_bad_settings_raise_and_say_what_is_valid(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        PlanConfig(**kwargs)
    with pytest.raises(InputError, match=match):  # the keywords of plan_grasp build one
        plan_grasp(BOX, **kwargs)


def test_unknown_option_lists_every_valid_one() -> None:
    with pytest.raises(InputError, match="valid options are") as info:
        plan_grasp(BOX, colour="red")
    assert all(name in str(info.value) for name in OPTIONS)
    assert set(OPTIONS) == {f.name for f in dataclasses.fields(PlanConfig)}


def test_config_is_frozen_and_copies_its_dicts() -> None:
    segment = {"method": "watershed"}
    config = PlanConfig(segment=segment)
    segment["method"] = "coacd"
    assert config.segment == {"method": "watershed"}
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.edges = 4  # type: ignore[misc]


def test_the_plan_records_its_config_and_keywords_make_the_same_plan() -> None:
    config = PlanConfig(fit_points=800, edges=6, fingertip_radius=0.004)
    by_config = plan_grasp(BOX, seed=3, config=config)
    by_keywords = plan_grasp(BOX, seed=3, fit_points=800, edges=6, fingertip_radius=0.004)
    assert by_config.config == config == by_keywords.config
    np.testing.assert_array_equal(by_config.contacts, by_keywords.contacts)
    default = plan_grasp(BOX, seed=3)
    assert default.config == PlanConfig()
    with pytest.raises(InputError, match="not both"):
        plan_grasp(BOX, config=config, edges=6)
    with pytest.raises(InputError, match="config must be"):
        plan_grasp(BOX, config={"edges": 6})


def test_the_plan_json_writes_the_config() -> None:
    data = json.loads(json.dumps(plan_grasp(BOX, seed=0, budget=50).to_dict()))
    assert data["config"] == {"segment": None, "fit_points": 1500, "fit_seed": 0,
                              "handle_method": "geometric", "weights": None, "load": None,
                              "budget": 50, "edges": 8, "fingertip_radius": None,
                              "synthesis": None}


def test_the_synthesis_config_reaches_the_search_and_the_json() -> None:
    from handlegrasp import SynthesisConfig

    only_random = SynthesisConfig(searches=("random",))
    plan = plan_grasp(BOX, seed=0, config=PlanConfig(synthesis=only_random))
    assert plan.config.synthesis == only_random
    data = json.loads(json.dumps(plan.to_dict()))
    assert data["config"]["synthesis"] == only_random.to_dict()
    assert data["config"]["synthesis"]["searches"] == ["random"]
    # the same search as the default's second one, asked first: a different grasp than the
    # pinch search's, so the config was used, not dropped
    default = plan_grasp(BOX, seed=0)
    assert not np.array_equal(plan.contacts, default.contacts)


def test_gravity_has_one_check() -> None:
    from handlegrasp.gravity import unit_gravity

    np.testing.assert_array_equal(unit_gravity([0, 0, -9.81]), [0.0, 0.0, -1.0])
    for bad in ([0, 0, 0], [0, 1], [np.nan, 0, 1]):
        with pytest.raises(InputError, match="gravity must be a finite non-zero"):
            unit_gravity(bad)
