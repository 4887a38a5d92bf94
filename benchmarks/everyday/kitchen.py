"""Kitchenware: vessels with a loop, a lug or a long handle, and utensils (metres, z up).

Each function returns the object's :class:`~benchmarks.everyday.shapes.Solid` list at a
:class:`~benchmarks.everyday.shapes.Detail` (default the full one); the ones marked ``handle``
are the part a person grasps, the ``cut`` ones the hollow of a vessel. The first five and the
cleaver are the session-7 probe's designs (exp/s7/everyday.py); the handles of its cups are
D-shaped lugs here, not full rings whose inner half stood in the cup.
"""

from __future__ import annotations

import numpy as np

from benchmarks.everyday.shapes import (
    FULL,
    Detail,
    Solid,
    arch,
    box,
    cylinder,
    ellipsoid,
    lug,
    revolved,
    sphere,
    sphere_slice,
)

__all__ = ["kettle", "basket", "stein", "pot_lid", "mug", "cleaver", "frying_pan", "saucepan",
           "wok", "colander", "teapot", "watering_can", "jug", "wine_glass", "rolling_pin",
           "ladle"]


def kettle(d: Detail = FULL) -> list[Solid]:
    return [Solid("body", ellipsoid((0, 0, 0.081), (0.09, 0.09, 0.081), detail=d)),
            Solid("spout", cylinder((0.057, 0, 0.075), (0.143, 0, 0.125), 0.012, detail=d)),
            Solid("arched grip", arch((0, 0, 0.14), 0.06, 0.01, detail=d), handle=True)]


def basket(d: Detail = FULL) -> list[Solid]:
    return [Solid("body", cylinder((0, 0, 0), (0, 0, 0.12), 0.12, 48, d)),
            Solid("hollow", cylinder((0, 0, 0.01), (0, 0, 0.13), 0.11, 48, d), cut=True),
            Solid("bail", arch((0, 0, 0.115), 0.115, 0.006, detail=d), handle=True)]


def stein(d: Detail = FULL) -> list[Solid]:
    return [Solid("body", cylinder((0, 0, 0), (0, 0, 0.16), 0.045, 48, d)),
            Solid("hollow", cylinder((0, 0, 0.01), (0, 0, 0.17), 0.04, 48, d), cut=True),
            Solid("D handle", lug((0.042, 0, 0.08), 0.05, 0.01, reach=0.04, upright=True,
                                  detail=d), handle=True)]


def mug(d: Detail = FULL) -> list[Solid]:
    return [Solid("body", cylinder((0, 0, 0), (0, 0, 0.11), 0.045, 48, d)),
            Solid("hollow", cylinder((0, 0, 0.01), (0, 0, 0.12), 0.038, 48, d), cut=True),
            Solid("D handle", lug((0.041, 0, 0.055), 0.032, 0.008, reach=0.035, upright=True,
                                  detail=d), handle=True)]


def pot_lid(d: Detail = FULL) -> list[Solid]:
    return [Solid("disc", cylinder((0, 0, 0), (0, 0, 0.012), 0.12, 64, d)),
            Solid("knob stem", cylinder((0, 0, 0.01), (0, 0, 0.04), 0.015, detail=d),
                  handle=True),
            Solid("knob top", cylinder((0, 0, 0.037), (0, 0, 0.049), 0.022, detail=d),
                  handle=True)]


def cleaver(d: Detail = FULL) -> list[Solid]:
    return [Solid("blade", box((0.18, 0.004, 0.09), (0.09, 0, 0))),
            Solid("grip", cylinder((-0.12, 0, 0.02), (0.0, 0, 0.02), 0.013, detail=d),
                  handle=True)]


def frying_pan(d: Detail = FULL) -> list[Solid]:
    return [Solid("pan", revolved([(0, 0), (0.10, 0), (0.13, 0.045), (0, 0.045)], sections=48,
                                  detail=d)),
            Solid("hollow", revolved([(0, 0.005), (0.096, 0.005), (0.13, 0.055), (0, 0.055)],
                                     sections=48, detail=d), cut=True),
            Solid("long handle", cylinder((0.11, 0, 0.03), (0.33, 0, 0.055), 0.011, detail=d),
                  handle=True)]


def saucepan(d: Detail = FULL) -> list[Solid]:
    return [Solid("pot", cylinder((0, 0, 0), (0, 0, 0.10), 0.09, 48, d)),
            Solid("hollow", cylinder((0, 0, 0.005), (0, 0, 0.11), 0.085, 48, d), cut=True),
            Solid("long handle", cylinder((0.08, 0, 0.085), (0.27, 0, 0.095), 0.011, detail=d),
                  handle=True)]


