"""Exact force-closure tests on a set of primitive wrenches: convex hull (qhull) and LP (HiGHS).

A grasp is force-closure when its primitive wrenches ``W`` (columns ``w_j``) positively span
``R^6``; equivalently (Mishra, Schwartz, Sharir 1987) the origin lies strictly inside their
convex hull; equivalently ``rank W = 6`` and some strictly positive ``lambda`` has ``W lambda = 0``.
Both tests here decide exactly that, up to floating point, and neither turns an error into an
answer: a rank-deficient set is genuinely not force-closure, and any other qhull or solver
failure raises.
"""

from __future__ import annotations

import numpy as np

from handlegrasp.errors import HandleGraspError

__all__ = ["HULL_TOL", "LP_TOL", "wrench_rank", "hull_equations", "hull_test", "hull_epsilon",
           "lp_margin", "lp_test", "lp_feasible", "ray_exits", "SolverError"]

#: the origin counts as strictly inside when every facet is at least this far from it (the
#: wrenches are unit-free and of norm ~1, so this is a relative tolerance, far above qhull's
#: round-off of ~1e-13 and far below any margin a real grasp has).
HULL_TOL = 1e-10

#: the LP says force-closure when the smallest weight ``t`` exceeds this (HiGHS solves to a
#: feasibility tolerance of 1e-7 on constraints of size ~1; t is at most 1/m ~ 1e-2).
LP_TOL = 1e-9


class SolverError(HandleGraspError, RuntimeError):
    """qhull or HiGHS failed on a full-rank wrench set (a genuine failure, not an answer)."""


def _as_rows(wrenches: np.ndarray) -> np.ndarray:
    w = np.asarray(wrenches, dtype=float)
    return w.reshape(-1, 6)


def wrench_rank(wrenches: np.ndarray) -> int:
    """Rank of a wrench set, ``(..., 6)`` float, with numpy's default SVD tolerance."""
    w = _as_rows(wrenches)
    if len(w) == 0:
        return 0
    return int(np.linalg.matrix_rank(w))


def hull_equations(wrenches: np.ndarray) -> np.ndarray | None:
    """Facet equations of the convex hull of the wrenches, or None when it has no interior.

    Parameters
    ----------
    wrenches : (..., 6) float

    Returns
    -------
    (F, 7) float or None
        qhull's ``[unit normal, offset]`` rows, ``normal . x + offset <= 0`` inside.

    Raises
    ------
    SolverError
        qhull failed although the set has rank 6.
    """
    from scipy.spatial import ConvexHull, QhullError

    w = _as_rows(wrenches)
    # the hull has an interior only if the wrenches are affinely (not just linearly) of full
    # rank: e.g. contacts all on one plane with one normal have rank 6 but share f_z, so they
    # lie on a hyperplane that misses the origin -- not force-closure, and qhull would refuse
    if len(w) < 7 or wrench_rank(w - w.mean(axis=0)) < 6:
        return None
    try:
        hull = ConvexHull(w)
    except QhullError as exc:  # full rank but qhull still refused: say so, never guess
        raise SolverError(f"qhull failed on a rank-6 set of {len(w)} wrenches: {exc}") from exc
    return hull.equations


def hull_test(wrenches: np.ndarray) -> bool:
    """True when the origin is strictly inside the convex hull of the wrenches (qhull)."""
    eq = hull_equations(wrenches)
    if eq is None:
        return False
    return bool(np.max(eq[:, 6]) < -HULL_TOL)


