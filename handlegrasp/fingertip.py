"""The fingertip rule: how thick the fingertips that grasp an object are (pure numpy).

One home for the numbers the harness builds its fingertip spheres from, the benchmark plans for
and :func:`handlegrasp.plan_grasp` assumes by default, so a plan leaves room for the fingertip
that will execute it:

- the nominal radius is :data:`RADIUS_FRACTION` (8 %) of the object's largest bounding-box
  extent, clipped to :data:`RADIUS_RANGE` (4 to 12 mm), unless a fixed radius is given;
- where that finger cannot start clear of the object, a thinner one is tried
  (:func:`fallback_tries`): :data:`THINNER_STEPS` radii spaced geometrically from the nominal
  down to the range's lower end (4 mm), first at the normal standoff, then all of them again at
  a tight standoff (twice the allowed penetration, at least :data:`MIN_TIGHT_STANDOFF` = 1 mm,
  at most the normal standoff).

The rule is stated in metres. :func:`fingertip_radius` takes the extent in the mesh's own units
with ``scale`` (metres per mesh unit) and answers in the same units as the extent.

The harness's settings (``envs.TrialConfig``) carry the rule's numbers; :class:`HandSettings`
names the attributes read from them, so the radius the trial builds (:func:`hand_radius`), the
radius the bench plans for, and the (radius, standoff) starts the scene and the reach check try
(:func:`start_tries`) are one computation, not copies that agree.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from handlegrasp.errors import InputError

__all__ = ["RADIUS_FRACTION", "RADIUS_RANGE", "THINNER_STEPS", "MIN_TIGHT_STANDOFF",
           "fingertip_radius", "thinner_radii", "tight_standoff", "fallback_tries",
           "HandSettings", "hand_radius", "start_tries", "hand_area_scale", "METRES_HINT_EXTENT"]

#: Largest extent (mesh units) above which the default fingertip rule, stated in metres, is
#: probably applied to a mesh in other units (millimetres, inches).
METRES_HINT_EXTENT = 3.0
RADIUS_FRACTION = 0.08  # nominal radius / the object's largest extent
RADIUS_RANGE = (0.004, 0.012)  # m: the nominal radius is clipped to this
THINNER_STEPS = 4  # radii from the nominal down to RADIUS_RANGE[0], geometric, nominal included
MIN_TIGHT_STANDOFF = 0.001  # m: the closest start the fallback tries


def _positive(value: float, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def fingertip_radius(
    extent: float,
    *,
    scale: float = 1.0,
    fraction: float = RADIUS_FRACTION,
    radius_range: tuple[float, float] = RADIUS_RANGE,
    fixed: float | None = None,
) -> float:
    """Nominal fingertip radius for an object whose largest extent is ``extent``.

    Parameters
    ----------
    extent : float
        The object's largest bounding-box extent, in mesh units (> 0).
    scale : float
        Metres per mesh unit (1.0: the mesh is in metres).
    fraction, radius_range
        The rule: ``clip(fraction * extent_m, *radius_range)`` metres.
    fixed : float or None
        A radius in metres that overrides the rule (the harness's
        ``TrialConfig.fingertip_radius``).

    Returns
    -------
    float
        The radius in mesh units (metres when ``scale`` is 1).
    """
    s = _positive(scale, "scale")
    if fixed:
        return float(fixed) / s
    e = _positive(extent, "extent")
    lo, hi = radius_range
    return float(np.clip(fraction * (e * s), lo, hi)) / s


def hand_area_scale(extent: float, radius: float, fraction: float = RADIUS_FRACTION) -> float:
    """How much the part-area thresholds shrink for a hand of fingertip ``radius`` on an object
    of largest extent ``extent`` (both in mesh units): ``min(1, (radius / (fraction *
    extent))^2)``.

    Segmentation merges away parts under a share of the surface area, and the handle choice
    ignores them, since on a hand-sized object a part that small is a bump or noise. The rule's
    fingertip grows with the object only up to :data:`RADIUS_RANGE`'s top (objects over 15 cm),
    while a hand's grip does not grow at all: a suitcase's handle is under 1% of its surface yet
    as big as a mug's. The thresholds follow the fingertip's area share instead: 1 while the
    radius is ``fraction`` of the extent, ``(radius / (fraction * extent))^2`` beyond (1/16 on a
    60 cm case with 12 mm fingertips).
    """
    e = _positive(extent, "extent")
    r = _positive(radius, "radius")
    return float(min(1.0, (r / (fraction * e)) ** 2))


def thinner_radii(radius: float, smallest: float = RADIUS_RANGE[0],
                  steps: int = THINNER_STEPS) -> np.ndarray:
    """(steps,) radii from ``radius`` down to ``min(radius, smallest)``, geometrically spaced
    (the first is ``radius`` itself)."""
    return np.geomspace(radius, min(radius, smallest), steps)


def tight_standoff(standoff: float, penetration_tolerance: float) -> float:
    """The closer start of the fallback: twice the allowed initial penetration, at least
    :data:`MIN_TIGHT_STANDOFF`, never more than ``standoff`` (metres)."""
    return min(standoff, max(MIN_TIGHT_STANDOFF, 2 * penetration_tolerance))


def fallback_tries(radius: float, standoff: float, penetration_tolerance: float,
                   smallest: float = RADIUS_RANGE[0]) -> list[tuple[float, float]]:
    """The thinner-finger fallback: (radius, standoff) pairs tried, in order, after the nominal
    ``(radius, standoff)`` failed to start clear.

    The thinner radii of :func:`thinner_radii` at ``standoff``, then every radius of it (the
    nominal first) at :func:`tight_standoff`: ``2 * (THINNER_STEPS) - 1`` pairs.
    """
    radii = thinner_radii(radius, smallest)
    tight = tight_standoff(standoff, penetration_tolerance)
    return [(r, standoff) for r in radii[1:]] + [(r, tight) for r in radii]


class HandSettings(Protocol):
    """The fingertip settings of a hand (``envs.TrialConfig`` has them all).

    Attributes
    ----------
    fingertip_radius : float or None
        A fixed radius in metres, or None for the rule.
    radius_fraction : float
    radius_range : (2,) float
        The rule (metres).
    adapt_radius : bool
        Whether a finger that cannot start clear is made thinner (:func:`fallback_tries`).
    standoff, penetration_tolerance : float
        The start's gap and the initial penetration allowed (metres).
    """

    fingertip_radius: float | None
    radius_fraction: float
    radius_range: tuple[float, float]
    adapt_radius: bool
    standoff: float
    penetration_tolerance: float


def hand_radius(extent: float, settings: HandSettings, scale: float = 1.0) -> float:
    """:func:`fingertip_radius` with a hand's settings: ``extent`` and the answer in mesh
    units, ``scale`` metres per mesh unit."""
    return fingertip_radius(extent, scale=scale, fraction=settings.radius_fraction,
                            radius_range=settings.radius_range, fixed=settings.fingertip_radius)


def start_tries(radius: float, settings: HandSettings) -> list[tuple[float, float]]:
    """Every (radius, standoff) start a hand tries, in order (metres): the nominal
    ``(radius, settings.standoff)`` first, then, when ``settings.adapt_radius``, the
    thinner-finger fallback of :func:`fallback_tries` down to ``settings.radius_range[0]``."""
    tries = [(radius, settings.standoff)]
    if settings.adapt_radius:
        tries += fallback_tries(radius, settings.standoff, settings.penetration_tolerance,
                                settings.radius_range[0])
    return tries
