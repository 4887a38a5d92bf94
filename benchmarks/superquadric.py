"""Superquadric recovery benchmark: accuracy and speed of ``handlegrasp.superquadric.fit``.

Random deformed superquadrics (fixed seed), 2,000 surface points each, five cases: clean,
0.5% and 1% Gaussian noise (sigma per coordinate, as a fraction of the bounding-box
diagonal), 10% of the points replaced by uniform outliers, 30% of the surface missing on one
side (the points beyond a random plane, as one camera would miss them); and, on a second
set of shapes, strongly bent thin tubes (handles) with 0.5% noise. Per case: median and
90th-percentile two-way Chamfer distance (point-to-plane, :func:`chamfer_distance`) over the
true bounding-box diagonal, median fit time (wall and CPU, best of 3 runs of each fit
as timeit does, to take out the other processes of a shared machine; the fit's matrices
are 15 x 15, so BLAS threads do not come into it), failures (exceptions).

Rows for the default fit (radial residual, soft-L1 loss) and the paper's Solina cost, plain
least squares as in Solina & Bajcsy and with the same soft-L1 loss, so that the effect of the
residual is seen apart from that of the loss.

Then open C- and U-shaped tubes (mug handles cut from their cup, :mod:`benchmarks.tubes`):
Chamfer distance between the points and the fit, and the fitted bend against the true one.

A last row fits the parts of real objects as the pipeline segments them (Princeton cups, YCB
handle objects; :mod:`benchmarks.superquadric_real`; skipped where the data is absent).

    python -m benchmarks.superquadric [--n N] [--seed S] [--no-real] [--out results/superquadric.md]
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import numpy as np

from benchmarks.publish import publish
from handlegrasp.superquadric import (
    FitConfig,
    Superquadric,
    bbox_diagonal,
    chamfer_distance,
    fit,
    max_curvature,
)

N_POINTS = 2000
EVAL_SAMPLES = 20000  # per surface for the Chamfer distance (floor ~0.003% of the diagonal)
TIMING_REPEATS = 3  # each fit is timed this many times and the fastest kept (as timeit does)
CASES = ("clean", "noise 0.5%", "noise 1%", "outliers 10%", "missing 30%")
HANDLE_CASE = "handles, noise 0.5%"  # separate shapes: strongly bent tubes (random_handle)
CONFIGS = {
    "radial + soft-L1 (default)": FitConfig(),
    "Solina, plain L2 (paper)": FitConfig(cost="solina", robust=None, arc_cost=None,
                                          refine_cost=None),
    "Solina + soft-L1": FitConfig(cost="solina", robust=0.04,  # Solina r ~ 2x distance here
                                  arc_cost=None, refine_cost=None),
}
TARGET = {"case": "noise 0.5%", "median": 0.01, "p90": 0.02, "ms": 20.0}


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix (from a random unit quaternion)."""
    w, x, y, z = (q := rng.normal(size=4)) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_superquadric(rng: np.random.Generator) -> Superquadric:
    """A random deformed part: each size in [0.1, 1] (rods, plates, blocks; the deformation
    axis need not be the long one), e1, e2 in [0.1, 1.9], tapering up to +-0.5, bend
    half-angle |k| a3 up to 1 rad (capped at 95% of the fold-over limit), random pose."""
    a = rng.uniform(0.1, 1.0, 3)
    e = rng.uniform(0.1, 1.9, 2)
    taper = rng.uniform(-0.5, 0.5, 2)
    alpha = rng.uniform(-np.pi, np.pi)
    k = min(rng.uniform(0.0, 1.0) / a[2], 0.95 * max_curvature(*a, *taper, alpha))
    return Superquadric.from_parts(
        a, e, taper, (k, alpha), random_rotation(rng), rng.uniform(-1, 1, 3)
    )


def random_handle(rng: np.random.Generator) -> Superquadric:
    """A random handle: a thin tube (radius 0.05-0.2, half-length 0.5-1) bent by a half-angle
    of 1.2-2.2 rad (a C of 140-250 degrees), little tapering, random pose."""
    a = np.r_[rng.uniform(0.05, 0.2, 2), rng.uniform(0.5, 1.0)]
    e = np.r_[rng.uniform(0.1, 1.0), rng.uniform(0.5, 1.0)]
    taper = rng.uniform(-0.2, 0.2, 2)
    alpha = rng.uniform(-np.pi, np.pi)
    k = min(rng.uniform(1.2, 2.2) / a[2], 0.95 * max_curvature(*a, *taper, alpha))
    return Superquadric.from_parts(
        a, e, taper, (k, alpha), random_rotation(rng), rng.uniform(-1, 1, 3)
    )


def make_points(sq: Superquadric, case: str, rng: np.random.Generator) -> np.ndarray:
    """(N_POINTS, 3) observed points of ``sq`` under ``case``."""
    diag = bbox_diagonal(sq)
    if case == "missing 30%":
        pts = sq.sample_surface(int(round(N_POINTS / 0.7)), rng)
        d = rng.normal(size=3)
        return pts[np.argsort(pts @ d)[:N_POINTS]]
    pts = sq.sample_surface(N_POINTS, rng)
    if case.startswith("noise"):
        sigma = float(case.split()[1].rstrip("%")) / 100.0
        pts = pts + rng.normal(scale=sigma * diag, size=pts.shape)
    elif case == "outliers 10%":
        n_out = N_POINTS // 10
        lo, hi = pts.min(0), pts.max(0)
        pad = 0.1 * (hi - lo)
        pts = pts.copy()
        pts[rng.choice(N_POINTS, n_out, replace=False)] = rng.uniform(
            lo - pad, hi + pad, (n_out, 3)
        )
    return pts