def wok(d: Detail = FULL) -> list[Solid]:
    return [Solid("bowl", revolved(sphere_slice(0.2, 0.2, 0.0, 0.1, detail=d), sections=48,
                                   detail=d)),
            Solid("hollow", revolved(sphere_slice(0.195, 0.2, 0.005, 0.12, detail=d),
                                     sections=48, detail=d), cut=True),
            Solid("long handle", cylinder((0.14, 0, 0.075), (0.40, 0, 0.13), 0.014, detail=d),
                  handle=True),
            Solid("helper lug", lug((-0.158, 0, 0.085), 0.025, 0.007, reach=0.03, yaw=np.pi,
                                    detail=d), handle=True)]


def colander(d: Detail = FULL) -> list[Solid]:
    return [Solid("bowl", revolved([(0, 0.02), (0.07, 0.02), (0.12, 0.11), (0, 0.11)],
                                   sections=48, detail=d)),
            Solid("foot", cylinder((0, 0, 0), (0, 0, 0.025), 0.06, 48, d)),
            Solid("hollow", revolved([(0, 0.025), (0.066, 0.025), (0.12, 0.125), (0, 0.125)],
                                     sections=48, detail=d), cut=True),
            Solid("lug +x", lug((0.112, 0, 0.10), 0.02, 0.006, reach=0.03, detail=d),
                  handle=True),
            Solid("lug -x", lug((-0.112, 0, 0.10), 0.02, 0.006, reach=0.03, yaw=np.pi, detail=d),
                  handle=True)]


def teapot(d: Detail = FULL) -> list[Solid]:
    return [Solid("body", ellipsoid((0, 0, 0.065), (0.08, 0.08, 0.065), detail=d)),
            Solid("spout", cylinder((0.06, 0, 0.05), (0.14, 0, 0.11), 0.01, detail=d)),
            Solid("lid knob", sphere((0, 0, 0.133), 0.012, subdivisions=2, detail=d)),
            Solid("D handle", lug((-0.07, 0, 0.07), 0.04, 0.008, reach=0.045, yaw=np.pi,
                                  upright=True, detail=d), handle=True)]


def watering_can(d: Detail = FULL) -> list[Solid]:
    return [Solid("tank", cylinder((0, 0, 0), (0, 0, 0.2), 0.09, 48, d)),
            Solid("spout", cylinder((0.05, 0, 0.04), (0.30, 0, 0.25), 0.008, detail=d)),
            Solid("rose", cylinder((0.29, 0, 0.24), (0.32, 0, 0.265), 0.02, detail=d)),
            Solid("top handle", arch((-0.02, 0, 0.19), 0.07, 0.01, height=0.08, detail=d),
                  handle=True)]


def jug(d: Detail = FULL) -> list[Solid]:
    return [Solid("body", cylinder((0, 0, 0), (0, 0, 0.2), 0.06, 48, d)),
            Solid("hollow", cylinder((0, 0, 0.005), (0, 0, 0.21), 0.055, 48, d), cut=True),
            Solid("D handle", lug((0.057, 0, 0.12), 0.05, 0.01, reach=0.045, upright=True,
                                  detail=d), handle=True)]


def wine_glass(d: Detail = FULL) -> list[Solid]:
    return [Solid("foot", cylinder((0, 0, 0), (0, 0, 0.004), 0.035, detail=d)),
            Solid("stem", cylinder((0, 0, 0.002), (0, 0, 0.09), 0.004, detail=d), handle=True),
            Solid("bowl", ellipsoid((0, 0, 0.13), (0.04, 0.04, 0.05), detail=d)),
            Solid("hollow", ellipsoid((0, 0, 0.13), (0.037, 0.037, 0.047), detail=d), cut=True),
            Solid("opening", cylinder((0, 0, 0.165), (0, 0, 0.2), 0.05, detail=d), cut=True)]


def rolling_pin(d: Detail = FULL) -> list[Solid]:
    z = 0.03
    return [Solid("roller", cylinder((-0.125, 0, z), (0.125, 0, z), 0.03, detail=d)),
            Solid("handle +x", cylinder((0.12, 0, z), (0.22, 0, z), 0.013, detail=d),
                  handle=True),
            Solid("handle -x", cylinder((-0.22, 0, z), (-0.12, 0, z), 0.013, detail=d),
                  handle=True)]


def ladle(d: Detail = FULL) -> list[Solid]:
    c = (0, 0, 0.045)
    return [Solid("bowl", sphere(c, 0.045, detail=d)),
            Solid("hollow", sphere(c, 0.041, detail=d), cut=True),
            Solid("opening", cylinder((0, 0, 0.045), (0, 0, 0.1), 0.046, detail=d), cut=True),
            Solid("long handle", cylinder((0.04, 0, 0.035), (0.28, 0, 0.22), 0.006, detail=d),
                  handle=True)]
