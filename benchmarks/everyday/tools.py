"""Tools, luggage, sports and household things (metres, z up, as each stands or lies).

Each function returns the object's :class:`~benchmarks.everyday.shapes.Solid` list at a
:class:`~benchmarks.everyday.shapes.Detail` (default the full one); the ones marked ``handle``
are the part a person grasps, the ``cut`` ones a hollow. The first ten are the session-7
probe's designs (exp/s7/everyday.py), with two mended: the umbrella's shaft reaches its
canopy, and the scissors' loops are joined to the blades by shanks (the probe's pieces did not
touch).
"""

from __future__ import annotations

from benchmarks.everyday.shapes import (
    FULL,
    Detail,
    Solid,
    arch,
    box,
    capsule,
    cylinder,
    ellipsoid,
    revolved,
    ring,
    sphere,
    sphere_slice,
)

__all__ = ["suitcase", "iron", "racket", "umbrella", "scissors", "flashlight", "toolbox",
           "cooler", "hairdryer", "drill", "spray_bottle", "plunger", "golf_club",
           "baseball_bat", "dumbbell", "kettlebell", "handbag", "door_lever", "screwdriver",
           "paint_roller", "magnifying_glass", "hand_bell", "hand_saw"]


def suitcase(d: Detail = FULL) -> list[Solid]:
    return [Solid("case", box((0.45, 0.15, 0.6), (0, 0, 0.3))),
            Solid("carry handle", arch((0, 0, 0.59), 0.06, 0.012, detail=d), handle=True)]


def iron(d: Detail = FULL) -> list[Solid]:
    return [Solid("soleplate", box((0.25, 0.11, 0.05), (0, 0, 0.025))),
            Solid("grip", cylinder((-0.08, 0, 0.11), (0.08, 0, 0.11), 0.014, detail=d),
                  handle=True),
            Solid("front post", cylinder((0.07, 0, 0.04), (0.07, 0, 0.11), 0.012, detail=d),
                  handle=True),
            Solid("rear post", cylinder((-0.07, 0, 0.04), (-0.07, 0, 0.11), 0.012, detail=d),
                  handle=True)]


def racket(d: Detail = FULL) -> list[Solid]:
    return [Solid("head", ring((0, 0, 0.43), 0.13, 0.01, scale=(0.8, 1, 1), detail=d)),
            Solid("throat", cylinder((0, 0, 0.15), (0, 0, 0.35), 0.012, detail=d)),
            Solid("grip", cylinder((0, 0, 0), (0, 0, 0.2), 0.017, detail=d), handle=True)]


def umbrella(d: Detail = FULL) -> list[Solid]:
    return [Solid("canopy", revolved(sphere_slice(0.45, 0.55, 0.85, 1.0, detail=d), sections=48,
                                     detail=d)),
            Solid("shaft", cylinder((0, 0, 0.07), (0, 0, 0.9), 0.008, detail=d), handle=True),
            Solid("grip", cylinder((0, 0, 0), (0, 0, 0.14), 0.018, detail=d), handle=True)]


def scissors(d: Detail = FULL) -> list[Solid]:
    solids = []
    for side, y, z in (("A", 1, 0.0), ("B", -1, 0.0025)):
        solids += [
            Solid(f"blade {side}", box((0.12, 0.012, 0.003), (0.065, 0.003 * y, z))),
            Solid(f"shank {side}", cylinder((0.01, 0.003 * y, z), (-0.045, 0.02 * y, z), 0.003,
                                            detail=d)),
            Solid(f"finger loop {side}", ring((-0.065, 0.02 * y, z), 0.018, 0.0035,
                                              normal=(0, 0, 1), detail=d), handle=True)]
    return [*solids,
            Solid("pivot", cylinder((0.01, 0, -0.002), (0.01, 0, 0.0045), 0.004, detail=d))]


def flashlight(d: Detail = FULL) -> list[Solid]:
    return [Solid("head", cylinder((0, 0, 0.175), (0, 0, 0.225), 0.03, detail=d)),
            Solid("barrel", cylinder((0, 0, 0), (0, 0, 0.18), 0.018, detail=d), handle=True)]


