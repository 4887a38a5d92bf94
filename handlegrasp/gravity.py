"""The gravity direction a grasp resists: its one check (numpy only).

``plan_grasp``, the contact search and the task quality all take gravity as a direction in the
mesh's coordinates; :func:`unit_gravity` is what a valid one is, and the one message a bad one
gets.
"""

from __future__ import annotations

import numpy as np

from handlegrasp.errors import InputError

__all__ = ["unit_gravity"]


def unit_gravity(gravity: object) -> np.ndarray:
    """(3,) float: ``gravity`` as a unit direction.

    Parameters
    ----------
    gravity
        A finite, non-zero (3,) direction, any length.

    Raises
    ------
    InputError
        Not a finite non-zero (3,) direction.
    """
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,) or not np.isfinite(g).all() or not np.linalg.norm(g) > 0:
        raise InputError(f"gravity must be a finite non-zero (3,) direction, got {gravity!r}")
    return g / np.linalg.norm(g)
