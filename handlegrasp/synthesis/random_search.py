"""The random search: sampled seeds, and the n-th finger that closes them (paper section V.B).

Each try samples ``pool`` contacts on the part (area-weighted, outward face normals), drops
those a fingertip cannot reach, picks ``n - 1`` well-spread seeds (an antipodal pair, then
farthest points: :func:`.contacts.spread_seeds`) and asks
:func:`handlegrasp.forceclosure.closing_candidates` which of the other samples close the grasp
as the n-th finger: one batched call per try, every True carrying a Proposition 3 certificate.
The closing grasps are ranked by a cheap balance proxy
(:func:`handlegrasp.forceclosure.quality.balance`), the few best kept only when a fingertip
reaches each of their contacts on the exact surface (:meth:`.contacts.ReachFilter.exact`), and
the best ``evaluate`` are proposed, scored by :func:`.generators.score`. With gravity, odd
tries start their antipodal pair at a contact whose force pushes up (a finger under the part),
so pinches across gravity are among the candidates.

With a constraint (``Problem.on``, ``count_on = k``: a braced grasp's handle inside the whole
object), each try samples ``pool`` contacts on the handle and ``pool`` on the rest apart (a
small handle gets as many samples as the body), and the final n-contact set has exactly ``k``
on the handle: the seeds keep ``k`` there and the n-th finger is looked for off it, or they keep
``k - 1`` and it is looked for on it (alternating every two tries, so that both come with and
without a finger under the part; ``k = n`` only the second, as the seeds must stay off the
handle then for none). The certificate, the reach filters and the ranking are the same.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.forceclosure import closing_candidates
from handlegrasp.forceclosure.quality import balance

from .contacts import sample_contacts, spread_seeds
from .generators import Candidate, Proposal, score

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["RandomSearch"]


class RandomSearch:
    """The random n-th-finger search as a candidate generator."""

    name = "random"

    def propose(self, problem: Problem, rng: np.random.Generator) -> Proposal:
        """The ``evaluate`` most balanced reached closing grasps of up to ``budget`` tries."""
        cfg, fingers, mu, edges = problem.config, problem.fingers, problem.mu, problem.edges
        c, scale, g_hat, reach = problem.center, problem.scale, problem.gravity, problem.reach
        spacing = problem.spacing
        under_cos = np.cos(cfg.under_angle)
        found: list[tuple[float, int, np.ndarray]] = []  # (proxy, pool, (n,) rows in the pool)
        pools: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        closing = unreachable = inexact = unspread = tries = hits = 0
        balanced = False
        for tries in range(1, cfg.budget + 1):
            pts, nrm, rows = _samples(problem, rng)
            if reach is not None:
                ok = reach(pts, nrm)
                unreachable += int(np.count_nonzero(~ok))
                pts, nrm, rows = pts[ok], nrm[ok], rows[ok]
            mine = None if problem.on is None else problem.on[rows]
            closer_on = _closer_on(problem, tries)
            quota = problem.count_on - int(closer_on)
            allowed = np.ones(len(pts), dtype=bool) if mine is None else \
                (mine & (quota > 0)) | (~mine & (quota < fingers - 1))  # a side with room
            first = None
            if g_hat is not None and tries % 2 == 1:  # start under the part on odd tries
                under = np.flatnonzero((nrm @ g_hat >= under_cos) & allowed)
                if under.size:
                    first = int(under[rng.integers(under.size)])
            seeds = spread_seeds(pts, nrm, fingers - 1, spacing, rng, first=first,
                                 within=mine, quota=quota)
            if seeds is None:
                unspread += 1
                continue
            gap = np.min(np.linalg.norm(pts[:, None] - pts[seeds][None], axis=2), axis=1)
            far = gap >= spacing
            rest = np.flatnonzero(far if mine is None else far & (mine == closer_on))
            ok = closing_candidates(pts[seeds], nrm[seeds], pts[rest], nrm[rest], mu,
                                    edges=edges, center=c, scale=scale)
            closers = rest[ok]
            if closers.size == 0:
                continue
            closing += closers.size
            proxy = balance(pts[seeds], nrm[seeds], pts[closers], nrm[closers], c, scale)
            keep = np.argsort(proxy)[:2 * cfg.per_try]  # most balanced first
            if reach is not None:  # the few contacts kept must be reached on the exact surface
                near = reach.exact(np.vstack([pts[seeds], pts[closers[keep]]]),
                                   np.vstack([nrm[seeds], nrm[closers[keep]]]))
                keep = keep[near[fingers - 1:]] if near[:fingers - 1].all() else keep[:0]
                inexact += int(np.count_nonzero(~near))
            if keep.size == 0:
                continue
            hits += 1
            pools.append((pts, nrm, rows))
            for j in keep[:cfg.per_try]:
                found.append((float(proxy[j]), len(pools) - 1,
                              np.concatenate([seeds, [closers[j]]])))
            balanced = balanced or bool(proxy[keep[0]] <= cfg.balance_max)
            if (hits >= cfg.enough and balanced) or hits >= cfg.max_hits:
                break
        if not found:
            return Proposal((), tries, closing, _why(problem, tries, closing, inexact, unspread,
                                                     unreachable))
        if balanced:  # equal squeezes that nearly balance, if there are any (as in the pinch)
            found = [f for f in found if f[0] <= cfg.balance_max]
        candidates = []
        for _, pool, idx in sorted(found, key=lambda f: f[0])[:cfg.evaluate]:
            pts, nrm, rows = pools[pool]
            candidates.append(Candidate(pts[idx], nrm[idx], rows[idx],
                                        float(score(pts[idx], nrm[idx], problem))))
        return Proposal(tuple(candidates), tries, closing)


def _samples(problem: Problem, rng: np.random.Generator,
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One try's contact samples: ``(s, 3)`` points, ``(s, 3)`` unit normals and ``(s,)`` rows of
    ``problem.face_ids``; ``pool`` over the part, or with a constraint ``pool`` on ``on`` and
    ``pool`` on the rest (none there when ``on`` covers the part)."""
    tri, fn, pool = problem.triangles, problem.face_normals, problem.config.pool
    if problem.on is None:
        return sample_contacts(tri, fn, pool, rng)
    parts = []
    for side in (np.flatnonzero(problem.on), np.flatnonzero(~problem.on)):
        if side.size:
            pts, nrm, rows = sample_contacts(tri[side], fn[side], pool, rng)
            parts.append((pts, nrm, side[rows]))
    pts, nrm, rows = (np.concatenate(arrays) for arrays in zip(*parts, strict=True))
    return pts, nrm, rows