def run_case(
    shapes: list[Superquadric],
    clouds: list[np.ndarray],
    fitter: Callable[[np.ndarray], Superquadric],
) -> dict[str, float]:
    """Fit every cloud; relative Chamfer errors, fit times, failures."""
    errs, wall, cpu, failures = [], [], [], 0
    for truth, pts in zip(shapes, clouds, strict=True):
        try:
            got = fitter(pts)
        except Exception:  # noqa: BLE001 -- any exception on valid input is a failure
            failures += 1
            continue
        times = []
        for _ in range(TIMING_REPEATS):
            t0, c0 = time.perf_counter(), time.process_time()
            fitter(pts)
            times.append((time.perf_counter() - t0, time.process_time() - c0))
        wall.append(min(t[0] for t in times))
        cpu.append(min(t[1] for t in times))
        errs.append(chamfer_distance(got, truth, n=EVAL_SAMPLES, rng=0) / bbox_diagonal(truth))
    e = np.array(errs) if errs else np.array([np.nan])
    return {
        "median": float(np.median(e)),
        "p90": float(np.percentile(e, 90)),
        "ms": 1e3 * float(np.median(wall)) if wall else float("nan"),
        "cpu_ms": 1e3 * float(np.median(cpu)) if cpu else float("nan"),
        "failures": failures,
    }


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    ap.add_argument("--n", type=int, default=40, help="random shapes per case")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("results/superquadric.md"))
    ap.add_argument("--default-only", action="store_true", help="skip the Solina rows")
    ap.add_argument("--no-real", action="store_true", help="skip the real-parts row")
    args = ap.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    shapes = [random_superquadric(rng) for _ in range(args.n)]
    clouds = {c: [make_points(s, c, rng) for s in shapes] for c in CASES}
    handles = [random_handle(rng) for _ in range(args.n)]
    clouds[HANDLE_CASE] = [make_points(s, "noise 0.5%", rng) for s in handles]
    configs = dict(list(CONFIGS.items())[:1]) if args.default_only else CONFIGS
    floor = np.median(
        [chamfer_distance(s, s, n=EVAL_SAMPLES, rng=1) / bbox_diagonal(s) for s in shapes[:10]]
    )
    load_start = _load()
    lines = [
        "# Superquadric recovery",
        "",
        f"`python -m benchmarks.superquadric --n {args.n} --seed {args.seed}`: {args.n} random "
        "deformed superquadrics (sizes in [0.1, 1], e1, e2 in [0.1, 1.9], |kx|, |ky| <= 0.5, "
        f"bend half-angle <= 1 rad, random pose; and {args.n} handles: tubes of radius 0.05-0.2 "
        "bent by a half-angle of 1.2-2.2 rad), "
        f"{N_POINTS} points each. Chamfer: two-way mean "
        f"point-to-plane distance between the fitted and true surfaces ({EVAL_SAMPLES} samples "
        f"each) over the true bounding-box diagonal; its floor (a surface against itself) is "
        f"{100 * floor:.4f}%. Fit time: median over shapes of the best of {TIMING_REPEATS} runs "
        "of each fit; one thread. LOAD",
        "",
        "| cost | case | median Chamfer/diag | p90 Chamfer/diag | median fit ms (wall) "
        "| median fit ms (CPU) | failures |",
        "|---|---|---|---|---|---|---|",
    ]
    results: dict[tuple[str, str], dict[str, float]] = {}
    for name, cfg in configs.items():
        for case in (*CASES, HANDLE_CASE):
            truths = handles if case == HANDLE_CASE else shapes
            res = run_case(truths, clouds[case], lambda p, c=cfg: fit(p, rng=0, config=c))
            results[name, case] = res
            lines.append(
                f"| {name} | {case} | {100 * res['median']:.3f}% | {100 * res['p90']:.3f}% | "
                f"{res['ms']:.1f} | {res['cpu_ms']:.1f} | {res['failures']} |"
            )
            print(lines[-1], flush=True)
    lines[2] = lines[2].replace(
        "LOAD",
        f"1-min load average {load_start:.1f} at the start and {_load():.1f} at the end, on "
        f"{os.cpu_count()} cores (other processes slow the fit; the timing is an upper bound).",
    )
    best = results[next(iter(configs)), TARGET["case"]]
    met = best["median"] <= TARGET["median"] and best["p90"] <= TARGET["p90"]
    lines += [
        "",
        f"Targets ({TARGET['case']}, default fit): median <= 1% "
        f"and p90 <= 2%: {'met' if met else 'NOT met'}; median fit <= 20 ms: "
        f"{'met' if best['cpu_ms'] <= TARGET['ms'] else 'NOT met'} (CPU), "
        f"{'met' if best['ms'] <= TARGET['ms'] else 'NOT met'} (wall).",
        "",
        f"Default fit configuration: `{asdict(FitConfig())}`",
        "",
    ]
    from benchmarks.tubes import tubes_row

    lines += tubes_row(args.n, args.seed)
    if not args.no_real:
        from benchmarks.superquadric_real import real_parts_row

        lines += real_parts_row(args.seed)
    text = "\n".join(lines)
    publish(text, args.out)
    return text


if __name__ == "__main__":
    main()