def toolbox(d: Detail = FULL) -> list[Solid]:
    return [Solid("box", box((0.5, 0.22, 0.25), (0, 0, 0.125))),
            Solid("grip", cylinder((-0.1, 0, 0.32), (0.1, 0, 0.32), 0.014, detail=d),
                  handle=True),
            Solid("post +x", cylinder((0.09, 0, 0.24), (0.09, 0, 0.32), 0.01, detail=d),
                  handle=True),
            Solid("post -x", cylinder((-0.09, 0, 0.24), (-0.09, 0, 0.32), 0.01, detail=d),
                  handle=True)]


def cooler(d: Detail = FULL) -> list[Solid]:
    return [Solid("box", box((0.5, 0.3, 0.32), (0, 0, 0.16))),
            Solid("bail", arch((0, 0, 0.3), 0.24, 0.007, detail=d), handle=True)]


def hairdryer(d: Detail = FULL) -> list[Solid]:
    return [Solid("barrel", cylinder((-0.11, 0, 0.2), (0.11, 0, 0.2), 0.035, detail=d)),
            Solid("pistol grip", cylinder((-0.067, 0, 0.052), (-0.033, 0, 0.188), 0.017,
                                          detail=d), handle=True)]


def drill(d: Detail = FULL) -> list[Solid]:
    return [Solid("motor", cylinder((-0.1, 0, 0.2), (0.1, 0, 0.2), 0.03, detail=d)),
            Solid("chuck", cylinder((0.095, 0, 0.2), (0.145, 0, 0.2), 0.015, detail=d)),
            Solid("battery", box((0.09, 0.07, 0.05), (-0.04, 0, 0.025))),
            Solid("pistol grip", box((0.04, 0.03, 0.13), (-0.04, 0, 0.11)), handle=True)]


def spray_bottle(d: Detail = FULL) -> list[Solid]:
    return [Solid("bottle", box((0.09, 0.05, 0.16), (0, 0, 0.08))),
            Solid("neck", cylinder((0, 0, 0.155), (0, 0, 0.2), 0.014, detail=d), handle=True),
            Solid("trigger", box((0.012, 0.018, 0.045), (0.035, 0, 0.18)), handle=True),
            Solid("head", box((0.07, 0.03, 0.035), (0.01, 0, 0.215))),
            Solid("nozzle", cylinder((0.04, 0, 0.22), (0.06, 0, 0.22), 0.006, detail=d))]


def plunger(d: Detail = FULL) -> list[Solid]:
    return [Solid("cup", ellipsoid((0, 0, 0), (0.07, 0.07, 0.06), detail=d)),
            Solid("cup hollow", ellipsoid((0, 0, 0), (0.064, 0.064, 0.054), detail=d), cut=True),
            Solid("below", box((0.2, 0.2, 0.1), (0, 0, -0.05)), cut=True),
            Solid("stick", cylinder((0, 0, 0.04), (0, 0, 0.5), 0.012, detail=d), handle=True)]


def golf_club(d: Detail = FULL) -> list[Solid]:
    return [Solid("head", box((0.1, 0.04, 0.03), (0.04, 0, 0.015))),
            Solid("hosel", cylinder((0, 0, 0.01), (0, 0, 0.07), 0.008, detail=d)),
            Solid("shaft", cylinder((0, 0, 0.05), (0, 0, 0.76), 0.006, detail=d)),
            Solid("grip", cylinder((0, 0, 0.74), (0, 0, 1.0), 0.012, detail=d), handle=True)]


def baseball_bat(d: Detail = FULL) -> list[Solid]:
    profile = [(0, 0), (0.033, 0), (0.034, 0.02), (0.033, 0.35), (0.02, 0.55), (0, 0.55)]
    return [Solid("barrel", revolved(profile, detail=d)),
            Solid("handle", cylinder((0, 0, 0.5), (0, 0, 0.83), 0.013, detail=d), handle=True),
            Solid("knob", cylinder((0, 0, 0.82), (0, 0, 0.84), 0.022, detail=d), handle=True)]


