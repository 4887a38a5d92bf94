"""Force-closure benchmark: speed of each test, the n-th finger search, soundness and recall.

Random grasps: contacts on random ellipsoids (axes 0.5-2), outward normals tilted off the
ellipsoid's by Gaussian noise (sigma 0.35 per component before renormalising), mu uniform in
{0.2, 0.4, 0.6, 0.8, 1.0}; configurations 4 x 8, 5 x 16 and 6 x 8 (contacts x cone edges).

1. Per test: mean time of ``is_force_closure`` by method on the same grasps, and the
   sufficient test's recall against the LP there.
2. n-th finger: ``closing_candidates`` on 20,000 candidates for ``n - 1`` given contacts
   against the qhull test of each candidate's grasp, per candidate, in the same run (ratio).
3. Soundness: >= 100,000 grasps (given sets x candidates) through ``closing_candidates``, every
   k-th grasp also through ``is_force_closure(method="sufficient")``, against an exact LP:
   ``lp_test`` wherever the sufficient test said True (a false positive must be caught by the
   strict LP), the faster equivalent ``lp_feasible`` elsewhere (only recall depends on it,
   and its leniency at knife edges can only lower the recall reported). Recall by n and mu.

    .venv/bin/python -m benchmarks.forceclosure [--quick] [--soundness N] [--seed S] [--out F]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from benchmarks.publish import publish
from handlegrasp import forceclosure as fc
from handlegrasp.forceclosure.exact import hull_test, lp_feasible, lp_test
from handlegrasp.forceclosure.wrenches import contact_wrenches

CONFIGS = ((4, 8), (5, 16), (6, 8))
MUS = (0.2, 0.4, 0.6, 0.8, 1.0)
TARGETS = {"us_per_candidate": 5.0, "speedup": 500.0, "false_positives": 0, "recall": 0.90}
FULL = {"grasps": 60, "candidates": 20000, "hull_candidates": 60, "given_sets": 3,
        "soundness": 100_000, "per_set": 100, "sufficient_subset": 5000}
QUICK = {"grasps": 10, "candidates": 20000, "hull_candidates": 10, "given_sets": 1,
         "soundness": 2000, "per_set": 100, "sufficient_subset": 300}


def ellipsoid_contacts(n: int, rng: np.random.Generator, axes: np.ndarray | None = None,
                       ) -> tuple[np.ndarray, np.ndarray]:
    """``n`` random contacts ``(n, 3)`` and tilted outward unit normals on an ellipsoid."""
    axes = rng.uniform(0.5, 2.0, 3) if axes is None else axes
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    normals = d / axes
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals += rng.normal(scale=0.35, size=(n, 3))
    return d * axes, normals / np.linalg.norm(normals, axis=1, keepdims=True)


def _timed(fn, *args, **kwargs) -> tuple[object, float]:  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def methods_table(size: dict, rng: np.random.Generator) -> list[str]:
    """Section 1: mean time per test by method, same grasps."""
    rows = ["| contacts x edges | grasps | force-closure (LP) | sufficient ms | hull ms | "
            "LP ms | sufficient recall | sufficient false positives |",
            "|---|---|---|---|---|---|---|---|"]
    warm, _ = ellipsoid_contacts(4, rng)
    for method in ("sufficient", "hull", "lp"):  # imports and caches outside the timings
        fc.is_force_closure(warm, warm, 0.5, method=method)
    for n, e in CONFIGS:
        t = {"sufficient": 0.0, "hull": 0.0, "lp": 0.0}
        pos = hit = fp = 0
        for i in range(size["grasps"]):
            p, nrm = ellipsoid_contacts(n, rng)
            mu = MUS[i % len(MUS)]
            got = {}
            for method in t:
                got[method], dt = _timed(fc.is_force_closure, p, nrm, mu, edges=e, method=method)
                t[method] += dt
            assert got["hull"] == got["lp"] or not got["sufficient"], "hull/LP disagree"
            pos += got["lp"]
            hit += got["lp"] and got["sufficient"]
            fp += got["sufficient"] and not got["lp"]
        k = size["grasps"]
        rows.append(f"| {n} x {e} | {k} | {pos / k:.0%} | {1e3 * t['sufficient'] / k:.2f} | "
                    f"{1e3 * t['hull'] / k:.2f} | {1e3 * t['lp'] / k:.2f} | "
                    f"{hit / max(pos, 1):.1%} | {fp} |")
    return rows


def candidates_table(size: dict, rng: np.random.Generator) -> tuple[list[str], dict]:
    """Section 2: per-candidate time of closing_candidates vs qhull on the same candidates."""
    rows = ["| contacts x edges | candidates | closing | closing_candidates us/cand | "
            "qhull ms/cand | speedup | recall vs LP (sample) | false positives (sample) |",
            "|---|---|---|---|---|---|---|---|"]
    summary = {}
    k, q = size["candidates"], size["hull_candidates"]
    for n, e in CONFIGS:
        us, ms, closing, pos, hit, fp = [], [], 0, 0, 0, 0
        for _ in range(size["given_sets"]):
            axes = rng.uniform(0.5, 2.0, 3)
            p, nrm = ellipsoid_contacts(n - 1, rng, axes)
            cp, cn = ellipsoid_contacts(k, rng, axes)
            fc.closing_candidates(p, nrm, cp[:50], cn[:50], 0.5, edges=e)  # warm caches
            ok, dt = _timed(fc.closing_candidates, p, nrm, cp, cn, 0.5, edges=e)
            us.append(1e6 * dt / k)
            closing += int(ok.sum())
            t_hull = 0.0
            for j in range(q):
                w = contact_wrenches(np.vstack([p, cp[j]]), np.vstack([nrm, cn[j]]), 0.5,
                                     edges=e)
                exact, dt = _timed(hull_test, w)
                t_hull += dt
                pos += exact
                hit += exact and ok[j]
                fp += ok[j] and not lp_test(w)
            ms.append(1e3 * t_hull / q)
        u, m = float(np.median(us)), float(np.median(ms))
        summary[(n, e)] = (u, 1e3 * m / u)
        rows.append(f"| {n} x {e} | {k} x {size['given_sets']} | "
                    f"{closing / (k * size['given_sets']):.0%} | {u:.1f} | {m:.2f} | "
                    f"{1e3 * m / u:.0f}x | {hit / max(pos, 1):.1%} | {fp} |")
    return rows, summary


def soundness_table(size: dict, rng: np.random.Generator) -> tuple[list[str], dict]:
    """Section 3: closing_candidates (all) and is_force_closure (subset) against the LP."""
    per = size["per_set"]
    sets = size["soundness"] // per
    every = max(1, sets * per // max(size["sufficient_subset"], 1))  # grasps per full test
    counts: dict[tuple[str, int, float], list[int]] = {}  # (test, n, mu) -> pos hit fp all
    done = 0
    for s in range(sets):
        n, e = CONFIGS[s % len(CONFIGS)]
        mu = MUS[(s // len(CONFIGS)) % len(MUS)]
        axes = rng.uniform(0.5, 2.0, 3)
        p, nrm = ellipsoid_contacts(n - 1, rng, axes)
        cp, cn = ellipsoid_contacts(per, rng, axes)
        ok = fc.closing_candidates(p, nrm, cp, cn, mu, edges=e)
        for j in range(per):
            pts, nn = np.vstack([p, cp[j]]), np.vstack([nrm, cn[j]])
            w = contact_wrenches(pts, nn, mu, edges=e)
            tests = [("closing_candidates", bool(ok[j]))]
            if done % every == 0:  # spread over all (n, mu) cells
                tests.append(("is_force_closure", fc.is_force_closure(pts, nn, mu, edges=e)))
            any_true = any(v for _, v in tests)
            exact = lp_test(w) if any_true else lp_feasible(w)
            for name, v in tests:
                c = counts.setdefault((name, n, mu), [0, 0, 0, 0])
                c[0] += exact
                c[1] += exact and v
                c[2] += v and not exact
                c[3] += 1
            done += 1
    rows = ["| test | n | " + " | ".join(f"mu {m}" for m in MUS) + " | all | grasps | "
            "false positives |", "|---|---|" + "---|" * (len(MUS) + 3)]
    summary = {}
    for name in ("closing_candidates", "is_force_closure"):
        for n, _ in CONFIGS:
            cells, tot = [], [0, 0, 0, 0]
            for mu in MUS:
                c = counts.get((name, n, mu), [0, 0, 0, 0])
                tot = [a + b for a, b in zip(tot, c, strict=True)]
                cells.append(f"{c[1] / c[0]:.1%} ({c[0]})" if c[0] else "-")
            graded = sum(1 for key in counts if key[0] == name and key[1] == n)
            if not graded:
                continue
            recall = tot[1] / tot[0] if tot[0] else float("nan")
            summary[(name, n)] = (recall, tot[2])
            rows.append(f"| {name} | {n} | " + " | ".join(cells) +
                        f" | {recall:.1%} | {tot[3]} | {tot[2]} |")
    summary["grasps"] = done
    return rows, summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes for development")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--soundness", type=int, default=None,
                        help="grasps in the soundness run (default 100,000; quick 2,000)")
    parser.add_argument("--out", type=Path, default=Path("results/forceclosure.md"))
    args = parser.parse_args(argv)
    size = dict(QUICK if args.quick else FULL)
    if args.soundness is not None:
        size["soundness"] = args.soundness
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    lines = ["# Force-closure benchmark", "",
             f"seed {args.seed}{' (quick)' if args.quick else ''}; targets: "
             f"<= {TARGETS['us_per_candidate']} us per candidate, >= {TARGETS['speedup']:.0f}x "
             f"qhull per candidate, 0 false positives, recall >= {TARGETS['recall']:.0%}", "",
             "## Time per test (same grasps, mu cycling 0.2..1.0)", ""]
    lines += methods_table(size, rng)
    lines += ["", "## n-th finger search (mu 0.5)", ""]
    cand_rows, cand = candidates_table(size, rng)
    lines += cand_rows
    lines += ["", f"## Soundness and recall against the LP ({size['soundness']:,} grasps; "
              f"is_force_closure on about {size['sufficient_subset']:,} of them)",
              "", "cells: recall (force-closure grasps by the LP)", ""]
    sound_rows, sound = soundness_table(size, rng)
    lines += sound_rows
    fps = sum(v[1] for k, v in sound.items() if k != "grasps")
    worst = min(v[0] for k, v in sound.items() if k != "grasps" and np.isfinite(v[0]))
    fastest = min(v[0] for v in cand.values())
    lines += ["", f"false positives: {fps} (target 0); lowest recall {worst:.1%} (target "
              f">= {TARGETS['recall']:.0%}); closing_candidates {fastest:.1f} us/candidate at "
              f"best, speedups {', '.join(f'{v[1]:.0f}x' for v in cand.values())}; "
              f"wall {time.perf_counter() - t0:.0f} s", ""]
    publish("\n".join(lines), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
