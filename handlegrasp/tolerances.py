"""The tolerances that mean the same thing in several modules, named once (as trimesh's
``tol``). A tolerance used by one module alone stays a named constant at the top of it.
"""

from __future__ import annotations

__all__ = ["DIVISION_FLOOR", "ROTATION_ATOL", "STRAIGHT_CURVATURE"]

#: the least divisor where a quantity that may be zero is divided by (a length, an area, a
#: variance): the quotient stays finite, and where the divisor was zero the caller's mask or
#: comparison decides (far below any real value, so it changes no other quotient)
DIVISION_FLOOR = 1e-300
#: how far ``R.T @ R`` may be from the identity for ``R`` to count as a rotation (absolute)
ROTATION_ATOL = 1e-6
#: a bending curvature ``|k|`` below this (1/length, on a unit-size part) is a straight part
STRAIGHT_CURVATURE = 1e-12
