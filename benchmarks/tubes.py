"""Open-ended C- and U-shaped tubes sampled as a segmented mug handle is: development data for
the superquadric fit of bent parts (``benchmarks.superquadric``'s "C/U tubes" row and
``tests/test_sq_tubes.py``).

A tube is swept along a planar centreline (in the local x-z plane, bulging towards -x) with an
elliptical cross-section, ``c(s) + r_in * cos(t) * n(s) + r_across * sin(t) * y`` (``n`` the
in-plane normal). The ends are open, as where a handle is cut from the cup's wall. Two
centrelines:

* ``"C"``: a circular arc spanning ``angle`` (a bent superquadric can fit it exactly, up to its
  closed ends);
* ``"U"``: a straight bottom of half-length ``flat`` between two quarter-ish arcs of radius
  ``radius`` spanning ``angle`` together with it (a flattened handle, which no circular bend
  fits exactly).

Points are drawn uniformly by area (rejection on the area element), with normals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Tube", "random_tube", "tube_points", "points_chamfer", "tubes_row"]

_GRID = 4096  # centreline samples for the arc-length table


@dataclass(frozen=True)
class Tube:
    """A planar tube: centreline kind, its size, the cross-section and a pose.

    kind : "C" or "U"
    radius : bend radius of the arcs
    angle : total turning angle of the centreline (radians)
    flat : half-length of the straight bottom ("U" only; 0 for "C")
    r_in, r_across : cross-section semi-axes in and across the centreline's plane
    rotation : (3, 3) local-to-world rotation; position : (3,) world position
    """

    kind: str
    radius: float
    angle: float
    flat: float
    r_in: float
    r_across: float
    rotation: np.ndarray
    position: np.ndarray

    @property
    def length(self) -> float:
        """Arc length of the centreline."""
        return self.radius * self.angle + 2.0 * self.flat


def _centreline(tube: Tube, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local points (m, 3) and unit in-plane normals (m, 3) at arc lengths s (m,) from the middle.

    The middle of the centreline is at the origin running along +z; it curls towards +x.
    """
    r, f = tube.radius, tube.flat
    a = np.abs(s)
    sign = np.sign(s)
    on_flat = a <= f
    theta = np.where(on_flat, 0.0, (a - f) / r)  # turning angle past the flat part
    z = np.where(on_flat, a, f + r * np.sin(theta)) * sign
    x = np.where(on_flat, 0.0, r * (1.0 - np.cos(theta)))
    nx = np.cos(theta)  # in-plane normal, towards the centre of curvature (+x at the middle)
    nz = -np.sin(theta) * sign
    zeros = np.zeros_like(s)
    return np.stack([x, zeros, z], 1), np.stack([nx, zeros, nz], 1)