def lp_margin(wrenches: np.ndarray) -> float:
    """The LP's optimum ``t*``: max t s.t. ``W lambda = 0``, ``sum lambda = 1``, ``lambda >= t``.

    Parameters
    ----------
    wrenches : (..., 6) float

    Returns
    -------
    float
        ``t* > 0`` iff some strictly positive combination of the wrenches vanishes; ``t*`` is at
        most ``1/m`` and negative when the origin is outside the hull (``lambda`` is free, so
        the LP is feasible whenever the origin is in the wrenches' affine hull, and ``t <= 1/m``
        bounds it). Returns ``-inf`` when it is infeasible (the origin is not even in the affine
        hull, possible only for rank < 6) and for fewer than 7 wrenches.

    Raises
    ------
    SolverError
        HiGHS reported neither an optimum nor infeasibility.
    """
    from scipy.optimize import linprog

    w = _as_rows(wrenches)
    m = len(w)
    if m < 7:
        return float("-inf")
    # variables x = [lambda (m), t]; minimise -t
    cost = np.zeros(m + 1)
    cost[-1] = -1.0
    a_eq = np.zeros((7, m + 1))
    a_eq[:6, :m] = w.T
    a_eq[6, :m] = 1.0
    b_eq = np.zeros(7)
    b_eq[6] = 1.0
    a_ub = np.zeros((m, m + 1))
    a_ub[np.arange(m), np.arange(m)] = -1.0
    a_ub[:, -1] = 1.0
    bounds = [(None, None)] * (m + 1)
    res = linprog(cost, A_ub=a_ub, b_ub=np.zeros(m), A_eq=a_eq, b_eq=b_eq, bounds=bounds,
                  method="highs")
    if res.status == 2:  # infeasible: the origin is not in the affine hull of the wrenches
        return float("-inf")
    if res.status != 0:
        raise SolverError(f"HiGHS failed on {m} wrenches: {res.message}")
    return float(res.x[-1])


def lp_test(wrenches: np.ndarray) -> bool:
    """True when the wrenches have rank 6 and ``lp_margin > LP_TOL`` (exact, by HiGHS)."""
    w = _as_rows(wrenches)
    if len(w) < 7 or wrench_rank(w) < 6:
        return False
    return lp_margin(w) > LP_TOL


def hull_epsilon(wrenches: np.ndarray) -> float:
    """Ferrari-Canny L1 epsilon: the distance from the origin to the nearest hull facet.

    Parameters
    ----------
    wrenches : (..., 6) float
        Primitive wrenches of all contacts (unit edge forces: the L1 grasp, total normal-ish
        force bounded by one).

    Returns
    -------
    float
        ``min_facets -offset`` when the origin is strictly inside the hull (``hull_test``),
        else 0.0 (rank-deficient sets included).

    Raises
    ------
    SolverError
        qhull failed on a rank-6 set.
    """
    eq = hull_equations(wrenches)
    if eq is None:
        return 0.0
    margin = float(-np.max(eq[:, 6]))
    return margin if margin > HULL_TOL else 0.0


def ray_exits(equations: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """How far the hull reaches from the origin along each direction.

    Parameters
    ----------
    equations : (F, 7) float
        :func:`hull_equations` of a hull that holds the origin strictly inside.
    directions : (d, 6) float

    Returns
    -------
    (d,) float
        ``max {s : s * direction in hull}``: with unit edge forces, the largest multiple of the
        direction the grasp produces with a total contact force of one.
    """
    a, b = equations[:, :6], equations[:, 6]
    along = a @ np.asarray(directions, dtype=float).T  # (F, d)
    with np.errstate(divide="ignore"):
        reach = np.where(along > 0.0, -b[:, None] / along, np.inf)
    return np.min(reach, axis=0)


def lp_feasible(wrenches: np.ndarray) -> bool:
    """Force-closure by the smallest exact LP: rank 6 and some ``lambda >= 1`` has ``W lambda = 0``.

    Equivalent to :func:`lp_test` (scale a strictly positive null combination until its
    smallest weight is 1) with only 6 equality rows and simple bounds, about twice as fast;
    HiGHS decides feasibility to its tolerance of 1e-7, so on knife-edge grasps it can be
    more lenient than :func:`lp_test`'s margin ``LP_TOL``.
    """
    from scipy.optimize import linprog

    w = _as_rows(wrenches)
    if len(w) < 7 or wrench_rank(w) < 6:
        return False
    res = linprog(np.zeros(len(w)), A_eq=w.T, b_eq=np.zeros(6), bounds=(1.0, None),
                  method="highs")
    if res.status == 2:
        return False
    if res.status != 0:
        raise SolverError(f"HiGHS failed on {len(w)} wrenches: {res.message}")
    return True