def _closer_on(problem: Problem, tries: int) -> bool:
    """Whether try ``tries`` (from 1) looks for the n-th finger on ``on`` (its seeds then keep
    ``count_on - 1`` contacts there, else ``count_on``): always when ``count_on`` is every
    finger, else on tries 3-4, 7-8, ... (False without a constraint)."""
    if problem.on is None:
        return False
    return problem.count_on == problem.fingers or (tries - 1) // 2 % 2 == 1


def _why(problem: Problem, tries: int, closing: int, inexact: int, unspread: int,
         unreachable: int) -> str:
    """What the random search tried, when nothing closed."""
    fingers, mu, edges = problem.fingers, problem.mu, problem.edges
    pool, m = problem.config.pool, len(problem.face_ids)
    where = f"on {m} faces in {tries} tries of {pool} samples"
    if problem.on is not None:
        inside = int(problem.on.sum())
        where = (f"with {problem.count_on} of them on the {inside} faces of `on`, {where} "
                 f"on those faces and {pool} on the other {m - inside}")
    return (f"no force-closure grasp of {fingers} fingers (mu={mu}, {edges} cone edges) "
            f"{where}: "
            f"{tries - unspread} seed sets tested, "
            + (f"{closing} closing n-th contacts found but none with every contact reached on "
               f"the exact surface ({inexact} contacts refused there)" if closing else
               "none closed (best epsilon seen 0: no certificate)")
            + f"; {unspread} tries could not spread {fingers - 1} seeds {problem.spacing:.3g} "
            f"apart; {unreachable} samples unreachable by the fingertip")
