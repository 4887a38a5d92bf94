"""Physically robust candidates for :func:`.synthesis.synthesize`: balanced pinch grasps.

Four fingertips packed on a thin handle resist little torque, and a random force-closure set
whose equal squeezes do not balance pushes the part away. So the synthesis first tries sets
built from opposing pinch pairs (:mod:`.pinch`): the widest two-pinch sets along the part's
long axis and the best balanced sets of pinch endpoints. Each is scored by one hull against
the task: the weight at the object's centroid, the weight plus a shake, and the weight plus a
moment about each axis (the shake's rotation, a weight a little off the centroid). Only sets
the sufficient test certifies are returned.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .cones import cross
from .exact import HULL_TOL, hull_equations, ray_exits
from .pinch import (
    FLAT_RADIUS,
    MIN_INSIDE,
    PINCH_POOL,
    TIP_MARGIN,
    balanced_sets,
    edge_points,
    flatness,
    grow,
    keep_inside,
    pair_sets,
    pinch_pairs,
    principal_axis,
)
from .sufficient import is_force_closure_sufficient
from .surface import ReachFilter, sample_contacts
from .task import finger_limited_reach
from .wrenches import edge_wrenches

if TYPE_CHECKING:
    import trimesh

__all__ = ["pinch_grasp", "task_directions", "balance", "SHAKE", "TORQUE", "SCORE_EDGES",
           "PINCH_SETS", "BALANCED_SETS", "BALANCE_MAX", "PINCH_CERTIFY", "SCORE_SLACK",
           "LIMITED_SETS"]

#: pyramid edges per contact in the ranking hull (a subset of the cone's edges).
SCORE_EDGES = 4
#: shake acceleration (in g) added to the weight along each axis in the gravity score.
SHAKE = 0.5
#: moment (per unit weight and part radius) the gravity score also asks for about each axis:
#: the shake's angular acceleration and a weight a little off the centroid.
TORQUE = 0.3
#: two-pair sets scored by one hull each, and certified at most, in the pinch search.
PINCH_SETS = 16
BALANCED_SETS = 24
#: candidate sets whose equal unit squeezes leave a net wrench above this are dropped when
#: others are below it (an unbalanced grasp pushes the part until the fingers give way).
BALANCE_MAX = 0.2
PINCH_CERTIFY = 8
#: with gravity, the sets with the best hull scores re-ranked by the finger-limited task reach
#: (:func:`.task.finger_limited_reach`, one small linear program each).
LIMITED_SETS = 24
#: sets scoring within this fraction of the best count as equally good (the widest wins).
SCORE_SLACK = 0.15
#: extra surface samples of the part for the flatness of the contacts' patches.
FLAT_CLOUD = 1500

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


def task_directions(g_hat: np.ndarray) -> np.ndarray:
    """(7, 6) float: the wrenches the contacts must produce against the weight at the centre.

    ``(-g_hat, 0)`` (hold the weight), then ``(-g_hat + SHAKE u, 0)`` for ``u`` = +-x, +-y, +-z
    (the weight plus a shake of ``SHAKE`` g along each axis).
    """
    dirs = np.zeros((7, 6))
    dirs[:, :3] = -g_hat
    dirs[1:, :3] += SHAKE * np.vstack([np.eye(3), -np.eye(3)])
    return dirs


def pinch_grasp(mesh: trimesh.Trimesh, face_ids: np.ndarray, tri: np.ndarray, fn: np.ndarray,
                fingers: int, mu: float, edges: int, center: np.ndarray, scale: float,
                g_hat: np.ndarray | None, spacing: float, radius: float | None,
                reach: ReachFilter | None, rng: np.random.Generator,
                ) -> tuple[float, np.ndarray, np.ndarray, np.ndarray] | None:
    """The best certified set of opposing pinch pairs spread along the part's long axis.

    Candidates from :mod:`.pinch`: the ``PINCH_SETS`` widest two-pinch sets and the
    ``BALANCED_SETS`` best balanced endpoint sets. Each is scored by one hull: the reaches
    along the gravity task directions plus moments of ``TORQUE`` about each axis (or epsilon
    without gravity), the score being the mean of their minimum and their average (the twist
    about a straight handle limits every set alike; the average then rewards the moment arm).
    Sets within ``SCORE_SLACK`` of the best score go first, widest along the long axis first
    (the moment arm against torques the task directions underestimate), then the rest by
    score; the first whose contacts a fingertip reaches on the exact surface
    (:meth:`.surface.ReachFilter.exact`) and that the sufficient test certifies (at most
    ``PINCH_CERTIFY`` tried) wins.

    Returns
    -------
    (quality, (n, 3) contacts, (n, 3) normals, (n,) rows of ``face_ids``) or None
    """
    pts, nrm, rows = sample_contacts(tri, fn, PINCH_POOL, rng)
    if reach is not None:
        ok = reach(pts, nrm)
        pts, nrm, rows = pts[ok], nrm[ok], rows[ok]
    mean, axis = principal_axis(tri)
    t = (tri.reshape(-1, 3) - mean) @ axis
    span = (float(t.min()), float(t.max()))
    for edges_of in ((True,), (False,), ()):
        near = edge_points(mesh, face_ids, spacing / 4, *edges_of) if edges_of else np.zeros((0, 3))
        inside = keep_inside(pts, axis, mean, span, near, spacing / 2)
        if np.count_nonzero(inside) >= MIN_INSIDE * len(pts):
            break
    cloud, cloud_n, _ = sample_contacts(tri, fn, FLAT_CLOUD, rng)
    pts, nrm, rows = pts[inside], nrm[inside], rows[inside]
    if radius is None:
        tips, gap = pts, spacing
    else:
        tips, gap = pts + radius * nrm, 2.0 * radius * (1.0 + TIP_MARGIN)
    flat = flatness(pts, nrm, np.vstack([cloud, pts]), np.vstack([cloud_n, nrm]),
                    FLAT_RADIUS * spacing / 2)
    # a pinch's two tips face each other across the part: they only must not overlap
    pairs, _ = pinch_pairs(pts, nrm, tips, mu, gap / (1.0 + TIP_MARGIN), flat=flat)
    dirs = None
    if g_hat is not None:
        moments = np.zeros((6, 6))
        moments[:, :3] = -g_hat
        moments[:, 3:] = TORQUE * np.vstack([np.eye(3), -np.eye(3)])
        dirs = np.vstack([task_directions(g_hat), moments])
    sets = [quad if fingers == 4 else grow(tips, quad, pairs, fingers, gap)
            for quad in pair_sets(pts, tips, pairs, axis, gap, PINCH_SETS)]
    sets += list(balanced_sets(pts, nrm, tips, pairs, fingers, gap, center, scale,
                               BALANCED_SETS, rng))
    sets = [idx for idx in sets if idx is not None]
    if not sets:
        return None
    off = np.array([np.linalg.norm(balance(pts[idx[:-1]], nrm[idx[:-1]], pts[idx[-1:]],
                                            nrm[idx[-1:]], center, scale)) for idx in sets])
    if np.any(off <= BALANCE_MAX):  # equal squeezes that nearly balance, if there are any
        sets = [idx for idx, o in zip(sets, off, strict=True) if o <= BALANCE_MAX]
    scored = []
    for idx in sets:
        reaches = _reaches(pts[idx], nrm[idx], mu, edges, center, scale, dirs)
        if reaches is not None:
            score = 0.5 * (float(reaches.min()) + float(reaches.mean()))
            scored.append((score, float(reaches[:7].min()) if dirs is not None
                           else float(reaches.min()), idx))
    if not scored:
        return None
    if g_hat is not None:  # rank by the load held with a force limit per finger (module .task)
        scored.sort(key=lambda sc: -sc[0])
        forces = task_directions(g_hat)
        scored = [(load, load, idx) for load, idx in
                  ((finger_limited_reach(pts[idx], nrm[idx], mu, edges, center, scale, forces),
                    idx) for _, _, idx in scored[:LIMITED_SETS])]
    # scores within SCORE_SLACK of the best are as good: the widest along the axis goes first
    top = max(sc[0] for sc in scored)
    scored.sort(key=lambda sc: (sc[0] < (1.0 - SCORE_SLACK) * top,
                                -float(np.ptp(pts[sc[2]] @ axis)), -sc[0]))
    exact: dict[int, bool] = {}  # sample -> reached on the exact surface (a few per set)
    for _, quality, idx in scored[:PINCH_CERTIFY]:
        if reach is not None:
            todo = [int(i) for i in idx if int(i) not in exact]
            if todo:
                exact.update(zip(todo, reach.exact(pts[todo], nrm[todo]).tolist(), strict=True))
            if not all(exact[int(i)] for i in idx):
                continue
        if is_force_closure_sufficient(pts[idx], nrm[idx], mu, edges=edges, center=center,
                                       scale=scale):
            return quality, pts[idx], nrm[idx], rows[idx]
    return None


def _reaches(points: np.ndarray, normals: np.ndarray, mu: float, edges: int,
             center: np.ndarray, scale: float, dirs: np.ndarray | None) -> np.ndarray | None:
    """Reaches of the ``SCORE_EDGES`` hull along ``(d, 6)`` dirs (None: ``(1,)`` epsilon bound);
    None when the hull does not hold the origin."""
    sub = np.unique(np.arange(SCORE_EDGES) * edges // SCORE_EDGES)
    eq = hull_equations(edge_wrenches(points, normals, mu, edges, center, scale)[:, sub])
    if eq is None or not -np.max(eq[:, 6]) > HULL_TOL:
        return None
    return np.array([-np.max(eq[:, 6])]) if dirs is None else ray_exits(eq, dirs)
