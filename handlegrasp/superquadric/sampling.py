"""Equal-distance parameterisation of the superquadric surface, and area-uniform sampling.

Parametric sampling in the angles (eta, omega) crowds the edges and poles when e is small:
for e = 0.1 the whole flat top of a box lies within 1e-10 rad of the pole, below float
precision. So the surface is parameterised here by *arc length* of its two superellipse
profiles (Pilu & Fisher's equal-distance sampling, done with a dense table), and every point is
computed exactly on the curve ``|x|**(2/e) + |y|**(2/e) = 1`` from the table's parameter, so
sampled points and mesh vertices lie on the surface to rounding.

Surface of the canonical superellipsoid (paper eq. 2) in terms of the profile values
``(c1, s1) = (cos eta**e1, sin eta**e1)`` and ``(c2, s2) = (cos omega**e2, sin omega**e2)``
(signed powers): ``x = a1*c1*c2``, ``y = a2*c1*s2``, ``z = a3*s1``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from handlegrasp.superquadric.model import Superquadric

__all__ = ["profile_points", "canonical_surface", "sample_surface"]

_TABLE_SIZE = 512  # dense points per half-quadrant of a profile for the arc-length table
_CELLS = (48, 96)  # (eta, omega) cells whose deformed areas weight the sampling


def _branch(t: np.ndarray, e: float) -> np.ndarray:
    """The other coordinate of the unit superellipse: ``(1 - t**(2/e))**(e/2)``, t in [0, 1]."""
    return np.clip(1.0 - np.clip(t, 0.0, 1.0) ** (2.0 / e), 0.0, 1.0) ** (e / 2.0)


def _quadrant(sigma: np.ndarray, e: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact first-quadrant point for the monotone parameter sigma in [0, 2m], m = 2**(-e/2).

    sigma in [0, m] walks from (1, 0) up the branch parameterised by y; sigma in [m, 2m] walks
    on to (0, 1) along the branch parameterised by x. Both branches have |slope| <= 1.
    """
    m = 2.0 ** (-e / 2.0)
    low = sigma <= m
    ty = np.where(low, sigma, 0.0)
    tx = np.where(low, 0.0, 2.0 * m - sigma)
    c = np.where(low, _branch(ty, e), tx)
    s = np.where(low, ty, _branch(tx, e))
    return c, s


def _quadrant_fraction_to_sigma(frac: np.ndarray, e: float, ax: float, ay: float) -> np.ndarray:
    """Map arc-length fractions in [0, 1] of the scaled quadrant to the parameter sigma."""
    m = 2.0 ** (-e / 2.0)
    sig = np.linspace(0.0, 2.0 * m, 2 * _TABLE_SIZE + 1)
    c, s = _quadrant(sig, e)
    seg = np.hypot(np.diff(ax * c), np.diff(ay * s))
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    return np.interp(np.clip(frac, 0.0, 1.0) * arc[-1], arc, sig)


def profile_points(
    fraction: np.ndarray, e: float, ax: float, ay: float, *, closed: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Signed profile values at equal arc-length fractions.

    Parameters
    ----------
    fraction : (m,) float
        For ``closed=False`` (the eta profile) in [-1, 1], from (0, -1) through (1, 0) to
        (0, 1); for ``closed=True`` (the omega profile) in [0, 4), a full turn counter-clockwise
        from (1, 0), one unit per quadrant.
    e : float
        Profile exponent (e1 for eta, e2 for omega).
    ax, ay : float
        Scales of the profile's two axes, used for the arc length.

    Returns
    -------
    c, s : (m,) float
        Signed ``cos**e`` and ``sin**e`` values; ``|c|**(2/e) + |s|**(2/e) = 1``.
    """
    f = np.asarray(fraction, dtype=float)
    if not closed:
        c, s = _quadrant(_quadrant_fraction_to_sigma(np.abs(f), e, ax, ay), e)
        return c, np.sign(f) * s
    f = np.mod(f, 4.0)
    quad = np.minimum(np.floor(f).astype(int), 3)
    local = f - quad
    rev = (quad % 2) == 1  # quadrants II and IV run from the y axis back to the x axis
    c, s = _quadrant(_quadrant_fraction_to_sigma(np.where(rev, 1.0 - local, local), e, ax, ay), e)
    sx = np.where((quad == 1) | (quad == 2), -1.0, 1.0)
    sy = np.where(quad >= 2, -1.0, 1.0)
    return sx * c, sy * s


def canonical_surface(sq: Superquadric, f_eta: np.ndarray, f_omega: np.ndarray) -> np.ndarray:
    """Canonical (undeformed, unposed) surface points at arc-length fractions.

    Parameters
    ----------
    f_eta : (m,) float in [-1, 1]
    f_omega : (m,) float in [0, 4)

    Returns
    -------
    (m, 3) float
    """
    a1, a2, a3 = sq.size
    e1, e2 = sq.shape
    c1, s1 = profile_points(f_eta, e1, 0.5 * (a1 + a2), a3, closed=False)
    c2, s2 = profile_points(f_omega, e2, a1, a2, closed=True)
    return np.stack([a1 * c1 * c2, a2 * c1 * s2, a3 * s1], axis=1)


def sample_surface(sq: Superquadric, n: int, rng: np.random.Generator) -> np.ndarray:
    """Points spread evenly over the area of the deformed, posed surface.

    Cells of an equal-distance (eta, omega) grid are drawn in proportion to their deformed area
    and a point is drawn uniformly in arc length inside each drawn cell.

    Returns
    -------
    (n, 3) float
        World points, exactly on the surface (``inside_outside == 1`` to rounding).
    """
    ne, nw = _CELLS
    fe = np.linspace(-1.0, 1.0, ne + 1)
    fw = np.linspace(0.0, 4.0, nw + 1)
    ge, gw = np.meshgrid(fe, fw, indexing="ij")
    grid = sq.to_world(canonical_surface(sq, ge.ravel(), gw.ravel())).reshape(ne + 1, nw + 1, 3)
    d1 = grid[1:, 1:] - grid[:-1, :-1]
    d2 = grid[1:, :-1] - grid[:-1, 1:]
    area = 0.5 * np.linalg.norm(np.cross(d1, d2), axis=-1).ravel()
    cdf = np.cumsum(area)
    cell = np.searchsorted(cdf, rng.random(n) * cdf[-1], side="right")
    cell = np.minimum(cell, area.size - 1)
    ie, iw = np.divmod(cell, nw)
    pe = fe[ie] + rng.random(n) * (fe[1] - fe[0])
    pw = fw[iw] + rng.random(n) * (fw[1] - fw[0])
    return sq.to_world(canonical_surface(sq, pe, pw))
