"""benchmarks.mass: the realistic mass model against hand-computed answers (published YCB
masses, shells of containers, walls of a double-walled mesh, solids by category, the floor)
and the old volume model; and that a trial records its mass and where it came from."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from benchmarks.corpora import BenchObject
from benchmarks.errors import BenchError
from benchmarks.mass import (
    CATEGORY_RULES,
    DEFAULT_RULE,
    MATERIALS,
    estimate_mass,
    rule_for,
    trial_mass,
    ycb_masses,
)

#: the estimates are products of exact integrals (a box's area and volume)
EXACT = 1e-9
FLOOR = 0.02  # kg, the harness's min_mass


def _box(a: float = 0.08, b: float = 0.08, c: float = 0.1) -> trimesh.Trimesh:
    return trimesh.creation.box(extents=(a, b, c))


def _estimate(category: str, mesh: trimesh.Trimesh, corpus: str = "synthetic",
              name: str = "x", model: str = "realistic"):  # noqa: ANN202
    return estimate_mass(corpus, name, category, mesh, lambda: abs(float(mesh.volume)), model,
                         old_density=500.0, floor=FLOOR)


def test_ycb_objects_get_their_published_mass() -> None:
    table = ycb_masses()
    # the two cases: the pitcher's 0.178 kg and the hammer's 0.665 kg
    assert table["019_pitcher_base"] == 0.178 and table["048_hammer"] == 0.665
    est = _estimate("hammer", _box(), corpus="ycb", name="048_hammer")
    assert est.mass == 0.665 and est.source == "ycb-published" and est.distribution == "solid"
    # a published container spread over its surface when the mesh is closed over a solid
    pitcher = _estimate("pitcher", _box(0.15, 0.15, 0.2), corpus="ycb", name="019_pitcher_base")
    assert pitcher.mass == 0.178 and pitcher.distribution == "shell"
    # an object left out of the table falls back to its category, and says so
    spoon = _estimate("spoon", _box(0.02, 0.04, 0.15), corpus="ycb", name="031_spoon")
    assert spoon.source.startswith("solid ") and "steel" in spoon.source


def test_a_closed_container_is_a_shell_of_its_wall() -> None:
    box = _box()
    rule = CATEGORY_RULES["mug"]
    est = _estimate("mug", box)
    assert est.distribution == "shell"
    assert est.mass == pytest.approx(rule.density * box.area * rule.thickness, rel=EXACT)
    assert est.source == "shell 4 mm ceramic 2400 kg/m3"


def test_a_double_walled_container_is_weighed_by_its_own_walls() -> None:
    # an open box with 2 mm walls modelled as a solid of that thickness: V <= A * t
    outer = _box(0.08, 0.08, 0.1)
    inner = _box(0.076, 0.076, 0.1)
    inner.apply_translation((0, 0, 0.002))
    cup = outer.difference(inner)
    assert cup.is_watertight and abs(cup.volume) < cup.area * CATEGORY_RULES["cup"].thickness
    est = _estimate("cup", cup)
    assert est.distribution == "solid" and est.source.startswith("walls of the mesh")
    assert est.mass == pytest.approx(MATERIALS["ceramic"] * abs(cup.volume), rel=EXACT)


def test_other_objects_are_solids_of_their_category_density() -> None:
    box = _box(0.03, 0.03, 0.3)
    est = _estimate("hammer", box)
    density = CATEGORY_RULES["hammer"].density
    assert density == pytest.approx(0.3 * MATERIALS["steel"] + 0.7 * MATERIALS["wood"])
    assert est.mass == pytest.approx(density * box.volume, rel=EXACT)
    assert est.source == f"solid {density:.0f} kg/m3 30% steel head, 70% wood shaft"
    unknown = _estimate("airplane", box)
    assert unknown.mass == pytest.approx(DEFAULT_RULE.density * box.volume, rel=EXACT)


def test_the_floor_and_the_old_model() -> None:
    pencil = _box(0.007, 0.007, 0.15)  # 7.35 cm^3 of wood: 5.1 g
    est = _estimate("pencil", pencil)
    assert est.mass == FLOOR and "raised to the 20 g floor" in est.source
    old = _estimate("bucket", _box(0.3, 0.3, 0.3), model="volume")
    assert old.mass == pytest.approx(500.0 * 0.027, rel=EXACT)  # 13.5 kg: the old bucket problem
    assert old.source == "volume 500 kg/m3 (the old model)" and old.distribution == "solid"
    with pytest.raises(BenchError, match="realistic"):
        _estimate("cup", pencil, model="heavy")


def test_category_words() -> None:
    assert rule_for("pocket_watch") is CATEGORY_RULES["watch"]
    assert rule_for("Cup") is CATEGORY_RULES["cup"]  # Princeton's class names
    assert rule_for("toilet_brush") is CATEGORY_RULES["brush"]
    assert rule_for("mugs") is CATEGORY_RULES["mug"]
    assert rule_for("glasses") is DEFAULT_RULE  # eyewear is not a drinking glass


def test_trial_config_carries_the_mass() -> None:
    import envs

    box = _box()
    obj = BenchObject(corpus="synthetic", name="box", category="bucket",
                      vertices=np.asarray(box.vertices), faces=np.asarray(box.faces))
    harness = envs.TrialConfig()
    config, est = trial_mass(obj, obj.mesh(), harness, "realistic")
    assert config.mass == est.mass and config.mass_distribution == "shell"
    same, old = trial_mass(obj, obj.mesh(), harness, "volume")
    assert same is harness and old.mass == pytest.approx(500.0 * box.volume, rel=EXACT)
