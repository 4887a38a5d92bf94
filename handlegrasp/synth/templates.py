"""The 12 two-part training templates of paper IV.A, each with the part people grasp.

Each template draws one variation from a generator: sizes, bending and tapering change while the
object keeps its appearance (paper: "without changing the whole appearance of the object").
Sizes are in metres, z is up. Together the parts span the paper's representative shapes:
cylinders (e1 = 0.1, e2 = 1), boxes (0.1, 0.1), ellipsoids (1, 1), the square-sectioned
spindle (1, 0.1), tapered and bent ones.

A template returns ``(parts, handle)``: a list of (15,) parameter vectors and the index of the
part people grasp.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from handlegrasp.synth.primitives import axis_point, bent_handle, params, segment

__all__ = ["TEMPLATES", "TEMPLATE_FUNCTIONS", "Template", "side_loop", "top_arch"]

Template = Callable[[np.random.Generator], tuple[list[np.ndarray], int]]

# How far the ends of a handle sink into the body, in units of the handle's cross radius:
# enough that the union is one body, small enough that the visible handle stays whole.
EMBED = 0.8


def side_loop(
    radius_at: Callable[[float], float],
    z_center: float,
    loop_radius: float,
    half_angle: float,
    cross: float,
    azimuth: float = 0.0,
    shape: tuple[float, float] = (0.1, 1.0),
) -> np.ndarray:
    """A C-shaped handle on the side of an upright round body (mug, cup, jug).

    ``radius_at(z)`` is the body's radius at height z; the loop lies in the vertical plane at
    ``azimuth`` and its two ends sink ``EMBED * cross`` into the body wall.
    """
    reach = loop_radius * np.sin(half_angle)
    lo, hi = z_center - reach, z_center + reach
    wall = min(radius_at(lo), radius_at(hi))
    out = np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
    apex_r = wall - EMBED * cross + loop_radius * (1.0 - np.cos(half_angle))
    apex = out * apex_r + np.array([0.0, 0.0, z_center])
    return bent_handle(apex, out, (0, 0, 1), loop_radius, half_angle, (cross, cross), shape)


def top_arch(
    span: float, z_ends: float, cross: float, azimuth: float = 0.0, half_angle: float = np.pi / 2
) -> np.ndarray:
    """An arched handle over the top of a body (bucket, bag), ends at ``+-span`` on ``z_ends``."""
    radius = span / np.sin(half_angle)
    tangent = np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
    apex = np.array([0.0, 0.0, z_ends + radius * (1.0 - np.cos(half_angle))])
    return bent_handle(apex, (0, 0, 1), tangent, radius, half_angle, (cross, cross))


def _tapered_radius(rb: float, hh: float, k: float) -> Callable[[float], float]:
    return lambda z: rb * (1.0 + k * z / hh)


def mug(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    rb, hh = 0.04 * rng.uniform(0.8, 1.25), 0.05 * rng.uniform(0.8, 1.3)
    body = params((rb, rb, hh), (0.1, 1.0))
    cross = 0.0075 * rng.uniform(0.75, 1.3)
    half = np.pi * rng.uniform(0.55, 0.65)
    rho = min(0.03 * rng.uniform(0.8, 1.2), 0.92 * (hh - cross) / np.sin(half))
    handle = side_loop(lambda z: rb, hh * rng.uniform(-0.1, 0.1), rho, half, cross)
    return [body, handle], 1


def cup(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    rb = 0.04 * rng.uniform(0.8, 1.25)
    hh = 0.033 * rng.uniform(0.8, 1.25)
    k = rng.uniform(0.15, 0.35)
    body = params((rb, rb, hh), (0.1, 1.0), taper=(k, k))
    cross = 0.005 * rng.uniform(0.75, 1.3)
    half = np.pi * rng.uniform(0.6, 0.7)
    rho = min(0.019 * rng.uniform(0.8, 1.2), 0.9 * (hh - cross) / np.sin(half))
    handle = side_loop(_tapered_radius(rb, hh, k), 0.1 * hh, rho, half, cross)
    return [body, handle], 1


def bucket(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    rb, hh, k = 0.12 * rng.uniform(0.8, 1.25), 0.13 * rng.uniform(0.8, 1.25), rng.uniform(0.1, 0.3)
    body = params((rb, rb, hh), (0.1, 1.0), taper=(k, k))
    cross = 0.005 * rng.uniform(0.75, 1.4)
    z_ends = 0.9 * hh  # below the rim: the meshed rim is chamfered by the coarse profile
    span = rb * (1.0 + k * z_ends / hh) - 2.0 * cross
    return [body, top_arch(span, z_ends, cross, half_angle=np.pi * rng.uniform(0.48, 0.52))], 1


def bag(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    size = np.array([0.12, 0.04, 0.1]) * rng.uniform(0.8, 1.25, 3)
    body = params(size, (0.1, 0.1))
    cross = 0.008 * rng.uniform(0.75, 1.3)
    span = 0.05 * rng.uniform(0.75, 1.3)
    arch = top_arch(span, size[2] - 2.0 * cross, cross, half_angle=np.pi * rng.uniform(0.45, 0.55))
    return [body, arch], 1


def pocket_watch(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    rd, th = 0.025 * rng.uniform(0.8, 1.25), 0.0065 * rng.uniform(0.8, 1.25)
    body = params((rd, rd, th), (rng.uniform(0.4, 0.6), 1.0))
    cross = 0.0016 * rng.uniform(0.8, 1.25)
    rho, half = 0.0065 * rng.uniform(0.8, 1.25), np.pi * rng.uniform(0.68, 0.76)
    end_x = rho * np.sin(half)
    end_y = np.sqrt(rd**2 - end_x**2) - EMBED * cross - 0.1 * rd
    apex = (0.0, end_y + rho * (1.0 - np.cos(half)), 0.0)
    ring = bent_handle(apex, (0, 1, 0), (1, 0, 0), rho, half, (cross, cross))
    return [body, ring], 0


def bottle(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    rb, hh = 0.035 * rng.uniform(0.8, 1.25), 0.09 * rng.uniform(0.8, 1.25)
    body = params((rb, rb, hh), (rng.uniform(0.1, 0.3), 1.0))
    rn = 0.013 * rng.uniform(0.8, 1.25)
    nl = 0.055 * rng.uniform(0.8, 1.25)
    k = rng.uniform(-0.45, -0.15)
    neck = segment((0, 0, hh - 0.3 * nl), (0, 0, hh + nl), (rn, rn), (0.1, 1.0), taper=(k, k))
    return [body, neck], 0


def pencil(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    half, r = 0.085 * rng.uniform(0.8, 1.25), 0.0036 * rng.uniform(0.8, 1.25)
    shaft = segment((0, 0, -half), (0, 0, half), (r, r), (0.1, 1.0))
    k, tip_len = rng.uniform(-0.95, -0.8), 0.018 * rng.uniform(0.8, 1.25)
    tip_r = 0.98 * r / (1.0 - k)
    tip = segment((0, 0, half - 0.15 * tip_len), (0, 0, half + tip_len), (tip_r, tip_r),
                  (0.1, 1.0), taper=(k, k))
    return [shaft, tip], 0


def toothbrush(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    half = 0.08 * rng.uniform(0.8, 1.25)
    cross = np.array([0.0065, 0.0045]) * rng.uniform(0.8, 1.25)
    handle = params((*cross, half), (1.0, 0.1), bend=(rng.uniform(0.0, 0.25) / half, np.pi / 2))
    end = axis_point(handle, 0.85)
    head_size = np.array([0.0055, 0.0075, 0.014]) * rng.uniform(0.8, 1.25, 3)
    head = params(head_size, (0.1, 0.1), position=end + (0, 0.5 * head_size[1], 0.6 * head_size[2]))
    return [handle, head], 0


def spoon(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    half = 0.07 * rng.uniform(0.8, 1.25)
    cross = np.array([0.0055, 0.0018]) * rng.uniform(0.8, 1.25)
    handle = params((*cross, half), (0.3, 0.3), bend=(rng.uniform(0.0, 0.2) / half, np.pi / 2))
    bowl_size = np.array([0.017, 0.0065, 0.026]) * rng.uniform(0.8, 1.25, 3)
    end = axis_point(handle, 1.0)
    bowl = params(bowl_size, (1.0, 1.0), position=end + (0, 0, 0.8 * bowl_size[2]))
    return [handle, bowl], 0


def fork(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    half = 0.065 * rng.uniform(0.8, 1.25)
    cross = np.array([0.005, 0.002]) * rng.uniform(0.8, 1.25)
    handle = params((*cross, half), (0.3, 0.3), bend=(rng.uniform(0.0, 0.2) / half, np.pi / 2))
    head_size = np.array([0.011, 0.0016, 0.024]) * rng.uniform(0.8, 1.25, 3)
    end = axis_point(handle, 1.0)
    head = params(
        head_size, (0.1, 0.1), taper=(rng.uniform(0.0, 0.3), 0.0),
        position=end + (0, 0, 0.85 * head_size[2]),
    )
    return [handle, head], 0


def knife(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    hl, bl = 0.1 * rng.uniform(0.8, 1.25), 0.16 * rng.uniform(0.8, 1.25)
    cross = np.array([0.0085, 0.011]) * rng.uniform(0.8, 1.25)
    handle = segment((0, 0, -hl), (0, 0, 0.005), cross, (0.5, 0.5))
    blade_cross = (0.0012 * rng.uniform(0.8, 1.25), 0.012 * rng.uniform(0.8, 1.25))
    blade = segment((0, 0, -0.004), (0, 0, bl), blade_cross, (0.1, 0.1),
                    taper=(0.0, rng.uniform(-0.6, -0.2)))
    return [handle, blade], 0


def hammer(rng: np.random.Generator) -> tuple[list[np.ndarray], int]:
    half = 0.14 * rng.uniform(0.8, 1.25)
    cross = np.array([0.013, 0.0095]) * rng.uniform(0.8, 1.25)
    k = rng.uniform(-0.2, 0.1)
    shaft = segment((0, 0, -half), (0, 0, half), cross, (0.1, 1.0), taper=(k, k))
    hl, hw = 0.055 * rng.uniform(0.8, 1.25), 0.015 * rng.uniform(0.8, 1.25)
    z = half - 0.6 * hw
    head = segment((-hl, 0, z), (hl, 0, z), (hw, hw), (0.1, 0.1), x_hint=(0, 1, 0))
    return [shaft, head], 0


TEMPLATE_FUNCTIONS: dict[str, Template] = {
    "mug": mug,
    "cup": cup,
    "bucket": bucket,
    "bag": bag,
    "pocket_watch": pocket_watch,
    "bottle": bottle,
    "pencil": pencil,
    "toothbrush": toothbrush,
    "spoon": spoon,
    "fork": fork,
    "knife": knife,
    "hammer": hammer,
}

TEMPLATES: tuple[str, ...] = tuple(TEMPLATE_FUNCTIONS)