def tube_points(tube: Tube, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Area-uniform points on the open tube's wall and their outward normals.

    Returns
    -------
    points : (n, 3) float
    normals : (n, 3) float, unit
    """
    half = 0.5 * tube.length
    out_p, out_n = [], []
    count = 0
    while count < n:
        m = 4 * n
        s = rng.uniform(-half, half, m)
        t = rng.uniform(-np.pi, np.pi, m)
        c, nrm = _centreline(tube, s)
        curv = np.where(np.abs(s) <= tube.flat, 0.0, 1.0 / tube.radius)
        # area element: |d/ds| ~ (1 - kappa * r_in cos t), |d/dt| ~ ellipse speed
        speed = np.hypot(tube.r_in * np.sin(t), tube.r_across * np.cos(t))
        dens = (1.0 - curv * tube.r_in * np.cos(t)) * speed
        top = (1.0 + tube.r_in / tube.radius) * max(tube.r_in, tube.r_across)  # max of dens
        keep = rng.random(m) * top < dens
        y = np.array([0.0, 1.0, 0.0])
        p = c + tube.r_in * np.cos(t)[:, None] * nrm + tube.r_across * np.sin(t)[:, None] * y
        # outward normal of the ellipse (r_in cos t, r_across sin t): (cos t/r_in, sin t/r_across)
        g = np.cos(t)[:, None] * nrm / tube.r_in + np.sin(t)[:, None] * y / tube.r_across
        g /= np.linalg.norm(g, axis=1, keepdims=True)
        out_p.append(p[keep])
        out_n.append(g[keep])
        count += int(keep.sum())
    p, g = np.concatenate(out_p)[:n], np.concatenate(out_n)[:n]
    return p @ tube.rotation.T + tube.position, g @ tube.rotation.T


def random_tube(rng: np.random.Generator, kind: str | None = None) -> Tube:
    """A random handle-like tube: total turn 140-250 degrees (C) or 160-200 (U, with a flat
    bottom of 0.3-1 bend radii), tube radius 8-20% of the bend radius, cross-section aspect
    0.6-1, random pose."""
    from benchmarks.superquadric import random_rotation

    kind = kind or ("C" if rng.random() < 0.5 else "U")
    radius = rng.uniform(0.5, 1.0)
    if kind == "C":
        angle, flat = rng.uniform(np.radians(140), np.radians(250)), 0.0
    else:
        angle, flat = rng.uniform(np.radians(160), np.radians(200)), rng.uniform(0.3, 1.0) * radius
    r_in = rng.uniform(0.08, 0.2) * radius
    r_across = r_in * rng.uniform(0.6, 1.0)
    if rng.random() < 0.5:
        r_in, r_across = r_across, r_in
    return Tube(kind, radius, angle, flat, r_in, r_across, random_rotation(rng),
                rng.uniform(-1.0, 1.0, 3))


def points_chamfer(points: np.ndarray, normals: np.ndarray, sq: object,
                   rng: np.random.Generator, n: int = 5000) -> float:
    """Two-way point-to-plane Chamfer distance between oriented points and ``sq``'s surface.

    The same measure as :func:`benchmarks.superquadric_real.part_chamfer`, with the part's
    samples given (:func:`handlegrasp.superquadric.distance.oriented_chamfer`).

    Parameters
    ----------
    points, normals : (m, 3) float
    sq : Superquadric
    """
    from handlegrasp.superquadric.distance import oriented_chamfer, surface_normals

    pb = sq.sample_surface(n, rng)  # type: ignore[attr-defined]
    return oriented_chamfer(points, normals, pb, surface_normals(sq, pb))  # type: ignore[arg-type]


TUBE_NOISE = 0.002  # Gaussian noise per coordinate, fraction of the points' diagonal
TUBE_POINTS = 1500  # points per tube, as find_handle samples a part (FIT_POINTS)


def tubes_row(n: int, seed: int) -> list[str]:
    """Markdown lines: the default fit on ``n`` random open C and U tubes each.

    Chamfer (:func:`points_chamfer`) over the points' bounding-box diagonal, median and p90,
    and the fitted bend ``|k| a3`` (the code's 8th number) against the true half-turn.
    """
    from handlegrasp.superquadric import fit

    rng = np.random.default_rng([seed, 13])
    lines = ["## Open C- and U-shaped tubes (benchmarks.tubes)", "",
             f"{n} random tubes of each kind, {TUBE_POINTS} points, noise "
             f"{100 * TUBE_NOISE:g}% of the diagonal, ends open as where a handle joins its "
             "body. Chamfer: two-way point-to-plane between the points (true normals) and the "
             "fit, over the points' diagonal. Bend: the fit's |k| a3 against the true half-turn.",
             "", "| tubes | median Chamfer/diag | p90 Chamfer/diag | median bend (true) "
             "| min bend |", "|---|---|---|---|---|"]
    for kind in ("C", "U"):
        errs, bends, true = [], [], []
        for _ in range(n):
            tube = random_tube(rng, kind)
            p, nrm = tube_points(tube, TUBE_POINTS, rng)
            diag = float(np.linalg.norm(np.ptp(p, axis=0)))
            p = p + rng.normal(scale=TUBE_NOISE * diag, size=p.shape)
            sq = fit(p, rng=0)
            errs.append(points_chamfer(p, nrm, sq, np.random.default_rng(1)) / diag)
            bends.append(abs(float(sq.params[7])) * float(sq.params[2]))
            true.append(0.5 * tube.angle)
        lines.append(f"| {kind} | {100 * np.median(errs):.2f}% | "
                     f"{100 * np.percentile(errs, 90):.2f}% | {np.median(bends):.2f} "
                     f"({np.median(true):.2f}) | {np.min(bends):.2f} |")
        print(lines[-1], flush=True)
    return [*lines, ""]
