"""Novel everyday objects for evaluation only: never among the training templates.

Twenty handle-bearing objects from a kitchen, a workshop, a bathroom and a garden, each welded
from superquadric primitives with the part people grasp labelled, then randomly rotated,
translated and scaled. Proportions follow real objects (sizes in metres before scaling); the
labels are the obvious human choice (the pan by its handle, the rake by its shaft).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from handlegrasp.errors import InputError, choices
from handlegrasp.synth.objects import RESOLUTION, SynthObject, SynthSpec, random_pose, transformed
from handlegrasp.synth.primitives import params, segment
from handlegrasp.synth.templates import side_loop, top_arch

__all__ = ["NOVEL", "HOLDOUT", "ROOMS", "novel_spec", "make_novel", "novel_specs", "novel_dataset"]

Builder = Callable[[np.random.Generator], tuple[list[np.ndarray], int]]


def _u(rng: np.random.Generator, lo: float = 0.8, hi: float = 1.25, n: int | None = None):
    return rng.uniform(lo, hi, n)


# ----------------------------------------------------------------------------- kitchen
def pan(rng):
    r, h = 0.12 * _u(rng), 0.022 * _u(rng)
    body = params((r, r, h), (0.3, 1.0), taper=(0.12, 0.12))
    length, tilt = 0.19 * _u(rng), rng.uniform(0.0, 0.25)
    start = np.array([r - 0.01, 0.0, 0.3 * h])
    end = start + length * np.array([np.cos(tilt), 0.0, np.sin(tilt)])
    handle = segment(start, end, np.array([0.009, 0.013]) * _u(rng, n=2), (0.4, 0.4),
                     x_hint=(0, 0, 1))
    return [body, handle], 1


def pot(rng):
    r, h = 0.1 * _u(rng), 0.075 * _u(rng)
    body = params((r, r, h), (0.1, 1.0))
    cross, half = 0.008 * _u(rng), np.pi * rng.uniform(0.55, 0.65)
    rho = min(0.035 * _u(rng), 0.9 * (h - cross) / np.sin(half))
    return [body, side_loop(lambda z: r, 0.2 * h, rho, half, cross)], 1


def ladle(rng):
    r = 0.045 * _u(rng)
    bowl = params((r, r, 0.6 * r), (1.0, 1.0))
    tilt, length = rng.uniform(0.1, 0.35), 0.28 * _u(rng)
    start = np.array([0.55 * r, 0.0, 0.2 * r])
    end = start + length * np.array([np.sin(tilt), 0.0, np.cos(tilt)])
    handle = segment(start, end, np.array([0.007, 0.0025]) * _u(rng, n=2), (0.4, 0.4),
                     x_hint=(0, 1, 0))
    return [bowl, handle], 1


def spatula(rng):
    half = 0.1 * _u(rng)
    handle = segment((0, 0, -half), (0, 0, half), np.array([0.011, 0.007]) * _u(rng, n=2),
                     (0.5, 0.5))
    blade_size = np.array([0.04, 0.0018, 0.05]) * _u(rng, n=3)
    blade = params(blade_size, (0.1, 0.1), taper=(rng.uniform(0.0, 0.3), 0.0),
                   position=(0, 0, half + 0.9 * blade_size[2]))
    return [handle, blade], 0


def pitcher(rng):
    r, h = 0.065 * _u(rng), 0.1 * _u(rng)
    k = rng.uniform(-0.2, 0.0)
    body = params((r, r, h), (0.2, 1.0), taper=(k, k))
    cross, half = 0.009 * _u(rng), np.pi * rng.uniform(0.55, 0.65)
    rho = min(0.05 * _u(rng), 0.85 * (h - cross) / np.sin(half))
    handle = side_loop(lambda z: r * (1 + k * z / h), 0.1 * h, rho, half, cross)
    top = r * (1 + k * 0.85)
    spout = segment((-0.6 * top, 0, 0.85 * h), (-top - 0.035 * _u(rng), 0, 1.0 * h + 0.01),
                    (0.012, 0.009), (0.3, 1.0), taper=(-0.4, -0.4))
    return [body, handle, spout], 1


def whisk(rng):
    half = 0.065 * _u(rng)
    handle = segment((0, 0, -half), (0, 0, half), np.array([0.011, 0.011]) * _u(rng), (0.3, 1.0))
    head_r, head_h = 0.03 * _u(rng), 0.08 * _u(rng)
    head = params((head_r, head_r, head_h), (1.0, 1.0), taper=(0.35, 0.35),
                  position=(0, 0, half + 0.8 * head_h))
    return [handle, head], 0


# ----------------------------------------------------------------------------- workshop
def screwdriver(rng):
    half = 0.05 * _u(rng)
    handle = segment((0, 0, -half), (0, 0, half), np.array([0.015, 0.015]) * _u(rng), (0.4, 1.0),
                     taper=(rng.uniform(-0.2, 0.0),) * 2)
    length, r = 0.1 * _u(rng), 0.003 * _u(rng)
    shaft = segment((0, 0, half - 0.01), (0, 0, half + length), (r, r), (0.1, 1.0))
    return [handle, shaft], 0


def wrench(rng):
    half = 0.09 * _u(rng)
    shaft = segment((0, 0, -half), (0, 0, half), np.array([0.009, 0.0035]) * _u(rng, n=2),
                    (0.2, 0.3))
    r = 0.02 * _u(rng)
    head = params((r, r, 0.005 * _u(rng)), (0.1, 1.0), rotation=np.array(
        [[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]]).T, position=(0, 0, half + 0.6 * r))
    return [shaft, head], 0


def saw(rng):
    hl = 0.055 * _u(rng)
    handle = segment((0, 0, -hl), (0, 0, hl), np.array([0.014, 0.04]) * _u(rng, n=2), (0.3, 0.3))
    bl = 0.2 * _u(rng)
    blade = segment((0, 0, 0.7 * hl), (0, 0, hl + 2 * bl), np.array([0.0009, 0.045]) * _u(rng, n=2),
                    (0.1, 0.1), taper=(0.0, rng.uniform(-0.5, -0.2)))
    return [handle, blade], 0


def file_tool(rng):
    hl = 0.05 * _u(rng)
    handle = segment((0, 0, -hl), (0, 0, hl), np.array([0.012, 0.012]) * _u(rng), (0.5, 1.0))
    bl = 0.075 * _u(rng)
    blade = segment((0, 0, hl - 0.01), (0, 0, hl + 2 * bl),
                    np.array([0.009, 0.0025]) * _u(rng, n=2),
                    (0.1, 0.1), taper=(rng.uniform(-0.5, -0.2), 0.0))
    return [handle, blade], 0


def axe(rng):
    half = 0.3 * _u(rng)
    shaft = segment((0, 0, -half), (0, 0, half), np.array([0.017, 0.012]) * _u(rng, n=2),
                    (0.2, 1.0))
    hl, hw = 0.08 * _u(rng), 0.045 * _u(rng)
    z = half - 0.7 * hw
    head = segment((-0.3 * hl, 0, z), (hl, 0, z), (hw, 0.012 * _u(rng)), (0.1, 0.1),
                   x_hint=(0, 0, 1), taper=(0.3, -0.6))
    return [shaft, head], 0


# ----------------------------------------------------------------------------- bathroom
def hairbrush(rng):
    half = 0.06 * _u(rng)
    handle = segment((0, 0, -half), (0, 0, half), np.array([0.011, 0.008]) * _u(rng, n=2),
                     (0.5, 0.5))
    head_size = np.array([0.035, 0.013, 0.05]) * _u(rng, n=3)
    head = params(head_size, (0.5, 0.4), position=(0, 0, half + 0.85 * head_size[2]))
    return [handle, head], 0


def razor(rng):
    half = 0.055 * _u(rng)
    handle = segment((0, 0, -half), (0, 0, half), np.array([0.006, 0.006]) * _u(rng), (0.3, 1.0))
    hl = 0.02 * _u(rng)
    z = half + 0.002
    head = segment((-hl, 0, z), (hl, 0, z), np.array([0.004, 0.006]) * _u(rng, n=2), (0.2, 0.2),
                   x_hint=(0, 1, 0))
    return [handle, head], 0


def toilet_brush(rng):
    half = 0.17 * _u(rng)
    handle = segment((0, 0, -half), (0, 0, half), np.array([0.008, 0.008]) * _u(rng), (0.1, 1.0))
    r, h = 0.038 * _u(rng), 0.05 * _u(rng)
    head = params((r, r, h), (0.6, 1.0), position=(0, 0, -half - 0.8 * h))
    return [handle, head], 0


def hand_mirror(rng):
    r = 0.07 * _u(rng)
    disk = params((r, 0.008 * _u(rng), r), (1.0, 0.2))  # a disk in the xz plane
    half = 0.06 * _u(rng)
    handle = segment((0, 0, -r - 2 * half + 0.01), (0, 0, -0.8 * r),
                     np.array([0.012, 0.009]) * _u(rng, n=2), (0.4, 0.4))
    return [disk, handle], 1


# ----------------------------------------------------------------------------- garden
def trowel(rng):
    half = 0.055 * _u(rng)
    handle = segment((0, 0, -half), (0, 0, half), np.array([0.015, 0.015]) * _u(rng), (0.4, 1.0))
    bl = 0.07 * _u(rng)
    blade = segment((0, 0, half - 0.01), (0, 0, half + 2 * bl), (0.04 * _u(rng), 0.002), (0.1, 0.1),
                    taper=(rng.uniform(-0.8, -0.5), 0.0))
    return [handle, blade], 0


def rake(rng):
    half = 0.6 * _u(rng)
    shaft = segment((0, 0, -half), (0, 0, half), np.array([0.013, 0.013]) * _u(rng), (0.1, 1.0))
    hl = 0.2 * _u(rng)
    z = half + 0.005
    head = segment((-hl, 0, z), (hl, 0, z), np.array([0.015, 0.025]) * _u(rng, n=2), (0.1, 0.1),
                   x_hint=(0, 1, 0))
    return [shaft, head], 0


def shovel(rng):
    half = 0.45 * _u(rng)
    shaft = segment((0, 0, -half), (0, 0, half), np.array([0.018, 0.018]) * _u(rng), (0.1, 1.0))
    bl = 0.15 * _u(rng)
    blade = segment((0, 0, half - 0.03), (0, 0, half + 2 * bl), (0.12 * _u(rng), 0.01),
                    (0.2, 0.1), taper=(rng.uniform(-0.3, 0.0), 0.0))
    return [shaft, blade], 0


def broom(rng):
    half = 0.6 * _u(rng)
    shaft = segment((0, 0, -half), (0, 0, half), np.array([0.012, 0.012]) * _u(rng), (0.1, 1.0))
    size = np.array([0.15, 0.03, 0.06]) * _u(rng, n=3)
    head = params(size, (0.2, 0.2), taper=(rng.uniform(0.0, 0.3), 0.0),
                  position=(0, 0, -half - 0.7 * size[2]))
    return [shaft, head], 0


def watering_can(rng):
    r, h = 0.09 * _u(rng), 0.12 * _u(rng)
    body = params((r, r, h), (0.1, 1.0))
    cross = 0.009 * _u(rng)
    handle = top_arch(0.6 * r, h - 2.0 * cross, cross)
    length = 0.25 * _u(rng)
    start = np.array([0.0, 0.6 * r, -0.4 * h])
    end = start + length * np.array([0.0, np.cos(0.8), np.sin(0.8)])
    spout = segment(start, end, (0.012, 0.012), (0.1, 1.0), taper=(-0.5, -0.5))
    return [body, handle, spout], 1


# ----------------------------------------------------------------------------- held out
# Written before any decision rule was tuned and scored only after, to check that what was
# tuned on the objects above carries over.
def chisel(rng):
    hl = 0.055 * _u(rng)
    handle = segment((0, 0, -hl), (0, 0, hl), np.array([0.014, 0.014]) * _u(rng), (0.4, 1.0))
    bl = 0.06 * _u(rng)
    blade = segment((0, 0, hl - 0.01), (0, 0, hl + 2 * bl), np.array([0.01, 0.003]) * _u(rng, n=2),
                    (0.1, 0.1), taper=(0.3, -0.4))
    return [handle, blade], 0


def paintbrush(rng):
    hl = 0.08 * _u(rng)
    handle = segment((0, 0, -hl), (0, 0, hl), np.array([0.007, 0.005]) * _u(rng, n=2), (0.5, 0.5),
                     taper=(0.4, 0.4))
    size = np.array([0.02, 0.006, 0.025]) * _u(rng, n=3)
    head = params(size, (0.3, 0.2), taper=(-0.3, -0.5), position=(0, 0, hl + 0.8 * size[2]))
    return [handle, head], 0


def pizza_cutter(rng):
    hl = 0.055 * _u(rng)
    handle = segment((0, 0, -hl), (0, 0, hl), np.array([0.012, 0.012]) * _u(rng), (0.4, 1.0))
    r = 0.045 * _u(rng)
    wheel = params((r, 0.0015 * _u(rng), r), (1.0, 0.2), position=(0, 0, hl + 0.8 * r))
    return [handle, wheel], 0


def hoe(rng):
    half = 0.6 * _u(rng)
    shaft = segment((0, 0, -half), (0, 0, half), np.array([0.014, 0.014]) * _u(rng), (0.1, 1.0))
    size = np.array([0.08, 0.003, 0.05]) * _u(rng, n=3)
    blade = segment((0, -0.005, half), (0, 0.12 * _u(rng), half - 0.02), (size[0], size[1]),
                    (0.1, 0.1), x_hint=(1, 0, 0))
    return [shaft, blade], 0


def potato_masher(rng):
    hl = 0.07 * _u(rng)
    handle = segment((0, 0, -hl), (0, 0, hl), np.array([0.012, 0.012]) * _u(rng), (0.4, 1.0))
    r = 0.045 * _u(rng)
    plate = params((r, r, 0.006 * _u(rng)), (0.2, 1.0), position=(0, 0, hl + 0.004))
    return [handle, plate], 0


def mallet(rng):
    half = 0.13 * _u(rng)
    shaft = segment((0, 0, -half), (0, 0, half), np.array([0.011, 0.011]) * _u(rng), (0.1, 1.0))
    r, hl = 0.03 * _u(rng), 0.06 * _u(rng)
    z = half - 0.5 * r
    head = segment((-hl, 0, z), (hl, 0, z), (r, r), (0.1, 1.0), x_hint=(0, 1, 0))
    return [shaft, head], 0


def fly_swatter(rng):
    half = 0.2 * _u(rng)
    handle = segment((0, 0, -half), (0, 0, half), np.array([0.004, 0.003]) * _u(rng, n=2),
                     (0.3, 0.3))
    size = np.array([0.05, 0.0015, 0.055]) * _u(rng, n=3)
    mesh_part = params(size, (0.2, 0.1), position=(0, 0, half + 0.95 * size[2]))
    return [handle, mesh_part], 0


def teapot(rng):
    r = 0.075 * _u(rng)
    body = params((r, r, 0.75 * r), (1.0, 1.0))
    cross, half = 0.008 * _u(rng), np.pi * rng.uniform(0.55, 0.65)
    rho = 0.035 * _u(rng)
    radius_at = lambda z: r * np.sqrt(max(1.0 - (z / (0.75 * r)) ** 2, 0.0))  # noqa: E731
    handle = side_loop(radius_at, 0.05 * r, rho, half, cross)
    spout = segment((-0.7 * r, 0, -0.1 * r), (-1.5 * r, 0, 0.6 * r), (0.012, 0.012), (0.3, 1.0),
                    taper=(-0.5, -0.5))
    return [body, handle, spout], 1


HOLDOUT: dict[str, tuple[str, Builder]] = {
    "chisel": ("workshop", chisel),
    "paintbrush": ("workshop", paintbrush),
    "pizza_cutter": ("kitchen", pizza_cutter),
    "hoe": ("garden", hoe),
    "potato_masher": ("kitchen", potato_masher),
    "mallet": ("workshop", mallet),
    "fly_swatter": ("garden", fly_swatter),
    "teapot": ("kitchen", teapot),
}


NOVEL: dict[str, tuple[str, Builder]] = {
    "pan": ("kitchen", pan),
    "pot": ("kitchen", pot),
    "ladle": ("kitchen", ladle),
    "spatula": ("kitchen", spatula),
    "pitcher": ("kitchen", pitcher),
    "whisk": ("kitchen", whisk),
    "screwdriver": ("workshop", screwdriver),
    "wrench": ("workshop", wrench),
    "saw": ("workshop", saw),
    "file": ("workshop", file_tool),
    "axe": ("workshop", axe),
    "hairbrush": ("bathroom", hairbrush),
    "razor": ("bathroom", razor),
    "toilet_brush": ("bathroom", toilet_brush),
    "hand_mirror": ("bathroom", hand_mirror),
    "trowel": ("garden", trowel),
    "rake": ("garden", rake),
    "shovel": ("garden", shovel),
    "broom": ("garden", broom),
    "watering_can": ("garden", watering_can),
}
ROOMS = ("kitchen", "workshop", "bathroom", "garden")


def novel_spec(name: str, variation: int = 0, seed: int = 0, *, posed: bool = True) -> SynthSpec:
    """One novel object's parts and label.

    The object is randomly rotated, translated and scaled when ``posed``.
    """
    if name not in NOVEL and name not in HOLDOUT:
        raise InputError(f"unknown novel object {name!r}; valid: {choices([*NOVEL, *HOLDOUT])}")
    if isinstance(variation, bool) or not isinstance(variation, (int, np.integer)) or variation < 0:
        raise InputError(f"variation must be an int >= 0, got {variation!r}")
    room, builder = NOVEL[name] if name in NOVEL else HOLDOUT[name]
    index = list(NOVEL).index(name) if name in NOVEL else 500 + list(HOLDOUT).index(name)
    rng = np.random.default_rng([int(seed), 1000 + index, int(variation)])
    parts, handle = builder(rng)
    spec = SynthSpec(name, int(variation), np.stack(parts), handle, room)
    return transformed(spec, *random_pose(rng)) if posed else spec


def make_novel(name: str, variation: int = 0, seed: int = 0, *, posed: bool = True,
               resolution: int = RESOLUTION) -> SynthObject:
    """One novel object, welded (see :func:`novel_spec`)."""
    return novel_spec(name, variation, seed, posed=posed).build(resolution)


def _names(group: str) -> list[str]:
    groups = {"novel": list(NOVEL), "holdout": list(HOLDOUT), "all": [*NOVEL, *HOLDOUT]}
    if group not in groups:
        raise InputError(f"unknown group {group!r}; valid: {choices(groups)}")
    return groups[group]


def novel_specs(per_object: int = 5, seed: int = 0, group: str = "novel") -> list[SynthSpec]:
    """``per_object`` posed variations of every object of ``group`` (no meshes).

    ``group``: ``"novel"`` (the main set), ``"holdout"`` (scored only after tuning) or ``"all"``.
    """
    return [novel_spec(n, v, seed) for n in _names(group) for v in range(per_object)]


def novel_dataset(per_object: int = 5, seed: int = 0, group: str = "novel") -> list[SynthObject]:
    """``per_object`` posed variations of every object of ``group``, welded."""
    return [s.build() for s in novel_specs(per_object, seed, group)]
