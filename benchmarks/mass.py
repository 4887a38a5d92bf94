"""The bench's mass model: what each object weighs and how its mass is spread.

Two models (``handlegrasp bench --mass-model``):

- ``realistic`` (default):

  1. a YCB object listed in ``benchmarks/ycb_masses.toml`` gets its published mass (Calli et
     al. 2015; the file says how its values were checked and which were left out);
  2. a container (:data:`CATEGORY_RULES` with a wall thickness: cup, mug, bowl, vase, glass,
     bucket, pitcher, pot, pan, kettle, bag...) is an empty shell: ``density * min(V, A * t)``
     with ``V`` the closed volume, ``A`` the surface area and ``t`` the wall thickness. A mesh
     that models its walls (a double-walled mesh, whose volume is at most ``A * t``) is weighed
     by its own volume, as a solid; a mesh closed over its opening, filled or single-sheet is
     weighed as a shell of thickness ``t`` over its whole surface, its mass spread over the
     surface (``envs.mass``). A YCB container keeps its published mass, spread the same way;
  3. everything else is a solid: ``density * V`` with the category's density
     (:data:`CATEGORY_RULES`; a tool of two materials gets the volume-weighted mean, stated).

  The harness's floor (``TrialConfig.min_mass``, 20 g) still applies, and the source says so.
- ``volume``: the harness's own rule before this model, ``TrialConfig.density`` (500 kg/m^3)
  times the closed volume, at least ``min_mass``.

``V`` is the scene's: the mesh's when it is watertight, else its CoACD hulls' (the cached
decomposition the trial uses). Every trial records ``mass`` and ``mass_source``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import trimesh

from benchmarks.errors import BenchError
from handlegrasp.errors import choices

__all__ = ["MASS_MODELS", "DEFAULT_MASS_MODEL", "YCB_MASSES_FILE", "Rule", "CATEGORY_RULES",
           "DEFAULT_RULE", "MassEstimate", "ycb_masses", "rule_for", "estimate_mass",
           "trial_mass"]

MASS_MODELS = ("realistic", "volume")
DEFAULT_MASS_MODEL = "realistic"
YCB_MASSES_FILE = Path(__file__).resolve().with_name("ycb_masses.toml")

#: kg/m^3 of the materials the rules use (handbook values, rounded)
MATERIALS: dict[str, float] = {
    "ceramic": 2400.0, "glass": 2500.0, "steel": 7850.0, "aluminium": 2700.0, "wood": 700.0,
    "plastic": 1000.0, "hdpe": 950.0, "nylon": 1150.0, "leather": 900.0, "water": 1000.0,
    "brass": 8500.0,
}


@dataclass(frozen=True)
class Rule:
    """How a category is weighed: ``material`` at ``density`` (kg/m^3), a shell of
    ``thickness`` (m) when given, else a solid."""

    material: str
    density: float
    thickness: float | None = None

    def __post_init__(self) -> None:
        if not self.density > 0 or (self.thickness is not None and not self.thickness > 0):
            raise BenchError(f"a mass rule needs density > 0 and thickness > 0 or None, got "
                             f"{self.density!r}, {self.thickness!r}")


def _mix(**fractions: float) -> float:
    """Volume-weighted mean density of ``material=volume fraction`` pairs."""
    return sum(MATERIALS[m] * f for m, f in fractions.items()) / sum(fractions.values())


_M = MATERIALS
#: category word -> rule. Containers (and a ladle's scoop, a whisk's wire cage) are empty
#: shells; tools of two materials carry the mix's volume fractions in their material name.
CATEGORY_RULES: dict[str, Rule] = {
    # containers: shells of the stated wall
    "mug": Rule("ceramic", _M["ceramic"], 0.004), "cup": Rule("ceramic", _M["ceramic"], 0.003),
    "teacup": Rule("ceramic", _M["ceramic"], 0.003),
    "bowl": Rule("ceramic", _M["ceramic"], 0.004), "vase": Rule("ceramic", _M["ceramic"], 0.004),
    "teapot": Rule("ceramic", _M["ceramic"], 0.004), "glass": Rule("glass", _M["glass"], 0.003),
    "bucket": Rule("hdpe", _M["hdpe"], 0.002), "pitcher": Rule("plastic", _M["plastic"], 0.002),
    "jug": Rule("plastic", _M["plastic"], 0.002),
    "watering": Rule("plastic", _M["plastic"], 0.002),  # watering_can
    "pot": Rule("steel", _M["steel"], 0.001), "kettle": Rule("steel", _M["steel"], 0.0008),
    "pan": Rule("aluminium", _M["aluminium"], 0.003),
    "ladle": Rule("steel", _M["steel"], 0.001),  # a scoop: a container on a stick
    "whisk": Rule("steel wire cage", _M["steel"], 0.0005),  # a cage: its envelope, thin
    "bag": Rule("leather", _M["leather"], 0.002), "handbag": Rule("leather", _M["leather"], 0.002),
    # solids
    "bottle": Rule("water (full)", _M["water"]), "can": Rule("water (full)", _M["water"]),
    "fruit": Rule("water", _M["water"]),
    "fork": Rule("steel", _M["steel"]), "spoon": Rule("steel", _M["steel"]),
    "wrench": Rule("steel", _M["steel"]), "padlock": Rule("steel", _M["steel"]),
    "plier": Rule("60% steel, 40% plastic grips", _mix(steel=0.6, plastic=0.4)),
    "pliers": Rule("60% steel, 40% plastic grips", _mix(steel=0.6, plastic=0.4)),
    "watch": Rule("brass", _M["brass"]),  # pocket_watch
    "hammer": Rule("30% steel head, 70% wood shaft", _mix(steel=0.3, wood=0.7)),
    "axe": Rule("30% steel head, 70% wood shaft", _mix(steel=0.3, wood=0.7)),
    "knife": Rule("40% steel blade, 60% plastic handle", _mix(steel=0.4, plastic=0.6)),
    "scissors": Rule("40% steel blades, 60% plastic handles", _mix(steel=0.4, plastic=0.6)),
    "screwdriver": Rule("20% steel shaft, 80% plastic handle", _mix(steel=0.2, plastic=0.8)),
    "saw": Rule("30% steel blade, 70% plastic handle", _mix(steel=0.3, plastic=0.7)),
    "file": Rule("60% steel, 40% plastic handle", _mix(steel=0.6, plastic=0.4)),
    "trowel": Rule("30% steel blade, 70% wood handle", _mix(steel=0.3, wood=0.7)),
    "shovel": Rule("10% steel blade, 90% wood shaft", _mix(steel=0.1, wood=0.9)),
    "rake": Rule("10% steel head, 90% wood shaft", _mix(steel=0.1, wood=0.9)),
    "broom": Rule("wood", _M["wood"]), "pencil": Rule("wood", _M["wood"]),
    "spatula": Rule("nylon", _M["nylon"]), "toothbrush": Rule("plastic", _M["plastic"]),
    "hairbrush": Rule("plastic", _M["plastic"]), "brush": Rule("plastic", _M["plastic"]),
    "razor": Rule("plastic", _M["plastic"]), "marker": Rule("plastic", _M["plastic"]),
    "pen": Rule("plastic", _M["plastic"]), "toy": Rule("plastic", _M["plastic"]),
    "mirror": Rule("50% glass, 50% plastic", _mix(glass=0.5, plastic=0.5)),
    "clamp": Rule("80% plastic, 20% steel", _mix(plastic=0.8, steel=0.2)),
    "drill": Rule("80% plastic, 20% steel", _mix(plastic=0.8, steel=0.2)),
    "lid": Rule("70% glass, 30% steel", _mix(glass=0.7, steel=0.3)),
    "plate": Rule("ceramic", _M["ceramic"]),
}
#: any other category: plastic-like (about water)
DEFAULT_RULE = Rule("unknown category, plastic-like", _M["plastic"])


@dataclass(frozen=True)
class MassEstimate:
    """An object's mass (kg), how it is spread (``"solid"`` or ``"shell"``) and where it came
    from (``"ycb-published"``, ``"shell 3 mm ceramic 2400 kg/m3"``...)."""

    mass: float
    source: str
    distribution: str = "solid"

    def __post_init__(self) -> None:
        if not self.mass > 0 or self.distribution not in ("solid", "shell"):
            raise BenchError(f"bad mass estimate {self.mass!r} kg, {self.distribution!r}")


@lru_cache(maxsize=4)
def ycb_masses(path: Path = YCB_MASSES_FILE) -> dict[str, float]:
    """YCB stem (``"025_mug"``) -> published mass (kg), from ``ycb_masses.toml``."""
    from .gates import _toml

    with Path(path).open("rb") as fh:
        table = _toml().load(fh).get("masses", {})
    for name, value in table.items():
        if not (isinstance(value, int | float) and 0 < value < 100):
            raise BenchError(f"{path}: {name} = {value!r} is not a mass in kg")
    return {str(k): float(v) for k, v in table.items()}


def rule_for(category: str) -> Rule:
    """The rule of a category: its own name, else its first known word (``pocket_watch`` ->
    ``watch``; a plural ``s`` dropped), else :data:`DEFAULT_RULE`."""
    key = category.lower()
    if key in CATEGORY_RULES:
        return CATEGORY_RULES[key]
    for word in (w for w in re.split(r"[^a-z]+", key) if w):
        for cand in (word, word[:-1] if word.endswith("s") else word):
            if cand in CATEGORY_RULES:
                return CATEGORY_RULES[cand]
    return DEFAULT_RULE


def _kgm3(density: float) -> str:
    return f"{density:.0f} kg/m3"


def estimate_mass(corpus: str, name: str, category: str, mesh: trimesh.Trimesh,
                  volume: Callable[[], float], model: str = DEFAULT_MASS_MODEL,
                  old_density: float = 500.0, floor: float = 0.02) -> MassEstimate:
    """The mass of one object under ``model`` (see the module docstring).

    ``mesh`` is in metres; ``volume()`` gives its closed volume (m^3, called only when needed);
    ``old_density`` and ``floor`` are the harness's ``density`` and ``min_mass``.
    """
    if model not in MASS_MODELS:
        raise BenchError(f"unknown mass model {model!r}: one of {choices(MASS_MODELS)}")
    if model == "volume":
        mass = old_density * volume()
        return _floored(mass, f"volume {_kgm3(old_density)} (the old model)", "solid", floor)
    rule = rule_for(category)
    published = ycb_masses().get(name) if corpus == "ycb" else None
    if published is not None:
        shell = rule.thickness is not None and mesh.area * rule.thickness < volume()
        return MassEstimate(published, "ycb-published" + (", over the surface" if shell else ""),
                            "shell" if shell else "solid")
    if rule.thickness is not None:
        wall = mesh.area * rule.thickness
        v = volume()
        mm = f"{1000 * rule.thickness:g} mm"
        if wall < v:
            return _floored(rule.density * wall,
                            f"shell {mm} {rule.material} {_kgm3(rule.density)}", "shell", floor)
        return _floored(rule.density * v, f"walls of the mesh (thinner than {mm}) "
                        f"{rule.material} {_kgm3(rule.density)}", "solid", floor)
    return _floored(rule.density * volume(), f"solid {_kgm3(rule.density)} {rule.material}",
                    "solid", floor)


def _floored(mass: float, source: str, distribution: str, floor: float) -> MassEstimate:
    if mass < floor:
        return MassEstimate(floor, f"{source}; {1000 * mass:.1f} g raised to the "
                            f"{1000 * floor:g} g floor", distribution)
    return MassEstimate(mass, source, distribution)


def trial_mass(obj: Any, mesh: trimesh.Trimesh, trial_config: Any,
               model: str = DEFAULT_MASS_MODEL) -> tuple[Any, MassEstimate]:
    """The trial's harness settings with the object's mass in them, and the estimate.

    ``obj`` is a :class:`~benchmarks.corpora.BenchObject`, ``mesh`` its mesh, ``trial_config``
    an ``envs.TrialConfig`` or None. Under ``volume`` the settings are returned unchanged (the
    scene weighs the object itself); else ``mass`` and ``mass_distribution`` are set.
    """
    import dataclasses

    import envs
    from envs.decompose import decompose
    from envs.mass import closed_volume
    from envs.scene import load_object

    config = trial_config if trial_config is not None else envs.TrialConfig()
    loaded = load_object(mesh)
    world = loaded.copy()
    world.apply_scale(config.scale)

    def volume() -> float:
        hulls: tuple = ()
        if not (world.is_watertight and abs(world.volume) > 1e-12):
            hulls = tuple(v * config.scale for v in decompose(loaded, config).vertices)
        return closed_volume(world, hulls)

    estimate = estimate_mass(obj.corpus, obj.name, obj.category, world, volume, model,
                             old_density=config.density, floor=config.min_mass)
    if model == "volume":
        return trial_config, estimate
    return (dataclasses.replace(config, mass=estimate.mass,
                                mass_distribution=estimate.distribution), estimate)
