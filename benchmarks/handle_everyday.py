"""Everyday objects built as CAD models are (``benchmarks.everyday``): does ``plan_grasp`` choose
the part a person grasps, and do all its contacts land on it?

For every kind, one ``plan_grasp(mesh, seed=0)`` with the default handle method. The chosen
part is the handle when the plan found a handle and most of the chosen part's area lies on
faces of the grasped solids; a contact is on the handle when its nearest face
(:func:`handlegrasp.geometry.closest_point`) lies on them. Each miss is put down to the first
stage that lost the handle: ``segmentation`` (no part lies mostly on the handle),
``fit/size`` (a handle part exists but has no score), ``no handle`` (the plan judged that no
part is a handle), ``choice`` (another part won), ``grasp`` (the handle was chosen, not all
contacts are on it), ``plan failed`` (``plan_grasp`` raised).

A measuring set only: not trained on, not tuned to. The 16 kinds marked ``probe`` are the
session-7 probe's (exp/s7/everyday.py). Optional variants (``benchmarks.everyday.variants``)
tell a kind's outcome from luck: the same surface in small triangles (``--fine``), the same
mesh in other face and vertex orders (``--shuffle``), other proportions (``--stretch``). Two
other builds hold the kinds as real model sets do: ``--assembled``, each solid its own closed
shell pushed into the others and never fused (as modelled sets hold them; a contact inside
another shell is buried, not on the handle), and ``--coarse F``, every primitive with about
1/F of its sections (a low-poly game asset); both together add the low-poly assemblies. Each
build is its own table, against the fused one; the other variants stay on the fused build.

    python -m benchmarks.handle_everyday [--kinds NAME ...] [--seed N] [--fine SHARE]
        [--method paper|thin-part|geometric] [--stretch N] [--shuffle N] [--assembled]
        [--coarse F [F ...]]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import numpy as np

from benchmarks.everyday.measure import STAGES, measure_one
from benchmarks.everyday.objects import KINDS, assemble, build
from benchmarks.everyday.shapes import FULL, Detail
from benchmarks.everyday.variants import (
    STRETCH,
    flips,
    shuffle_records,
    stretch_records,
    summary_table,
    variant_table,
)
from handlegrasp.methods import HANDLE_METHODS

__all__ = ["STAGES", "measure", "tables", "everyday_section", "main"]


def measure(names: Sequence[str] | None = None, seed: int = 0,
            fine: float | None = None, method: str | None = None, detail: Detail = FULL,
            assembled: bool = False) -> list[dict]:
    """One record per kind (all of :data:`KINDS`, or those ``names``), in table order, built at
    ``detail`` (fused, or ``assembled`` of closed shells); with ``fine``, each mesh subdivided
    first to edges of at most ``fine`` of its bounding-box diagonal (the same surface in small
    triangles, as a remesher or a scan would give it)."""
    kinds = [k for k in KINDS if names is None or k.name in names]
    make = assemble if assembled else build
    objects = (make(k, detail) for k in kinds)
    if fine is not None:
        objects = (o.subdivided(fine * float(np.linalg.norm(o.mesh.extents))) for o in objects)
    return [measure_one(o, seed, method) for o in objects]


def _yes(flag: bool) -> str:
    return "yes" if flag else "**no**"


def tables(records: Sequence[dict]) -> list[str]:
    """Markdown lines: the per-object table with its summary row, the stage counts, and each
    miss's chosen part against the best handle part."""
    lines = ["| object | grasped part | faces | parts | chosen | contacts on handle | strategy "
             "| no handle | stage | seconds |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in records:
        lines.append(f"| {r['name']} | {r['grasped']} | {r['faces']} | {r['parts']} | "
                     f"{_yes(r['chose'])} | {_yes(r['contacts'])} ({100 * r['contact_share']:.0f}%)"
                     f" | {r['strategy']} | {'**yes**' if r['no_handle'] else 'no'} | "
                     f"{r['stage']} | {r['seconds']:.1f} |")
    n = len(records)
    chose, contacts = sum(r["chose"] for r in records), sum(r["contacts"] for r in records)
    lines.append(f"| **all** | | | | **{chose}/{n}** | **{contacts}/{n}** | | "
                 f"{sum(r['no_handle'] for r in records)}/{n} | "
                 f"{sum(r['stage'] == 'ok' for r in records)}/{n} ok | "
                 f"{float(np.median([r['seconds'] for r in records])) if n else 0:.1f} median |")
    counts = " | ".join(str(sum(r["stage"] == s for r in records)) for s in STAGES)
    lines += ["", "| " + " | ".join(STAGES) + " |", "|" + "---|" * len(STAGES), f"| {counts} |"]
    misses = [r for r in records if r["stage"] != "ok"]
    if misses:
        lines += ["", "Misses: the chosen part (for a plan with no handle, the top-scored part "
                  "too) against the best handle part (the part holding most handle area), "
                  "and every part's score.", "",
                  "| object | stage | chosen part | best handle part | scores |",
                  "|---|---|---|---|---|"]
        for r in misses:
            if r["stage"] == "plan failed":
                lines.append(f"| {r['name']} | plan failed | {r['error'][:120]} | | |")
                continue
            chosen = r["chosen_text"] + (f"; top-scored {r['top_text']}" if r["no_handle"]
                                         and r["top_text"] != r["chosen_text"] else "")
            if r["no_handle"]:
                chosen += f"; no handle: {r['no_handle_reason']}"
            lines.append(f"| {r['name']} | {r['stage']} | {chosen} | {r['best_text']} | "
                         f"{r['scores']} |")
        lines += ["", "Every part of each miss, and the plan's notes:", ""]
        for r in misses:
            lines += [f"- {r['name']} ({r['stage']}): " + "; ".join(r.get("parts_text", []))
                      + "".join(f"\n  - note: {n}" for n in r.get("notes", []))]
    return lines


def _build_name(coarse: int, assembled: bool) -> str:
    return (("assembled" if assembled else "fused")
            + (f", coarse {coarse}" if coarse > 1 else ""))


def everyday_section(names: Sequence[str] | None = None, seed: int = 0,
                     fine: float | None = None, method: str | None = None,
                     stretch: int = 0, shuffle: int = 0, assembled: bool = False,
                     coarse: Sequence[int] = ()) -> str:
    """The markdown section: per-object results, summary, stages, the misses in words; with
    ``fine``, the same again on the subdivided meshes and the objects whose stage changed;
    with ``assembled`` and each factor of ``coarse``, the same on those builds (both: also the
    low-poly assemblies), each against the fused one, and a summary of the builds."""
    start = time.perf_counter()
    fused = measure(names, seed, method=method)
    lines = ["## Everyday objects (benchmarks.everyday): chosen part and contacts"
             + (f" (handle method {method})" if method else ""), "",
             " ".join(__doc__.split("\n\n")[1].split()), "",
             "As fused (the union's own triangles, long slivers as a CAD export has them):", "",
             *tables(fused)]
    if fine is not None:
        subdivided = measure(names, seed, fine, method)
        lines += ["", f"The same surfaces subdivided to edges under {fine:g} of each object's "
                  "diagonal (small triangles, as a remesher or a scan gives them):", "",
                  *tables(subdivided), "", "Objects whose stage changed with the triangles:",
                  "", *flips(fused, subdivided)]
    if stretch > 0:
        stretched = stretch_records(names, stretch, seed)
        lines += ["", f"{stretch} other proportions of each kind (every axis scaled within "
                  f"{100 * STRETCH:.0f}% of 1):", "", *variant_table(stretched)]
    if shuffle > 0:
        lines += ["", f"{shuffle} other face and vertex orders of each mesh (the same "
                  "triangles):", "", *variant_table(shuffle_records(names, shuffle, seed))]
    builds = [(f, a) for f in (1, *coarse) for a in (False, True)
              if (f, a) != (1, False) and (assembled or not a)]
    runs = [("fused", fused)]
    for factor, shells in builds:
        name = _build_name(factor, shells)
        records = measure(names, seed, method=method, detail=Detail(factor), assembled=shells)
        what = ("each solid its own closed shell (minus the hollows), pushed into the others, "
                "not fused" if shells else "fused")
        if factor > 1:
            what += f", every primitive with about 1/{factor} of its sections (low-poly)"
        lines += ["", f"Build {name}: {what}:", "", *tables(records), "",
                  f"Objects whose stage differs from the fused build's ({name}):", "",
                  *flips(fused, records, ("fused", name))]
        runs.append((name, records))
    if len(runs) > 1:
        lines += ["", "The builds side by side:", "", *summary_table(runs)]
    n = len(fused) * (1 + (fine is not None) + stretch + shuffle + len(builds))
    lines += ["", f"{n} plans in {time.perf_counter() - start:.0f} s."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kinds", nargs="*", default=None, help="only these kinds")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fine", type=float, default=None, metavar="SHARE",
                        help="also plan on each mesh subdivided to edges under SHARE of its "
                             "diagonal (e.g. 0.02)")
    parser.add_argument("--method", default=None, choices=HANDLE_METHODS,
                        help="handle method (default: plan_grasp's)")
    parser.add_argument("--stretch", type=int, default=0, metavar="N",
                        help="also N other proportions of each kind (axes scaled within "
                             f"{100 * STRETCH:.0f}%% of 1)")
    parser.add_argument("--shuffle", type=int, default=0, metavar="N",
                        help="also N other face and vertex orders of each mesh")
    parser.add_argument("--assembled", action="store_true",
                        help="also each kind as an assembly of closed shells, not fused")
    parser.add_argument("--coarse", type=int, nargs="+", default=[], metavar="F",
                        help="also each kind low-poly, every primitive with about 1/F of its "
                             "sections (F >= 2; with --assembled, the assemblies too)")
    args = parser.parse_args(argv)
    if any(f < 2 for f in args.coarse):
        parser.error(f"--coarse factors must be integers >= 2, got {args.coarse}")
    print(everyday_section(args.kinds, args.seed, args.fine, args.method, args.stretch,
                           args.shuffle, args.assembled, tuple(dict.fromkeys(args.coarse))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
