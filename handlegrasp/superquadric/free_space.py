"""Space a single depth view saw empty, as points a one-sided part's fit must keep outside.

A superquadric fitted to the seen side of a part is free to swell behind it: its seen patch
fits as well on a small model as on one many times the part's depth (the radial cost even
favours volume), and a bar lying on a table, seen from above, came out as deep as 13 cm
behind and 8 cm under its 3 cm section. The view rules most of that out. A line of sight that
passes the object and meets nothing says no surface lies anywhere on it; one that meets the
object says nothing lies in front of the point it meets; and nothing lies under the table the
object rests on. :func:`free_points` samples those three kinds of empty space about one part,
and the fit (:func:`handlegrasp.superquadric.fit`, ``free=``) pushes its surface past every one
that it would hold inside.
"""

from __future__ import annotations

import numpy as np

from handlegrasp.support import height_above

__all__ = ["RAY_GAP", "RING_SPACINGS", "FRONT_SHARES", "SUPPORT_SHARES", "MIN_SPACING",
           "free_points"]

#: A line of sight is empty when no observed point lies within this many median angular
#: spacings of it (the completion's :data:`handlegrasp.view_completion.RAY_WIDTH` plus one:
#: dropped pixels at the rim are not empty space).
RAY_GAP = 3.5
#: The empty lines sampled about a part leave its seen directions by these many spacings.
RING_SPACINGS = (4.0, 6.0, 9.0)
#: Points in front of the seen surface, at these shares of the part's span towards the camera.
FRONT_SHARES = (0.1, 0.25)
#: Points under the support plane, at these shares of the part's span below it.
SUPPORT_SHARES = (0.05, 0.2)
#: The least angular spacing (radians) the lines are measured in: a tenth of a milliradian,
#: far below any camera's pixel.
MIN_SPACING = 1e-4
#: Empty lines per ring, and depths sampled along each.
_DIRECTIONS = 96
_DEPTHS = 6
_FRONT = 128


def free_points(part: np.ndarray, seen: np.ndarray, camera: np.ndarray,
                rng: np.random.Generator, support: np.ndarray | None = None) -> np.ndarray:
    """(m, 3) float: points of empty space about one part of a view.

    Parameters
    ----------
    part : (n, 3) float
        Points on the part's seen surface.
    seen : (V, 3) float
        Every observed point of the view (what the camera saw of anything).
    camera : (3,) float
        The camera's position.
    rng : np.random.Generator
        Draws the directions and depths.
    support : (4,) float or None
        The plane the object rests on (:mod:`handlegrasp.support`), or None.
    """
    from handlegrasp.sightlines import SightLines

    cam = np.asarray(camera, dtype=float)
    p = np.asarray(part, dtype=float)
    span = float(np.linalg.norm(np.ptp(p, axis=0)))
    out: list[np.ndarray] = []
    # in front of the seen surface: the line of sight reached it through empty space
    pick = p[rng.choice(len(p), size=min(_FRONT, len(p)), replace=False)]
    towards = cam - pick
    towards /= np.linalg.norm(towards, axis=1)[:, None]
    out += [pick + share * span * towards for share in FRONT_SHARES]
    # lines of sight beside the part that met nothing
    lines = SightLines.of(seen, cam)
    tree = lines.tree
    # repeated points must not shrink the spacing to nothing (every line would be empty)
    spacing = max(lines.spacing, MIN_SPACING)
    prays = p - cam
    dist = np.linalg.norm(prays, axis=1)
    pdirs = prays / dist[:, None]
    near, far = float(dist.min()), float(dist.max()) + span
    for ring in RING_SPACINGS:
        base = pdirs[rng.choice(len(p), size=_DIRECTIONS)]
        step = rng.normal(size=base.shape)
        step -= np.einsum("ij,ij->i", step, base)[:, None] * base
        step /= np.maximum(np.linalg.norm(step, axis=1), 1e-300)[:, None]
        d = base + ring * spacing * step
        d /= np.linalg.norm(d, axis=1)[:, None]
        empty = tree.query(d, k=1)[0] > RAY_GAP * spacing
        depth = rng.uniform(near, far, size=(int(empty.sum()), _DEPTHS))
        out.append((cam + d[empty][:, None, :] * depth[..., None]).reshape(-1, 3))
    if support is not None:  # under the table
        normal = support[:3]
        foot = pick - height_above(support, pick)[:, None] * normal
        out += [foot - share * span * normal for share in SUPPORT_SHARES]
    return np.concatenate(out)
