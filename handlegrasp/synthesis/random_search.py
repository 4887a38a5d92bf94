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
        spacing, tri, fn = problem.spacing, problem.triangles, problem.face_normals
        under_cos = np.cos(cfg.under_angle)
        found: list[tuple[float, int, np.ndarray]] = []  # (proxy, pool, (n,) rows in the pool)
        pools: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        closing = unreachable = inexact = unspread = tries = hits = 0
        balanced = False
        for tries in range(1, cfg.budget + 1):
            pts, nrm, rows = sample_contacts(tri, fn, cfg.pool, rng)
            if reach is not None:
                ok = reach(pts, nrm)
                unreachable += int(np.count_nonzero(~ok))
                pts, nrm, rows = pts[ok], nrm[ok], rows[ok]
            first = None
            if g_hat is not None and tries % 2 == 1:  # start under the part on odd tries
                under = np.flatnonzero(nrm @ g_hat >= under_cos)
                if under.size:
                    first = int(under[rng.integers(under.size)])
            seeds = spread_seeds(pts, nrm, fingers - 1, spacing, rng, first=first)
            if seeds is None:
                unspread += 1
                continue
            gap = np.min(np.linalg.norm(pts[:, None] - pts[seeds][None], axis=2), axis=1)
            rest = np.flatnonzero(gap >= spacing)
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


def _why(problem: Problem, tries: int, closing: int, inexact: int, unspread: int,
         unreachable: int) -> str:
    """What the random search tried, when nothing closed."""
    fingers, mu, edges = problem.fingers, problem.mu, problem.edges
    return (f"no force-closure grasp of {fingers} fingers (mu={mu}, {edges} cone edges) on "
            f"{len(problem.face_ids)} faces in {tries} tries of {problem.config.pool} samples: "
            f"{tries - unspread} seed sets tested, "
            + (f"{closing} closing n-th contacts found but none with every contact reached on "
               f"the exact surface ({inexact} contacts refused there)" if closing else
               "none closed (best epsilon seen 0: no certificate)")
            + f"; {unspread} tries could not spread {fingers - 1} seeds {problem.spacing:.3g} "
            f"apart; {unreachable} samples unreachable by the fingertip")
