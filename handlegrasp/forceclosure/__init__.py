"""n-finger force-closure: the paper's sufficient test, exact baselines, quality, synthesis.

Contract (docs/ARCHITECTURE.md, "Units and frames"): normals point OUT of the object; a contact
force pushes along ``-normal`` inside the Coulomb cone of half-angle ``atan(mu)``, replaced by
an inscribed pyramid of ``edges`` sides (conservative). Wrenches are ``(f, (p - c) x f / L)``:
moments about ``c`` (``center``, default the mean of the contacts; the pipeline passes the
object's centroid) divided by the characteristic length ``L`` (``scale``, default the grasp
radius ``max |p_i - c|``), so nothing depends on the mesh's units. Force-closure does not depend
on ``c`` or ``L``; the epsilon quality does, which is why both are keyword arguments.

Public API::

    is_force_closure(points, normals, mu, *, edges=8, method="sufficient") -> bool
    closing_candidates(points, normals, cand_points, cand_normals, mu, *, edges=8) -> (k,) bool
    epsilon_quality(points, normals, mu, *, edges=8) -> float
    task_quality(points, normals, mu, gravity, *, edges=8, center=None, per_finger=False)
    friction_cone(normals, mu, edges=8) -> (n, edges, 3)
    synthesize(mesh, faces, fingers, mu, rng, ...) -> Grasp
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from handlegrasp.errors import InputError, choices

from ._search import closing_candidates
from .cones import check_contacts, check_edges, check_mu, friction_cone
from .exact import HULL_TOL, SolverError, hull_epsilon, hull_test, lp_test
from .sufficient import is_force_closure_sufficient
from .wrenches import contact_wrenches, edge_wrenches, reference

if TYPE_CHECKING:
    from .synthesis import Grasp, synthesize

__all__ = ["METHODS", "is_force_closure", "closing_candidates", "epsilon_quality",
           "task_quality", "friction_cone", "contact_wrenches", "synthesize", "Grasp",
           "SolverError"]

#: the values ``is_force_closure(method=...)`` accepts.
METHODS = ("sufficient", "hull", "lp")


def is_force_closure(points: object, normals: object, mu: float, *, edges: int = 8,
                     method: str = "sufficient", center: object = None,
                     scale: float | None = None) -> bool:
    """Whether contacts with friction ``mu`` make a force-closure grasp.

    Parameters
    ----------
    points : (n, 3) float
        Contact positions.
    normals : (n, 3) float
        Outward normals (any non-zero length).
    mu : float
        Friction coefficient, > 0.
    edges : int
        Sides of each inscribed friction pyramid, >= 3.
    method : {"sufficient", "hull", "lp"}
        ``"sufficient"``: the paper's test (Proposition 3), never True for a grasp that is not
        force-closure, possibly False for one that is; ``"hull"``: the origin strictly inside
        the qhull convex hull of the primitive wrenches; ``"lp"``: the exact linear programme
        (HiGHS). ``"hull"`` and ``"lp"`` are exact up to tolerances.
    center, scale
        Moment reference and characteristic length (see the module docstring).

    Returns
    -------
    bool

    Raises
    ------
    InputError
        Bad shapes, non-finite values, zero normals, mu <= 0, edges < 3, unknown method.
    SolverError
        qhull or HiGHS failed on a full-rank wrench set.
    """
    if method not in METHODS:
        raise InputError(f"unknown force-closure method {method!r}; valid: {choices(METHODS)}")
    p, nrm = check_contacts(points, normals)
    mu = check_mu(mu)
    edges = check_edges(edges)
    if method == "sufficient":
        return is_force_closure_sufficient(p, nrm, mu, edges=edges, center=center, scale=scale)
    c, length = reference(p, center, scale)
    w = edge_wrenches(p, nrm, mu, edges, c, length)
    return hull_test(w) if method == "hull" else lp_test(w)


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
    ranks grasps by under gravity: :func:`.task.finger_limited_reach`).

    The weight acts at ``center`` (the object's centroid; default the mean of the contacts)
    along ``gravity``; the score is the smallest reach of the primitive wrenches' hull along
    the task wrenches of :func:`.synthesis.task_directions` (the weight, and the weight plus a
    shake of ``SHAKE`` g along each axis). It does not depend on the length scale. A pinch with
    a finger under the part scores far higher than one that holds it by friction alone.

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
    from .exact import hull_equations, ray_exits
    from .synthesis import task_directions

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
        from .task import finger_limited_reach

        return finger_limited_reach(p, nrm, mu, edges, c, length, dirs)
    return float(np.min(ray_exits(eq, dirs)))


def __getattr__(name: str) -> Any:
    if name in ("synthesize", "Grasp"):  # synthesis imports trimesh: load it on first use
        from . import synthesis

        return getattr(synthesis, name)
    raise AttributeError(f"module 'handlegrasp.forceclosure' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

