"""A strongly bent start for the fit: a tube along a circular arc (mug handles).

A mug handle bends by up to ~200 degrees, beyond what a parabola through the mid-line can
seed (:func:`handlegrasp.superquadric.fit._starts`). The points are projected on a plane of
two principal axes (``FitConfig.arc_planes``: by default all three) and the tube's centreline
is found there:

1. a circle through all the points (Kasa's algebraic fit) gives the centre of the bend;
2. the points are binned by their angle about it and each bin's centroid is a point of the
   centreline (a tube's wall surrounds its axis), and a second circle is fitted to these
   centroids: the points of a flattened U lie off any circle, and a fit to all of them puts
   the circle between the inner and outer walls unevenly;
3. the tube's semi-axes are the spread of the points about their bin's centroid, in the plane
   (radially) and across it, not about the circle: a U's flat bottom is not on the circle, and
   a start as fat as that deviation grows into a blob.
"""

from __future__ import annotations

import numpy as np

from handlegrasp.superquadric.model import MAX_BEND_ANGLE
from handlegrasp.tolerances import DIVISION_FLOOR

__all__ = ["arc_start", "ARC_BINS", "MIN_BIN_POINTS"]

ARC_BINS = 16  # angular bins along the arc: ~12 degrees each for a 200-degree handle
MIN_BIN_POINTS = 3  # a bin's centroid is a centreline point only with at least this many
_SPAN_PERCENTILE = 99.0  # angular half-span of the points about the arc's middle (outliers out)
_SECTION_RMS = np.sqrt(2.0)  # semi-axis / RMS offset of points spread evenly around an ellipse


def _circle(u: np.ndarray, v: np.ndarray) -> tuple[float, float, float] | None:
    """Kasa's algebraic circle fit to (m,) plane points: centre (cx, cy) and radius, or None."""
    design = np.stack([2.0 * u, 2.0 * v, np.ones_like(u)], axis=1)
    (cx, cy, c), *_ = np.linalg.lstsq(design, u * u + v * v, rcond=None)
    r2 = c + cx * cx + cy * cy
    if not np.isfinite(r2) or r2 <= 0.0:
        return None
    return float(cx), float(cy), float(np.sqrt(r2))


def _angles(u: np.ndarray, v: np.ndarray, cx: float, cy: float) -> tuple[np.ndarray, float]:
    """Angles (m,) of the points about (cx, cy) relative to their mean direction, and it."""
    rel = np.stack([u - cx, v - cy], axis=1)
    unit = rel / np.maximum(np.linalg.norm(rel, axis=1), DIVISION_FLOOR)[:, None]
    mean_dir = unit.mean(axis=0)
    mid = float(np.arctan2(mean_dir[1], mean_dir[0]))
    return np.angle(np.exp(1j * (np.arctan2(rel[:, 1], rel[:, 0]) - mid))), mid


def arc_start(p: np.ndarray, axes: np.ndarray, plane: tuple[int, int, int] = (0, 1, 2),
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """A bent-tube start along the circular arc of the points' centreline.

    Local z is the tangent at the middle of the arc, local x points to the circle's centre (so
    the bend is ``k = 1/R`` at ``alpha = 0``), a3 is half the arc length, a1 and a2 the tube's
    semi-axes in and across the plane of the arc.

    Parameters
    ----------
    p : (n, 3) float
        Centred points.
    axes : (3, 3) float
        Principal axes (columns, largest variance first).
    plane : the two axes (columns of ``axes``) spanning the arc's plane, then the one across
        it: a handle bends in the plane of its two largest axes, a wall cut from a cup in the
        plane of its chord and its thickness

    Returns
    -------
    (rot (3, 3), position (3,), shape (9,) = a1, a2, a3, e1, e2, kx, ky, u, v) or None when
    the points do not lie on an arc: no finite circle, or they surround its centre further
    than a superquadric bends (``MAX_BEND_ANGLE`` either side: a closed section, a blob).
    """
    e0, e1, n = axes[:, plane[0]], axes[:, plane[1]], axes[:, plane[2]]
    u, v, w = p @ e0, p @ e1, p @ n
    first = _circle(u, v)
    if first is None:
        return None
    ang, _ = _angles(u, v, first[0], first[1])
    edges = np.linspace(ang.min(), ang.max(), ARC_BINS + 1)
    which = np.clip(np.searchsorted(edges, ang, side="right") - 1, 0, ARC_BINS - 1)
    counts = np.bincount(which, minlength=ARC_BINS)
    full = counts >= MIN_BIN_POINTS
    cu = np.bincount(which, u, ARC_BINS)[full] / counts[full]
    cv = np.bincount(which, v, ARC_BINS)[full] / counts[full]
    cw = np.bincount(which, w, ARC_BINS)[full] / counts[full]
    circle = _circle(cu, cv) if full.sum() >= 3 else None
    cx, cy, radius = circle if circle is not None else first
    ang, mid = _angles(u, v, cx, cy)
    half = float(np.percentile(np.abs(ang), _SPAN_PERCENTILE))
    if half > MAX_BEND_ANGLE:  # the points surround the centre: a closed section, no bend
        return None
    # offsets from the point's own bin centroid: radially in the plane and across it
    slot = np.cumsum(full) - 1  # bin -> index among the full bins
    ok = full[which]
    own = slot[which[ok]]
    radial = np.hypot(u[ok] - cx, v[ok] - cy) - np.hypot(cu[own] - cx, cv[own] - cy)
    across = w[ok] - cw[own]
    a1 = _SECTION_RMS * float(np.sqrt(np.mean(radial**2))) if ok.any() else 0.1 * radius
    a2 = _SECTION_RMS * float(np.sqrt(np.mean(across**2))) if ok.any() else 0.1 * radius
    radial_dir = np.array([np.cos(mid), np.sin(mid)])
    x_axis = -(radial_dir[0] * e0 + radial_dir[1] * e1)  # towards the centre of the circle
    z_axis = -radial_dir[1] * e0 + radial_dir[0] * e1  # the tangent at the middle of the arc
    rot = np.stack([x_axis, np.cross(z_axis, x_axis), z_axis], axis=1)
    w0 = float(np.mean(cw)) if cw.size else float(w.mean())
    position = (cx + radius * radial_dir[0]) * e0 + (cy + radius * radial_dir[1]) * e1 + w0 * n
    shape = np.array([a1, a2, radius * max(half, 1e-3), 1.0, 1.0, 0.0, 0.0, 1.0 / radius, 0.0])
    return rot, position, shape
