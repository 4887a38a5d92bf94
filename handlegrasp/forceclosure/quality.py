"""Grasp qualities on points and normals: epsilon, task reach, and the scores synthesis ranks by.

* :func:`epsilon_quality`: the Ferrari-Canny L1 epsilon (full pyramids, one qhull call).
* :func:`task_quality`: the weight (plus a shake) held per unit of contact force, or with
  ``per_finger`` per unit of normal force at each finger (:func:`finger_limited_reach`).
* :func:`sub_hull_reaches`: synthesis's ranking score, the hull of a subset of each pyramid's
  edges (it lies inside the full hull, so its reaches bound the full ones from below).
* :func:`balance`: the net wrench of equal unit squeezes, a cheaper proxy still.

:func:`finger_limited_reach` is the task reach with a force limit per finger, how large a load
a grasp holds when every finger can push with at most the same normal force.

The hull scores of :mod:`.exact` bound the *total* contact force (the L1 ball of the edge
forces), so a grasp that carries the whole weight on one finger scores as well as one that
shares it. A real hand's fingers saturate one by one; the harness's do too (each at its own
force limit). The reach here is the largest ``t`` such that every task wrench ``t d_k`` is
produced by edge forces whose normal component at each finger is at most 1:

    max t  s.t.  W a_k = t d_k,  sum_e a_k[i, e] <= sqrt(1 + mu^2) for every finger i,  a_k >= 0

one block ``a_k`` per task direction (``W``: the ``(6, n * edges)`` unit edge wrenches, whose
normal components are ``1 / sqrt(1 + mu^2)``). It is a single linear program (HiGHS). Along
the weight and shake directions it predicts lift-and-shake success of the handle planners'
grasps better than the total-force hull reach, which is why synthesis scores with it (the
measurement is in CHANGELOG.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handlegrasp.errors import InputError

from .cones import check_contacts, check_edges, check_mu, cross
from .exact import HULL_TOL, SolverError, hull_epsilon, hull_equations, ray_exits
from .wrenches import edge_wrenches, reference

__all__ = ["SHAKE", "epsilon_quality", "task_quality", "task_directions", "finger_limited_reach",
           "limited_reach_program",
           "sub_hull_reaches", "balance"]

#: shake acceleration (in g) added to the weight along every axis at once in the task directions.
SHAKE = 0.5


def epsilon_quality(points: object, normals: object, mu: float, *, edges: int = 8,
                    center: object = None, scale: float | None = None) -> float:
    """Ferrari-Canny L1 epsilon: distance from the origin to the nearest facet of the hull of
    the unit primitive wrenches (qhull facet offsets); 0.0 when the grasp is not force-closure.

    Parameters
    ----------
    points, normals : (n, 3) float
        Contacts and outward normals.
    mu : float
    edges : int
    center, scale
        Moment reference and characteristic length (module docstring); epsilon depends on them.

    Returns
    -------
    float
        ``>= 0``; at most 1 (the edge forces have unit length).
    """
    p, nrm = check_contacts(points, normals)
    mu = check_mu(mu)
    edges = check_edges(edges)
    c, length = reference(p, center, scale)
    return hull_epsilon(edge_wrenches(p, nrm, mu, edges, c, length))


def task_quality(points: object, normals: object, mu: float, gravity: object, *,
                 edges: int = 8, center: object = None, per_finger: bool = False) -> float:
    """How much weight the grasp holds per unit of total contact force (0 if not closure);
    with ``per_finger``, per unit of normal force at each finger (the score ``synthesize``
    ranks grasps by under gravity: :func:`finger_limited_reach`).

    The weight acts at ``center`` (the object's centroid; default the mean of the contacts)
    along ``gravity``; the score is the smallest reach of the primitive wrenches' hull along
    the task wrenches of :func:`task_directions` (the weight, and the weight plus a
    shake of ``SHAKE`` g along every axis at once). It does not depend on the length scale. A
    pinch with a finger under the part scores far higher than one that holds it by friction
    alone.

    Parameters
    ----------
    points, normals : (n, 3) float
    mu : float
    gravity : (3,) float
        Direction of gravity (any non-zero length).
    edges : int
    center : (3,) float or None
    per_finger : bool
        Bound each finger's normal force by one instead of the total force.

    Returns
    -------
    float
        ``>= 0``.
    """
    p, nrm = check_contacts(points, normals)
    mu = check_mu(mu)
    edges = check_edges(edges)
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)) or not np.linalg.norm(g) > 0:
        raise InputError(f"gravity must be a finite non-zero (3,) direction, got {gravity!r}")
    c, length = reference(p, center, None)
    eq = hull_equations(edge_wrenches(p, nrm, mu, edges, c, length))
    if eq is None or not -np.max(eq[:, 6]) > HULL_TOL:
        return 0.0
    dirs = task_directions(g / np.linalg.norm(g))
    if per_finger:
        return finger_limited_reach(p, nrm, mu, edges, c, length, dirs)
    return float(np.min(ray_exits(eq, dirs)))


def task_directions(g_hat: np.ndarray, shake: float = SHAKE) -> np.ndarray:
    """(9, 6) float: the wrenches the contacts must produce against the weight at the centre.

    ``(-g_hat, 0)`` (hold the weight), then ``(-g_hat + shake c, 0)`` for the 8 corners ``c``
    of the cube ``{-1, 1}^3`` (the weight plus a shake of ``shake`` g along every axis at once).
    A shake moves the object along all three axes together, so its accelerations add as
    vectors: holding the weight plus ``shake`` along each axis alone does not hold it plus
    ``shake`` along two or three at once. The wrenches a grasp holds form a convex set, so
    holding the cube's corners holds every acceleration inside the cube. The cube's axes are
    those of the frame ``g_hat`` is given in (the plan's object frame).
    """
    corners = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
    dirs = np.zeros((1 + len(corners), 6))
    dirs[:, :3] = -g_hat
    dirs[1:, :3] += shake * corners
    return dirs


def sub_hull_reaches(points: np.ndarray, normals: np.ndarray, mu: float, edges: int,
                     center: np.ndarray, scale: float, score_edges: int,
                     directions: np.ndarray | None = None) -> np.ndarray | None:
    """Reaches of the hull of ``score_edges`` of each pyramid's ``edges`` edge wrenches.

    The sub-hull lies inside the full hull, so its facet distances and reaches bound the full
    ones from below, at a fraction of qhull's cost in 6-D (the facet count grows fast with the
    number of wrenches).

    Parameters
    ----------
    points, normals : (n, 3) float
        Contacts and unit outward normals.
    mu : float
    edges : int
        Sides of the full pyramid.
    center : (3,) float
    scale : float
        Moment reference and length (:func:`.wrenches.edge_wrenches`).
    score_edges : int
        Edges kept per pyramid, evenly spread.
    directions : (d, 6) float or None
        Task wrenches; None asks for the epsilon bound.

    Returns
    -------
    (d,) float, (1,) float or None
        The reaches along ``directions`` (:func:`.exact.ray_exits`), or the ``(1,)`` epsilon
        lower bound without them; None when the sub-hull does not hold the origin.
    """
    keep = np.unique(np.arange(score_edges) * edges // score_edges)
    eq = hull_equations(edge_wrenches(points, normals, mu, edges, center, scale)[:, keep])
    if eq is None or not -np.max(eq[:, 6]) > HULL_TOL:
        return None
    return np.array([-np.max(eq[:, 6])]) if directions is None else ray_exits(eq, directions)


def balance(points: np.ndarray, normals: np.ndarray, cand_points: np.ndarray,
            cand_normals: np.ndarray, center: np.ndarray, scale: float) -> np.ndarray:
    """(k,) float: norm of the net wrench of unit normal forces, seeds plus each candidate.

    A cheap quality proxy (smaller is better): equal forces along the normals that nearly
    balance mean the grasp squeezes the part instead of pushing it away.
    """
    f = -normals
    net = np.concatenate([f.sum(axis=0), cross((points - center) / scale, f).sum(axis=0)])
    fk = -cand_normals
    extra = np.hstack([fk, cross((cand_points - center) / scale, fk)])
    return np.linalg.norm(net[None] + extra, axis=1)



def limited_reach_program(w: np.ndarray, directions: np.ndarray, n: int, edges: int,
                          limits: np.ndarray) -> Any:
    """The linear program of :func:`finger_limited_reach`, solved by HiGHS.

    Maximise ``t`` such that, for every task wrench ``d_j``, non-negative edge forces ``a_j``
    give ``w a_j = t d_j`` with each finger's edge forces summing to at most its limit.

    Parameters
    ----------
    w : (6, n * edges) float
        The edge wrenches, finger-major.
    directions : (d, 6) float
        Task wrenches.
    n, edges : int
        Fingers and pyramid sides.
    limits : (n,) float
        Per finger, the edge-force sum at which its normal force is one.

    Returns
    -------
    scipy.optimize.OptimizeResult
        ``x[-1]`` is ``t`` where ``status`` is 0.
    """
    from scipy.optimize import linprog

    dirs = np.asarray(directions, dtype=float).reshape(-1, 6)
    k, ne = len(dirs), w.shape[1]
    a_eq = np.zeros((6 * k, k * ne + 1))  # dense: a few hundred columns, faster than sparse
    a_ub = np.zeros((k * n, k * ne + 1))
    finger_sum = np.kron(np.eye(n), np.ones(edges))  # (n, nE): each finger's edge forces
    for j in range(k):
        a_eq[6 * j:6 * j + 6, j * ne:(j + 1) * ne] = w
        a_eq[6 * j:6 * j + 6, -1] = -dirs[j]
        a_ub[j * n:(j + 1) * n, j * ne:(j + 1) * ne] = finger_sum
    cost = np.zeros(k * ne + 1)
    cost[-1] = -1.0
    return linprog(cost, A_ub=a_ub, b_ub=np.tile(np.asarray(limits, dtype=float), k), A_eq=a_eq,
                   b_eq=np.zeros(6 * k), bounds=(0, None), method="highs")


def finger_limited_reach(points: np.ndarray, normals: np.ndarray, mu: float, edges: int,
                         center: np.ndarray, scale: float, directions: np.ndarray) -> float:
    """Largest multiple of every task wrench the grasp holds with unit normal force per finger.

    Parameters
    ----------
    points, normals : (n, 3) float
        Contacts and unit outward normals.
    mu : float
    edges : int
        Friction pyramid sides.
    center : (3,) float
        Moment reference (where the weight acts).
    scale : float
        Length dividing the moments (as in :func:`.wrenches.edge_wrenches`).
    directions : (d, 6) float
        Task wrenches (for instance :func:`task_directions`).

    Returns
    -------
    float
        ``t >= 0``; 0 when some direction cannot be held at all.

    Raises
    ------
    SolverError
        HiGHS failed on the program (not merely found it infeasible).
    """
    w = edge_wrenches(points, normals, mu, edges, center, scale).reshape(-1, 6).T  # (6, nE)
    result = limited_reach_program(w, directions, len(points), edges,
                                   np.full(len(points), np.sqrt(1.0 + mu * mu)))
    if result.status == 0:
        return float(max(result.x[-1], 0.0))
    if result.status == 2:  # infeasible cannot happen (t = 0, a = 0 is feasible); be explicit
        return 0.0
    if result.status == 3:  # unbounded: only with zero directions
        raise SolverError(f"finger_limited_reach: unbounded program (zero task direction?): "
                          f"{result.message}")
    raise SolverError(f"finger_limited_reach: HiGHS failed: {result.message}")