def dumbbell(d: Detail = FULL) -> list[Solid]:
    z = 0.06
    return [Solid("bar", cylinder((-0.09, 0, z), (0.09, 0, z), 0.014, detail=d), handle=True),
            Solid("plate +x", cylinder((0.07, 0, z), (0.12, 0, z), 0.06, detail=d)),
            Solid("plate -x", cylinder((-0.12, 0, z), (-0.07, 0, z), 0.06, detail=d))]


def kettlebell(d: Detail = FULL) -> list[Solid]:
    return [Solid("bell", sphere((0, 0, 0.09), 0.09, detail=d)),
            Solid("arch", arch((0, 0, 0.14), 0.065, 0.014, height=0.1, detail=d), handle=True)]


def handbag(d: Detail = FULL) -> list[Solid]:
    return [Solid("bag", box((0.3, 0.12, 0.22), (0, 0, 0.11))),
            Solid("strap", arch((0, 0, 0.21), 0.1, 0.006, height=0.15, detail=d), handle=True)]


def door_lever(d: Detail = FULL) -> list[Solid]:
    return [Solid("backplate", box((0.06, 0.012, 0.22), (0, 0, 0))),
            Solid("rose", cylinder((0, 0.004, 0.05), (0, 0.02, 0.05), 0.027, detail=d)),
            Solid("neck", cylinder((0, 0.018, 0.05), (0, 0.06, 0.05), 0.011, detail=d)),
            Solid("lever", cylinder((0, 0.055, 0.05), (0.13, 0.055, 0.05), 0.01, detail=d),
                  handle=True)]


def screwdriver(d: Detail = FULL) -> list[Solid]:
    z = 0.016
    return [Solid("handle", cylinder((0, 0, z), (0.1, 0, z), 0.016, detail=d), handle=True),
            Solid("shaft", cylinder((0.095, 0, z), (0.25, 0, z), 0.0035, detail=d))]


def paint_roller(d: Detail = FULL) -> list[Solid]:
    return [Solid("roller", cylinder((0, -0.1, 0.025), (0, 0.1, 0.025), 0.025, detail=d)),
            Solid("axle", capsule((0, 0.05, 0.025), (0, 0.13, 0.025), 0.003, detail=d)),
            Solid("arm", capsule((0, 0.13, 0.025), (0, 0.13, 0.1), 0.003, detail=d)),
            Solid("crank", capsule((0, 0.13, 0.1), (-0.06, 0.03, 0.12), 0.003, detail=d)),
            Solid("grip", cylinder((-0.055, 0.03, 0.118), (-0.18, 0.03, 0.15), 0.015,
                                   detail=d), handle=True)]


def magnifying_glass(d: Detail = FULL) -> list[Solid]:
    return [Solid("rim", ring((0, 0, 0.006), 0.045, 0.006, normal=(0, 0, 1), detail=d)),
            Solid("lens", cylinder((0, 0, 0.004), (0, 0, 0.008), 0.046, detail=d)),
            Solid("handle", cylinder((0.048, 0, 0.006), (0.16, 0, 0.006), 0.009, detail=d),
                  handle=True)]


def hand_bell(d: Detail = FULL) -> list[Solid]:
    outer = [(0, 0), (0.05, 0), (0.045, 0.01), (0.03, 0.05), (0.025, 0.08), (0, 0.09)]
    inner = [(0, -0.01), (0.046, -0.01), (0.041, 0.01), (0.026, 0.05), (0.021, 0.075), (0, 0.08)]
    return [Solid("bell", revolved(outer, detail=d)),
            Solid("hollow", revolved(inner, detail=d), cut=True),
            Solid("handle", cylinder((0, 0, 0.085), (0, 0, 0.16), 0.011, detail=d), handle=True),
            Solid("knob", sphere((0, 0, 0.165), 0.016, subdivisions=2, detail=d), handle=True)]


def hand_saw(d: Detail = FULL) -> list[Solid]:
    return [Solid("blade", box((0.3, 0.1, 0.003), (0.15, 0, 0.0015))),
            Solid("grip loop", ring((-0.04, 0, 0.0015), 0.04, 0.011, normal=(0, 0, 1),
                                    scale=(1, 1.2, 1), detail=d), handle=True)]
