"""The kinds of hollow container: a body profile, a wall thickness and handles of real
proportions, drawn from a generator.

A kind returns a :class:`Design`: the outer profile of an upright body of revolution (z up,
base at z = 0, open at the top), its wall and base thickness, and the handles as swept tubes
(planar paths with a cross-section). :mod:`handlegrasp.synth.hollow` turns a design into a mesh.
Sizes are in metres and follow real objects (a 8 cm mug, a 25 cm bucket). Every handle end is
a short straight stub entering the wall horizontally and stopping halfway through it, so the
handle fuses with the wall without showing inside the cavity.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from handlegrasp.synth.sweep import SECTIONS, fillet_path

__all__ = ["Design", "Handle", "KINDS", "KIND_FUNCTIONS", "WALL_SHARE"]

WALL_SHARE = (0.02, 0.08)  # wall thickness as a share of the body's diameter (issue 13)
BASE_SHARE = (1.0, 2.0)  # base thickness in walls
# Heights of the profile: as many as make the wall's facets about as tall as they are wide
# (long slivers are not what scans or fine CAD exports give), at least enough to draw a belly.
MIN_LEVELS, BULGE_LEVELS, MAX_LEVELS = 2, 24, 40
# A fillet's radius in half-thicknesses of the tube: a bend tighter than one half-thickness
# folds the tube's inner side through itself.
MIN_BEND = 1.5


@dataclass(frozen=True)
class Handle:
    """A tube swept along a planar path (see :func:`handlegrasp.synth.sweep.tube`).

    Attributes
    ----------
    path : (m, 3) float
    cross : (2,) float
        Semi-axes: in the path's plane, across it.
    normal : (3,) float
        The plane's normal.
    """

    path: np.ndarray
    cross: tuple[float, float]
    normal: tuple[float, float, float]


@dataclass(frozen=True)
class Design:
    """One container before meshing.

    Attributes
    ----------
    heights, radii : (n,) float
        Outer profile r(z), heights from 0 (the base) to the rim, increasing.
    wall, base : float
        Horizontal wall thickness and base thickness.
    handles : list of Handle
        All labelled as the handle (a pot's two lugs are one label).
    traits : dict
        What was drawn (handle shape, section, proportions), for reports.
    """

    heights: np.ndarray
    radii: np.ndarray
    wall: float
    base: float
    handles: list[Handle]
    traits: dict = field(default_factory=dict)

    @property
    def height(self) -> float:
        return float(self.heights[-1])

    @property
    def diameter(self) -> float:
        return float(2.0 * self.radii.max())

    def radius_at(self, z: float) -> float:
        return float(np.interp(z, self.heights, self.radii))


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _section(rng: np.random.Generator, round_r: tuple[float, float],
             flat: tuple[float, float], p_flat: float = 0.5) -> tuple[str, tuple[float, float]]:
    """A round (radius range) or flat (thickness, width: half-sizes, each +-15%) cross-section."""
    if rng.random() < p_flat:
        return "flat", (flat[0] * _u(rng, 0.85, 1.15), flat[1] * _u(rng, 0.85, 1.15))
    r = _u(rng, *round_r)
    return "round", (r, r)


def _body(rng: np.random.Generator, r_base: float, r_top: float, height: float,
          bulge: float = 0.0) -> tuple[np.ndarray, np.ndarray, float, float]:
    width = 2.0 * np.pi * max(r_base, r_top) / SECTIONS
    levels = int(np.clip(np.ceil(height / width) + 1, BULGE_LEVELS if bulge else MIN_LEVELS,
                         MAX_LEVELS))
    z = np.linspace(0.0, height, levels)
    r = (r_base + (r_top - r_base) * z / height) * (1.0 + bulge * np.sin(np.pi * z / height))
    wall = _u(rng, *WALL_SHARE) * 2.0 * float(r.max())
    return z, r, wall, wall * _u(rng, *BASE_SHARE)


def _side_loop(z: np.ndarray, r: np.ndarray, wall: float, lo: float, hi: float, reach: float,
               cross: tuple[float, float], shape: str, rng: np.random.Generator) -> Handle:
    """A C (half ellipse) or D (rounded rectangle: straight grip) loop at azimuth 0, its ends
    at heights ``lo``/``hi`` halfway into the wall, its grip ``reach`` outside the widest wall
    between them; ``z``, ``r`` (n,) the body's profile."""
    x1, x2 = np.interp(lo, z, r) - wall / 2, np.interp(hi, z, r) - wall / 2
    span = np.linspace(lo, hi, 16)
    out = float(np.interp(span, z, r).max()) + reach  # the grip's axis, clear of the wall
    if shape == "C":
        s = np.linspace(0.0, 1.0, 41)
        base = x1 + (x2 - x1) * s
        x = base + (out - (x1 + x2) / 2) * np.sin(np.pi * s)
        zz = (lo + hi) / 2 - (hi - lo) / 2 * np.cos(np.pi * s)
        path = np.stack([x, np.zeros_like(x), zz], -1)
    else:
        corners = np.array([[x1, 0, lo], [out, 0, lo], [out, 0, hi], [x2, 0, hi]])
        bend = max(_u(rng, 0.3, 0.5) * min(reach, hi - lo), MIN_BEND * cross[0])
        path = fillet_path(corners, bend)
    return Handle(path, cross, (0.0, 1.0, 0.0))


def mug(rng: np.random.Generator) -> Design:
    r = 0.04 * _u(rng, 0.85, 1.2)
    h = 2 * r * _u(rng, 0.9, 1.3)
    z, rr, wall, base = _body(rng, r, r * _u(rng, 1.0, 1.1), h)
    shape = "C" if rng.random() < 0.5 else "D"
    section, cross = _section(rng, (0.0045, 0.006), (0.003, 0.008))
    span, centre = _u(rng, 0.55, 0.75) * h, _u(rng, 0.45, 0.55) * h
    handle = _side_loop(z, rr, wall, centre - span / 2, centre + span / 2,
                        _u(rng, 0.25, 0.4) * 2 * r, cross, shape, rng)
    return Design(z, rr, wall, base, [handle], {"handle": shape, "section": section})


def cup(rng: np.random.Generator) -> Design:
    r = 0.03 * _u(rng, 0.85, 1.15)
    top = r * _u(rng, 1.2, 1.45)
    h = 2 * top * _u(rng, 0.6, 0.85)
    z, rr, wall, base = _body(rng, r, top, h)
    section, cross = _section(rng, (0.0035, 0.0045), (0.0025, 0.006))
    span, centre = _u(rng, 0.4, 0.55) * h, _u(rng, 0.5, 0.6) * h
    handle = _side_loop(z, rr, wall, centre - span / 2, centre + span / 2,
                        _u(rng, 0.22, 0.32) * 2 * top, cross, "C", rng)
    return Design(z, rr, wall, base, [handle], {"handle": "C", "section": section})


def pitcher(rng: np.random.Generator) -> Design:
    r = 0.055 * _u(rng, 0.85, 1.2)
    h = 2 * r * _u(rng, 1.3, 2.0)
    z, rr, wall, base = _body(rng, r, r * _u(rng, 0.85, 1.0), h, bulge=_u(rng, 0.05, 0.15))
    shape = "D" if rng.random() < 0.7 else "C"
    section, cross = _section(rng, (0.006, 0.008), (0.004, 0.010))
    span, centre = _u(rng, 0.55, 0.75) * h, _u(rng, 0.5, 0.6) * h
    hi = min(centre + span / 2, h - 2 * cross[0])
    handle = _side_loop(z, rr, wall, hi - span, hi, _u(rng, 0.25, 0.35) * 2 * r, cross, shape,
                        rng)
    return Design(z, rr, wall, base, [handle], {"handle": shape, "section": section})


def bucket(rng: np.random.Generator) -> Design:
    r = 0.12 * _u(rng, 0.85, 1.15)
    top = r * _u(rng, 1.1, 1.25)
    h = 2 * top * _u(rng, 0.8, 1.1)
    z, rr, wall, base = _body(rng, r, top, h)
    section, cross = _section(rng, (0.003, 0.005), (0.003, 0.008))
    z0 = h * (1.0 - _u(rng, 0.05, 0.12))
    x0, side = np.interp(z0, z, rr) - wall / 2, top + 2.5 * cross[1] + 0.005
    lift = h + _u(rng, 0.35, 0.6) * 2 * top
    corners = np.array([[-x0, 0, z0], [-side, 0, z0], [-side, 0, lift], [side, 0, lift],
                        [side, 0, z0], [x0, 0, z0]])
    low, arch = 2.0 * MIN_BEND * cross[0], _u(rng, 0.5, 0.9) * side
    path = fillet_path(corners, [low, arch, arch, low])
    return Design(z, rr, wall, base, [Handle(path, cross, (0.0, 1.0, 0.0))],
                  {"handle": "arch", "section": section})


def pot(rng: np.random.Generator) -> Design:
    r = 0.1 * _u(rng, 0.85, 1.15)
    h = 2 * r * _u(rng, 0.6, 0.85)
    z, rr, wall, base = _body(rng, r, r, h)
    section, cross = _section(rng, (0.005, 0.007), (0.004, 0.009))
    level = h * _u(rng, 0.75, 0.88) - cross[1]
    half = np.arcsin(_u(rng, 0.25, 0.4))
    reach = _u(rng, 0.12, 0.2) * 2 * r
    handles = []
    for azimuth in (0.0, np.pi):
        a, b = azimuth - half, azimuth + half
        ua, ub = (np.array([np.cos(t), np.sin(t), 0.0]) for t in (a, b))
        lift = np.array([0.0, 0.0, level])
        corners = np.stack([(r - wall / 2) * ua, (r + reach) * ua, (r + reach) * ub,
                            (r - wall / 2) * ub]) + lift
        bend = max(_u(rng, 0.3, 0.5) * reach, MIN_BEND * cross[0])
        handles.append(Handle(fillet_path(corners, bend), cross, (0.0, 0.0, 1.0)))
    return Design(z, rr, wall, base, handles, {"handle": "lugs", "section": section})


def saucepan(rng: np.random.Generator) -> Design:
    r = 0.08 * _u(rng, 0.85, 1.15)
    h = 2 * r * _u(rng, 0.6, 0.75)
    z, rr, wall, base = _body(rng, r, r * _u(rng, 1.0, 1.1), h)
    section, cross = _section(rng, (0.007, 0.009), (0.005, 0.011), p_flat=0.7)
    at = h * _u(rng, 0.65, 0.85) - cross[0]
    length, tilt = _u(rng, 1.0, 1.4) * 2 * r, np.radians(_u(rng, 0.0, 25.0))
    x = np.interp(at, z, rr)
    stub = x + 3.0 * cross[0]
    corners = np.array([[x - wall / 2, 0, at], [stub, 0, at],
                        [stub + length * np.cos(tilt), 0, at + length * np.sin(tilt)]])
    path = fillet_path(corners, 4.0 * cross[0])
    return Design(z, rr, wall, base, [Handle(path, cross, (0.0, 1.0, 0.0))],
                  {"handle": "bar", "section": section})


Kind = Callable[[np.random.Generator], Design]
KIND_FUNCTIONS: dict[str, Kind] = {
    "mug": mug, "cup": cup, "pitcher": pitcher, "bucket": bucket, "pot": pot,
    "saucepan": saucepan,
}
KINDS = tuple(KIND_FUNCTIONS)
