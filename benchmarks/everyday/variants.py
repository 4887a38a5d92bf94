"""Variants of the everyday objects that keep their shape or their kind: other proportions
(every axis scaled), other face and vertex orders (the same mesh), and the comparison of two
runs' stages. An outcome that changes with them is luck, not a property of the kind. (The
assembled and low-poly builds are builds of their own: ``objects.assemble``, ``shapes.Detail``.)
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from benchmarks.everyday.measure import measure_one
from benchmarks.everyday.objects import KINDS, Kind, build

__all__ = ["STRETCH", "stretch_records", "shuffle_records", "variant_table", "flips",
           "summary_table"]

STRETCH = 0.2  # proportion variations: each axis scaled by a factor within 20% of 1


def _kinds(names: Sequence[str] | None) -> list[Kind]:
    return [k for k in KINDS if names is None or k.name in names]


def stretch_records(names: Sequence[str] | None = None, variations: int = 3, seed: int = 0,
                    spread: float = STRETCH) -> list[dict]:
    """``variations`` other proportions of each kind: every axis scaled by its own factor drawn
    from [1 - spread, 1 + spread] (``np.random.default_rng(seed)``, kinds in table order), each
    planned with ``seed``; the records carry ``variation`` and ``variant`` (the factors)."""
    rng = np.random.default_rng(seed)
    out = []
    for kind in _kinds(names):
        obj = build(kind)
        for v in range(variations):
            factors = rng.uniform(1 - spread, 1 + spread, 3)
            out.append({**measure_one(obj.stretched(factors), seed), "variation": v,
                        "variant": "x, y, z " + ", ".join(f"{f:.2f}" for f in factors)})
    return out


def shuffle_records(names: Sequence[str] | None = None, orders: int = 3,
                    seed: int = 0) -> list[dict]:
    """``orders`` other face and vertex orders of each kind's mesh (the same triangles:
    ``np.random.default_rng(seed)``, kinds in table order), each planned with ``seed``; the
    records carry ``variation`` and ``variant`` ("order k")."""
    rng = np.random.default_rng(seed)
    out = []
    for kind in _kinds(names):
        obj = build(kind)
        for v in range(orders):
            out.append({**measure_one(obj.shuffled(rng), seed), "variation": v,
                        "variant": f"order {v + 1}"})
    return out


def variant_table(records: Sequence[dict]) -> list[str]:
    """Markdown lines: per kind, how many of its variants were ok, and each one's stage with
    its ``variant``; a summary row."""
    lines = ["| object | ok | stage (variant) per variant |", "|---|---|---|"]
    names = list(dict.fromkeys(r["name"] for r in records))
    for name in names:
        recs = [r for r in records if r["name"] == name]
        ok = sum(r["stage"] == "ok" for r in recs)
        lines.append(f"| {name} | {ok}/{len(recs)} | "
                     + "; ".join(f"{r['stage']} ({r['variant']})" for r in recs) + " |")
    ok = sum(r["stage"] == "ok" for r in records)
    steady = sum(len({r["stage"] == "ok" for r in records if r["name"] == n}) == 1 for n in names)
    lines.append(f"| **all** | **{ok}/{len(records)}** | {steady}/{len(names)} kinds the same "
                 "in every variant |")
    return lines


def flips(coarse: Sequence[dict], fine: Sequence[dict],
          labels: tuple[str, str] = ("coarse", "fine")) -> list[str]:
    """Markdown lines: the objects whose stage differs between the two runs (two tessellations,
    or any two builds named by ``labels``)."""
    by = {r["name"]: r for r in fine}
    changed = [(r, by[r["name"]]) for r in coarse
               if r["name"] in by and r["stage"] != by[r["name"]]["stage"]]
    lines = [f"| object | {labels[0]}: stage (faces) | {labels[1]}: stage (faces) |",
             "|---|---|---|"]
    lines += [f"| {a['name']} | {a['stage']} ({a['faces']}) | {b['stage']} ({b['faces']}) |"
              for a, b in changed]
    return lines if changed else ["No object changed stage."]


def summary_table(runs: Sequence[tuple[str, Sequence[dict]]]) -> list[str]:
    """Markdown lines: per named run of records, the objects whose plan chose the handle, had
    all contacts on it, and were ok, and the median faces."""
    lines = ["| build | objects | chosen | contacts on handle | ok | median faces |",
             "|---|---|---|---|---|---|"]
    for name, records in runs:
        n = len(records)
        faces = float(np.median([r["faces"] for r in records])) if n else 0.0
        lines.append(f"| {name} | {n} | {sum(r['chose'] for r in records)} | "
                     f"{sum(r['contacts'] for r in records)} | "
                     f"{sum(r['stage'] == 'ok' for r in records)} | {faces:.0f} |")
    return lines
