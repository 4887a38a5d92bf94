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
    force_closure_report(points, normals, mu, edges=8) -> dict (a plan's force_closure)
    closing_candidates(points, normals, cand_points, cand_normals, mu, *, edges=8) -> (k,) bool
    epsilon_quality(points, normals, mu, *, edges=8) -> float
    task_quality(points, normals, mu, gravity, *, edges=8, center=None, per_finger=False)
    friction_cone(normals, mu, edges=8) -> (n, edges, 3)
    synthesize(mesh, faces, fingers, mu, rng, ...) -> Grasp
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from handlegrasp.errors import InputError, choices

from ._search import closing_candidates
from .cones import check_contacts, check_edges, check_mu, friction_cone
from .exact import SolverError, hull_test, lp_test
from .quality import epsilon_quality, task_quality
from .sufficient import is_force_closure_sufficient
from .wrenches import contact_wrenches, edge_wrenches, reference

if TYPE_CHECKING:
    from handlegrasp.synthesis import SynthesizedGrasp as Grasp
    from handlegrasp.synthesis import synthesize

__all__ = ["METHODS", "is_force_closure", "force_closure_report", "closing_candidates",
           "epsilon_quality", "task_quality", "friction_cone", "contact_wrenches", "synthesize",
           "Grasp", "SolverError"]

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


def force_closure_report(points: object, normals: object, mu: float,
                         edges: int = 8) -> dict[str, Any]:
    """What a plan reports of its contacts: ``sufficient`` and ``hull`` (bool,
    :func:`is_force_closure`) and ``epsilon`` (float, :func:`epsilon_quality`). Pyramid
    tangents follow the coordinate axes, so compute it in the frame the contacts are given in."""
    return {
        "sufficient": bool(is_force_closure(points, normals, mu, edges=edges,
                                            method="sufficient")),
        "hull": bool(is_force_closure(points, normals, mu, edges=edges, method="hull")),
        "epsilon": float(epsilon_quality(points, normals, mu, edges=edges)),
    }


def __getattr__(name: str) -> Any:
    # mesh-level synthesis lives in handlegrasp.synthesis (it uses trimesh): load it on first use
    if name == "synthesize":
        from handlegrasp.synthesis import synthesize

        return synthesize
    if name == "Grasp":  # the synthesis result, by its old name here
        from handlegrasp.synthesis import SynthesizedGrasp

        return SynthesizedGrasp
    raise AttributeError(f"module 'handlegrasp.forceclosure' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

