"""Task reach with a force limit per finger: how large a load a grasp holds when every finger
can push with at most the same normal force.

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

import numpy as np

from .exact import SolverError
from .wrenches import edge_wrenches

__all__ = ["finger_limited_reach"]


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
        Task wrenches (for instance :func:`.robust.task_directions`).

    Returns
    -------
    float
        ``t >= 0``; 0 when some direction cannot be held at all.

    Raises
    ------
    SolverError
        HiGHS failed on the program (not merely found it infeasible).
    """
    from scipy.optimize import linprog

    w = edge_wrenches(points, normals, mu, edges, center, scale).reshape(-1, 6).T  # (6, nE)
    dirs = np.asarray(directions, dtype=float).reshape(-1, 6)
    k, n, ne = len(dirs), len(points), w.shape[1]
    a_eq = np.zeros((6 * k, k * ne + 1))  # dense: a few hundred columns, faster than sparse
    a_ub = np.zeros((k * n, k * ne + 1))
    finger_sum = np.kron(np.eye(n), np.ones(edges))  # (n, nE): each finger's edge forces
    for j in range(k):
        a_eq[6 * j:6 * j + 6, j * ne:(j + 1) * ne] = w
        a_eq[6 * j:6 * j + 6, -1] = -dirs[j]
        a_ub[j * n:(j + 1) * n, j * ne:(j + 1) * ne] = finger_sum
    cost = np.zeros(k * ne + 1)
    cost[-1] = -1.0
    result = linprog(cost, A_ub=a_ub, b_ub=np.full(k * n, np.sqrt(1.0 + mu * mu)), A_eq=a_eq,
                     b_eq=np.zeros(6 * k), bounds=(0, None), method="highs")
    if result.status == 0:
        return float(max(result.x[-1], 0.0))
    if result.status == 2:  # infeasible cannot happen (t = 0, a = 0 is feasible); be explicit
        return 0.0
    if result.status == 3:  # unbounded: only with zero directions
        raise SolverError(f"finger_limited_reach: unbounded program (zero task direction?): "
                          f"{result.message}")
    raise SolverError(f"finger_limited_reach: HiGHS failed: {result.message}")
