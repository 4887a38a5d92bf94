"""n-finger force-closure grasp synthesis on a part of a mesh (paper section V.B).

First, the structured search of :func:`.robust.pinch_grasp`: sets of opposing pinch pairs on
the part (spread along its long axis, or staggered), whose equal squeezes balance, away from
the part's ends and edges, scored against the weight, shake and moments at ``center`` and
certified by the sufficient test. Only when none certifies does the random search run:

Each try samples ``POOL`` contacts on the part (area-weighted, outward face normals), drops
those a fingertip cannot reach, picks ``n - 1`` well-spread seeds (an antipodal pair, then
farthest points: :func:`.surface.spread_seeds`) and asks :func:`.candidates.closing_candidates`
which of the other samples close the grasp as the n-th finger: one batched call per try, every
True carrying a Proposition 3 certificate. The closing grasps are ranked by a cheap balance
proxy, the few best kept only when a fingertip reaches each of their contacts on the exact
surface (:meth:`.surface.ReachFilter.exact`), and the best ``EVALUATE`` are scored: without
gravity by one small convex hull each (``SCORE_EDGES`` edges per pyramid: a lower bound of the
full epsilon, several times cheaper in 6-D), with gravity by one small linear program each.

The rule that picks the grasp (documented, deterministic for a given ``rng`` state):

* without gravity: the largest Ferrari-Canny L1 epsilon (its lower bound, as above; moments
  about ``center``, divided by the part's radius about ``center``);
* with ``gravity``: every force-closure grasp resists the weight *if squeezed hard enough*, so
  what matters physically is how hard: the score is the largest weight (plus a shake of
  ``SHAKE`` g along each axis) held when no finger pushes with a normal force above one, the
  weight acting at ``center`` (the object's centroid): :func:`.task.finger_limited_reach`
  along the task wrenches ``(-g_hat + SHAKE u, 0)``, which does not depend on the length
  scale. Half of the tries start their antipodal pair at a contact whose force pushes up (a
  finger under the part), so pinches across gravity are among the candidates.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.errors import GraspError

from ._search import closing_candidates
from .cones import check_edges, check_mu
from .exact import HULL_TOL, hull_epsilon, hull_equations
from .robust import BALANCE_MAX, SCORE_EDGES, SHAKE, balance, pinch_grasp, task_directions
from .surface import ReachFilter, check_synthesis, sample_contacts, spread_seeds
from .task import finger_limited_reach
from .wrenches import edge_wrenches

if TYPE_CHECKING:
    import trimesh

__all__ = ["Grasp", "synthesize", "task_directions", "BUDGET", "POOL", "EVALUATE", "SHAKE",
           "MIN_SPACING"]

#: default number of tries (seed sets), each with a fresh pool of samples.
BUDGET = 24
#: contact samples per try.
POOL = 300
#: stop once this many tries found closing grasps (more only polish the score) and one of them
#: is balanced (``BALANCE_MAX``), or once ``MAX_HITS`` tries found some.
ENOUGH = 2
MAX_HITS = 8
#: closing grasps kept per try for the exact score, and scored exactly in total.
PER_TRY = 3
EVALUATE = 4
#: least distance between contacts without a fingertip radius, as a fraction of the part's
#: bounding-box diagonal (two fingers never share a spot).
MIN_SPACING = 0.05
#: a finger counts as "under the part" when its force points within 45 degrees of up.
_UNDER_COS = np.cos(np.pi / 4)


@dataclass(frozen=True, eq=False)
class Grasp:
    """A certified force-closure grasp; unpacks as ``contacts, normals = grasp``.

    Attributes
    ----------
    contacts : (n, 3) float
        Contact points, in the mesh's coordinates.
    normals : (n, 3) float
        Outward unit normals there.
    faces : (n,) int
        Mesh face of each contact.
    quality : float
        The score the grasp was chosen by (module docstring): without gravity a lower bound of
        ``epsilon`` (``SCORE_EDGES`` edges per pyramid), else the task reach (the largest
        weight plus shake held with a normal force of at most one per finger).
    gravity : bool
        Whether ``quality`` is the gravity score.
    tries : int
        Tries (seed sets) of the random search used; 0 when the pinch search found the grasp.
    closing : int
        Closing n-th contacts found over all tries (1 for a pinch grasp).
    mu, edges, center, scale
        The friction model and the moment reference and length the qualities use.
    """

    contacts: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    quality: float
    gravity: bool
    tries: int
    closing: int
    mu: float
    edges: int
    center: np.ndarray
    scale: float

    @cached_property
    def epsilon(self) -> float:
        """Ferrari-Canny L1 epsilon with the full pyramids (one convex hull, on first use)."""
        return hull_epsilon(edge_wrenches(self.contacts, self.normals, self.mu, self.edges,
                                          self.center, self.scale))

    def __iter__(self):  # type: ignore[no-untyped-def]
        yield self.contacts
        yield self.normals

    def __len__(self) -> int:
        return 2

    def __getitem__(self, index: int) -> np.ndarray:
        return (self.contacts, self.normals)[index]


def synthesize(mesh: trimesh.Trimesh, faces: object, fingers: int, mu: float,
               rng: np.random.Generator, *, gravity: object = None, center: object = None,
               edges: int = 8, fingertip_radius: float | None = None,
               budget: int = BUDGET) -> Grasp:
    """A force-closure grasp of ``fingers`` contacts on the given faces of ``mesh``.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The whole object (outward normals); other parts matter for fingertip reach.
    faces : (m,) int
        The part's faces.
    fingers : int, >= 4
    mu : float, > 0
    rng : np.random.Generator
        All randomness; the same state gives the same grasp.
    gravity : (3,) float or None
        Direction of gravity in the mesh's coordinates; switches to the gravity score.
    center : (3,) float or None
        The object's centroid (moment reference; where the weight acts); None: ``mesh.centroid``.
    edges : int
        Friction pyramid sides.
    fingertip_radius : float or None
        Fingertips are kept ``2 r`` apart and only touch where a ball of radius ``r`` fits.
    budget : int
        Most tries.

    Returns
    -------
    Grasp

    Raises
    ------
    InputError
        Bad arguments (fingers < 4, mu <= 0, faces out of range, zero gravity...).
    GraspError
        Nothing closed within the budget; the message says what was tried.
    """
    tri, fn, face_ids, c, g_hat, radius, budget = check_synthesis(
        mesh, faces, fingers, mu, rng, gravity, center, fingertip_radius, budget)
    mu, edges = check_mu(mu), check_edges(edges)
    part_vertices = tri.reshape(-1, 3)
    scale = float(np.max(np.linalg.norm(part_vertices - c, axis=1))) or 1.0
    diagonal = float(np.linalg.norm(np.ptp(part_vertices, axis=0)))
    spacing = 2.0 * radius if radius is not None else MIN_SPACING * diagonal
    reach = ReachFilter(mesh, radius, rng) if radius is not None else None
    pinch = pinch_grasp(mesh, face_ids, tri, fn, fingers, mu, edges, c, scale, g_hat, spacing,
                        radius, reach, rng)
    if pinch is not None:
        quality, contacts, normals, hit_faces = pinch
        return Grasp(contacts, normals, face_ids[hit_faces], quality, g_hat is not None, 0, 1,
                     mu, edges, c, scale)
    found: list[tuple[float, int, np.ndarray]] = []  # (proxy, pool, (n,) rows in that pool)
    pools: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    closing = unreachable = inexact = unspread = tries = hits = 0
    balanced = False
    for tries in range(1, budget + 1):
        pts, nrm, rows = sample_contacts(tri, fn, POOL, rng)
        if reach is not None:
            ok = reach(pts, nrm)
            unreachable += int(np.count_nonzero(~ok))
            pts, nrm, rows = pts[ok], nrm[ok], rows[ok]
        first = None
        if g_hat is not None and tries % 2 == 1:  # start under the part on odd tries
            under = np.flatnonzero(nrm @ g_hat >= _UNDER_COS)
            if under.size:
                first = int(under[rng.integers(under.size)])
        seeds = spread_seeds(pts, nrm, fingers - 1, spacing, rng, first=first)
        if seeds is None:
            unspread += 1
            continue
        gap = np.min(np.linalg.norm(pts[:, None] - pts[seeds][None], axis=2), axis=1)
        rest = np.flatnonzero(gap >= spacing)
        ok = closing_candidates(pts[seeds], nrm[seeds], pts[rest], nrm[rest], mu, edges=edges,
                                center=c, scale=scale)
        closers = rest[ok]
        if closers.size == 0:
            continue
        closing += closers.size
        proxy = balance(pts[seeds], nrm[seeds], pts[closers], nrm[closers], c, scale)
        keep = np.argsort(proxy)[:2 * PER_TRY]  # most balanced first
        if reach is not None:  # the few contacts kept must also be reached on the exact surface
            near = reach.exact(np.vstack([pts[seeds], pts[closers[keep]]]),
                               np.vstack([nrm[seeds], nrm[closers[keep]]]))
            keep = keep[near[fingers - 1:]] if near[:fingers - 1].all() else keep[:0]
            inexact += int(np.count_nonzero(~near))
        if keep.size == 0:
            continue
        hits += 1
        pools.append((pts, nrm, rows))
        for j in keep[:PER_TRY]:
            found.append((float(proxy[j]), len(pools) - 1,
                          np.concatenate([seeds, [closers[j]]])))
        balanced = balanced or bool(proxy[keep[0]] <= BALANCE_MAX)
        if (hits >= ENOUGH and balanced) or hits >= MAX_HITS:
            break
    if not found:
        raise GraspError(
            f"no force-closure grasp of {fingers} fingers (mu={mu}, {edges} cone edges) on "
            f"{len(face_ids)} faces in {tries} tries of {POOL} samples: "
            f"{tries - unspread} seed sets tested, "
            + (f"{closing} closing n-th contacts found but none with every contact reached on "
               f"the exact surface ({inexact} contacts refused there)" if closing else
               "none closed (best epsilon seen 0: no certificate)")
            + f"; {unspread} tries could not spread {fingers - 1} seeds {spacing:.3g} apart; "
            f"{unreachable} samples unreachable by the fingertip")
    best = None
    if balanced:  # equal squeezes that nearly balance, if there are any (as in the pinch search)
        found = [f for f in found if f[0] <= BALANCE_MAX]
    for _, pool, idx in sorted(found, key=lambda f: f[0])[:EVALUATE]:
        pts, nrm, rows = pools[pool]
        quality = _score(pts[idx], nrm[idx], mu, edges, c, scale, g_hat)
        if best is None or quality > best[0]:
            best = (quality, pts[idx], nrm[idx], face_ids[rows[idx]])
    quality, contacts, normals, hit_faces = best
    return Grasp(contacts, normals, hit_faces, float(quality), g_hat is not None, tries, closing,
                 mu, edges, c, scale)


def _score(points: np.ndarray, normals: np.ndarray, mu: float, edges: int, center: np.ndarray,
           scale: float, g_hat: np.ndarray | None) -> float:
    """Lower bound of a grasp's epsilon from one hull, or with gravity its finger-limited task
    reach (0 when even the hull test fails).

    The hull is that of a ``SCORE_EDGES``-edge subset of each pyramid: it lies inside the full
    hull, so its facet distances bound the full ones from below, at a fraction of qhull's cost
    in 6-D (the facet count grows fast with the number of wrenches).
    """
    sub = np.unique(np.arange(SCORE_EDGES) * edges // SCORE_EDGES)
    eq = hull_equations(edge_wrenches(points, normals, mu, edges, center, scale)[:, sub])
    if eq is None or not -np.max(eq[:, 6]) > HULL_TOL:
        return 0.0
    if g_hat is None:
        return float(-np.max(eq[:, 6]))
    return finger_limited_reach(points, normals, mu, edges, center, scale, task_directions(g_hat))
