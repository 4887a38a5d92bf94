"""The plane a viewed object rests on: nothing of the object lies below it.

A depth camera looking at an object on a table sees the table too, and a robot knows where its
table is. A single view's parts are fitted from one side, and such a fit can run on through the
table (a bar lying flat, seen from above, came out 8 cm deep under its 3 cm section). Given the
support plane, the space under it joins the space the view saw empty, which the fits keep out
of (:mod:`handlegrasp.superquadric.free_space`).

A plane is four numbers ``(a, b, c, d)``: the points ``x`` with ``(a, b, c) . x + d = 0``, the
object on the side where it is positive (``(a, b, c)`` points up, out of the table).
"""

from __future__ import annotations

import numpy as np

from handlegrasp.errors import InputError

__all__ = ["check_support", "support_in_frame", "height_above"]


def check_support(plane: object, name: str = "support") -> np.ndarray | None:
    """The (4,) plane with a unit normal, or None for None.

    Raises
    ------
    InputError
        Not four finite numbers, or a zero normal.
    """
    if plane is None:
        return None
    try:
        p = np.array(plane, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a plane (a, b, c, d), four numbers, got "
                         f"{plane!r}") from None
    if p.shape != (4,) or not np.isfinite(p).all():
        raise InputError(f"{name} must be a plane (a, b, c, d) of four finite numbers (the "
                         f"points x with (a, b, c) . x + d = 0, the object where it is positive), "
                         f"got {plane!r}")
    norm = float(np.linalg.norm(p[:3]))
    if not norm > 0:
        raise InputError(f"{name}'s normal (a, b, c) must not be zero, got {plane!r}")
    p = p / norm
    p.setflags(write=False)
    return p


def support_in_frame(plane: np.ndarray, to_local: object, directions_to_local: object,
                     scale: float) -> np.ndarray:
    """The (4,) ``plane`` in the coordinates ``to_local(x) / scale``, given the frame's point
    and direction maps (``ObjectFrame.to_local``, ``ObjectFrame.directions_to_local``)."""
    normal, d = plane[:3], plane[3]
    point = to_local((-d * normal)[None])[0] / scale  # type: ignore[operator]
    n = directions_to_local(normal[None])[0]  # type: ignore[operator]
    n = n / np.linalg.norm(n)
    return np.r_[n, -float(n @ point)]


def moved_support(plane: np.ndarray | None, matrix: np.ndarray) -> np.ndarray | None:
    """The (4,) ``plane`` after the rigid (4, 4) motion ``x -> R x + t`` (None stays None)."""
    if plane is None:
        return None
    m = np.asarray(matrix, dtype=float)
    normal = m[:3, :3] @ plane[:3]
    return np.r_[normal, plane[3] - normal @ m[:3, 3]]


def height_above(plane: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(k,) float: the signed height of (k, 3) ``points`` above the unit-normal ``plane``
    (negative below it)."""
    return np.asarray(points, dtype=float) @ plane[:3] + plane[3]
