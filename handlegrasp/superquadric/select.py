"""Choosing among fitted candidates by a two-way distance, not by the fit's one-way cost alone.

The least-squares cost only asks that every point lie near the surface, not that the surface
lie near the points. An open C- or U-shaped tube (a mug handle cut from the cup) lies on the
surface of a blob tapered to a dome as well as on a bent tube: the blob's one-way cost can be
the lower one (the tube's circular bend fits a flattened U only approximately) while most of
its surface is far from every point. So the few candidates that survive the multi-start are
compared by a cheap two-way Chamfer distance:

* points to surface: each point's distance to the tangent plane of its nearest surface cell;
* surface to points: the area-weighted mean distance of the surface cells to their nearest
  point.

The surface is a coarse grid of each candidate, evaluated in batch (no arc-length tables: the
profiles are walked along their two branches of slope <= 1, so cells are within a factor
sqrt(2) of equal length even for square profiles).
"""

from __future__ import annotations

import numpy as np

from handlegrasp.tolerances import DIVISION_FLOOR

__all__ = ["GRID", "surface_cells", "two_way"]

GRID = (12, 24)  # (pole-to-pole, around) cells: a thin tube's section is a 24-gon (sagitta <1%)
# Distances are capped at this, in units of the points' RMS radius (the fit's normalisation),
# so that outliers, each as far as the part's size, do not decide the choice; a blob's dome
# over a U lies 0.3-1 RMS radii from the points, so the cap keeps most of that difference.
CAP = 0.25


def _branch_walk(sigma: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First-quadrant unit superellipse points for sigma in [0, 2m], m = 2**(-e/2).

    (1, 0) at 0, the diagonal at m, (0, 1) at 2m; each branch parameterised by its smaller
    coordinate, so the walk's speed is between 1 and sqrt(2). ``e`` broadcasts with sigma.
    """
    m = 2.0 ** (-e / 2.0)
    low = sigma <= m
    t = np.where(low, sigma, 2.0 * m - sigma)
    other = np.clip(1.0 - np.clip(t, 0.0, 1.0) ** (2.0 / e), 0.0, 1.0) ** (e / 2.0)
    return np.where(low, other, t), np.where(low, t, other)


def _profile(n: int, e: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """(S, n + 1) signed cos/sin profile values at the grid lines, for exponents e (S,).

    Open (eta): from the south pole (0, -1) through (1, 0) to the north pole (0, 1).
    Closed (omega): a full turn from (1, 0), counter-clockwise.
    """
    m2 = 2.0 * 2.0 ** (-e[:, None] / 2.0)
    quarters = 4 if closed else 2
    f = np.linspace(0.0, quarters, n + 1)  # quarter index + fraction
    quad = np.minimum(np.floor(f).astype(int), quarters - 1)
    local = f - quad
    if not closed:  # quarter 0 from the south pole up to the equator, quarter 1 on to the north
        c, s = _branch_walk(np.where(quad == 0, 1.0 - local, local) * m2, e[:, None])
        return c, np.where(quad == 0, -s, s)
    rev = (quad % 2) == 1  # quarters II and IV run from the y axis back to the x axis
    c, s = _branch_walk(np.where(rev, 1.0 - local, local) * m2, e[:, None])
    sx = np.where((quad == 1) | (quad == 2), -1.0, 1.0)
    sy = np.where(quad >= 2, -1.0, 1.0)
    return sx * c, sy * s


def surface_cells(shape: np.ndarray, rot: np.ndarray, trans: np.ndarray,
                  grid: tuple[int, int] = GRID) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cell centres, unit normals and areas of a coarse grid on each candidate's surface.

    Parameters
    ----------
    shape : (S, 9) float -- a1, a2, a3, e1, e2, kx, ky, u, v (the fit parameterisation)
    rot : (S, 3, 3) float; trans : (S, 3) float
    grid : (pole-to-pole, around) cell counts

    Returns
    -------
    centres : (S, m, 3) float, m = grid[0] * grid[1]
    normals : (S, m, 3) float, unit (sign arbitrary: only used for point-to-plane distances)
    areas : (S, m) float
    """
    n_e, n_w = grid
    a1, a2, a3, e1, e2, kx, ky, u, v = (shape[:, i, None, None] for i in range(9))
    c1, s1 = _profile(n_e, shape[:, 3], closed=False)
    c2, s2 = _profile(n_w, shape[:, 4], closed=True)
    z = a3 * s1[:, :, None] * np.ones_like(c2)[:, None, :]  # (S, n_e + 1, n_w + 1)
    x = a1 * c1[:, :, None] * c2[:, None, :] * (kx * z / a3 + 1.0)  # tapered (deform.taper)
    y = a2 * c1[:, :, None] * s2[:, None, :] * (ky * z / a3 + 1.0)
    t = np.hypot(u, v) * z  # bent (deform.bend, through the bending vector)
    arm = 1.0 - u * x - v * y
    lift = arm * z * z * 0.5 * np.sinc(t / (2.0 * np.pi)) ** 2
    local = np.stack([x + u * lift, y + v * lift, arm * z * np.sinc(t / np.pi)], axis=-1)
    g = np.einsum("sij,sabj->sabi", rot, local) + trans[:, None, None, :]
    d1 = g[:, 1:, 1:] - g[:, :-1, :-1]
    d2 = g[:, 1:, :-1] - g[:, :-1, 1:]
    cross = np.cross(d1, d2).reshape(len(shape), -1, 3)
    area2 = np.linalg.norm(cross, axis=-1)
    centres = 0.25 * (g[:, 1:, 1:] + g[:, :-1, :-1] + g[:, 1:, :-1] + g[:, :-1, 1:])
    normals = cross / np.maximum(area2, DIVISION_FLOOR)[..., None]
    return centres.reshape(len(shape), -1, 3), normals, 0.5 * area2


def two_way(shape: np.ndarray, rot: np.ndarray, trans: np.ndarray, points: np.ndarray,
            grid: tuple[int, int] = GRID, cap: float = CAP) -> np.ndarray:
    """Two-way Chamfer distance between the points and each candidate's surface.

    Parameters
    ----------
    shape : (S, 9) float; rot : (S, 3, 3) float; trans : (S, 3) float
    points : (n, 3) float
        Normalised as the fit normalises them (centred, unit RMS radius): ``cap`` is in
        those units.
    grid : (pole-to-pole, around) cells of each candidate's surface
    cap : every distance is capped at this (outliers)

    Returns
    -------
    (S,) float
        ``mean point-to-plane distance of the points + area-weighted mean distance of the
        surface to the points``, each distance capped at ``cap``, in the points' units; inf
        where a candidate is not finite.
    """
    from scipy.spatial import cKDTree

    with np.errstate(all="ignore"):
        centres, normals, areas = surface_cells(shape, rot, trans, grid)
    tree = cKDTree(points)
    out = np.full(len(shape), np.inf)
    for i in range(len(shape)):
        total = areas[i].sum()
        if not (np.all(np.isfinite(centres[i])) and np.isfinite(total) and total > 0):
            continue
        _, near = cKDTree(centres[i]).query(points)
        to_surface = np.abs(np.einsum("ij,ij->i", points - centres[i, near], normals[i, near]))
        to_points, _ = tree.query(centres[i])
        out[i] = (float(np.minimum(to_surface, cap).mean())
                  + float(np.sum(areas[i] * np.minimum(to_points, cap)) / total))
    return out
