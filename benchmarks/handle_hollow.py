"""Hollow containers (``handlegrasp.synth.hollow``): does each handle method choose the handle,
do all the planned contacts land on it, and where does the pipeline lose it?

For every object and method, one ``plan_grasp(mesh, seed=0, handle_method=...)``. A part is
the handle when most of its area lies on labelled handle faces; a contact is on the handle when
its nearest face (:func:`handlegrasp.geometry.closest_point`) is labelled handle. Each miss is
put down to the first stage that lost the handle:

- ``segmentation``: no part lies mostly on the handle (merged into the wall, or split into
  bits that are mostly wall);
- ``fit/size``: a handle part exists but did not compete (no superquadric, or under the
  minimum area);
- ``choice``: a handle part competed and another part won;
- ``grasp``: the chosen part is the handle but not all contacts are on handle faces (the
  contacts went to another part after the handle did not close, or to wall faces inside the
  chosen part);
- ``plan failed``: ``plan_grasp`` raised.

Synthetic measuring set only: the Princeton cups and YCB stay validation data.

    python -m benchmarks.handle_hollow [--per-kind N] [--defect-per-kind N]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import numpy as np

from handlegrasp.errors import HandleGraspError
from handlegrasp.synth.defects import DEFECTS
from handlegrasp.synth.hollow import HollowSpec, hollow_specs

__all__ = ["HOLLOW_METHODS", "STAGES", "hollow_sets", "measure", "hollow_section"]

HOLLOW_METHODS = ("paper", "thin-part", "geometric")
STAGES = ("ok", "segmentation", "fit/size", "choice", "grasp", "plan failed")
PER_KIND, DEFECT_PER_KIND = 5, 2  # 30 clean objects, 12 of each defect: about 3 s each


def hollow_sets(per_kind: int = PER_KIND, defect_per_kind: int = DEFECT_PER_KIND
                ) -> list[tuple[str, list[HollowSpec]]]:
    """(set name, items): the clean containers, then each defect on the first variations."""
    sets = [("hollow containers", hollow_specs(per_kind))]
    if defect_per_kind > 0:
        sets += [(f"hollow, {d}", hollow_specs(defect_per_kind, defect=d))
                 for d in DEFECTS if d != "none"]
    return sets


def _stage(obj, plan) -> tuple[str, bool, bool, float]:
    """(first stage that lost the handle, chose the handle, contacts all on it, best recall)."""
    from handlegrasp.geometry import closest_point

    labels, area = obj.face_labels, obj.mesh.area_faces
    on = labels == obj.handle
    share = [float(area[p.faces][on[p.faces]].sum() / max(area[p.faces].sum(), 1e-300))
             for p in plan.parts]
    handle_parts = [i for i, s in enumerate(share) if s > 0.5]
    recall = max((area[p.faces][on[p.faces]].sum() / area[on].sum() for p in plan.parts),
                 default=0.0)
    chose = plan.handle in handle_parts
    contacts = bool(np.all(on[closest_point(obj.mesh, plan.contacts)[2]]))
    if contacts and chose:
        return "ok", chose, contacts, float(recall)
    if not handle_parts:
        return "segmentation", chose, contacts, float(recall)
    if not any(np.isfinite(plan.parts[i].score) for i in handle_parts):
        return "fit/size", chose, contacts, float(recall)
    return ("grasp" if chose else "choice"), chose, contacts, float(recall)


def measure(items: Sequence[HollowSpec], methods: Sequence[str] = HOLLOW_METHODS) -> list[dict]:
    """One record per (object, method): stage, chose, contacts, recall, parts, seconds."""
    from handlegrasp import plan_grasp

    out = []
    for item in items:
        obj = item.build()
        for method in methods:
            start = time.perf_counter()
            try:
                plan = plan_grasp(obj.mesh, seed=0, handle_method=method)
            except HandleGraspError:
                rec = {"stage": "plan failed", "chose": False, "contacts": False,
                       "recall": float("nan"), "parts": 0}
            else:
                stage, chose, contacts, recall = _stage(obj, plan)
                rec = {"stage": stage, "chose": chose, "contacts": contacts, "recall": recall,
                       "parts": len(plan.parts)}
            out.append({"name": item.name, "variation": item.variation,
                        "category": item.category, "method": method,
                        "seconds": time.perf_counter() - start, **rec})
    return out


def _rate(records: list[dict], key: str) -> str:
    return f"{100 * np.mean([r[key] for r in records]):.0f}%" if records else "-"


def _tables(results: dict[str, list[dict]], methods: Sequence[str]) -> list[str]:
    head = ["| set | objects | " + " | ".join(f"{m}: chose / contacts" for m in methods) + " |",
            "|---|---|" + "---|" * len(methods)]
    stages = ["| set | method | " + " | ".join(STAGES) + " | median best-part handle recall |",
              "|---|---|" + "---|" * (len(STAGES) + 1)]
    kinds = sorted({r["name"] for recs in results.values() for r in recs})
    per_kind = ["| set | " + " | ".join(kinds) + " |", "|---|" + "---|" * len(kinds)]
    for name, recs in results.items():
        by = {m: [r for r in recs if r["method"] == m] for m in methods}
        head.append(f"| {name} | {len(by[methods[0]])} | " + " | ".join(
            f"{_rate(by[m], 'chose')} / {_rate(by[m], 'contacts')}" for m in methods) + " |")
        for m in methods:
            counts = [sum(r["stage"] == s for r in by[m]) for s in STAGES]
            recall = np.nanmedian([r["recall"] for r in by[m]]) if by[m] else float("nan")
            stages.append(f"| {name} | {m} | " + " | ".join(map(str, counts))
                          + f" | {recall:.2f} |")
        geo = by[methods[-1]]
        per_kind.append(f"| {name} | " + " | ".join(
            _rate([r for r in geo if r["name"] == k], "contacts") for k in kinds) + " |")
    return [*head, "", "Where each method lost the handle (objects per first failing stage):",
            "", *stages, "", f"All contacts on the handle per kind ({methods[-1]}):", "",
            *per_kind]


def hollow_section(per_kind: int = PER_KIND, defect_per_kind: int = DEFECT_PER_KIND,
                   methods: Sequence[str] = HOLLOW_METHODS) -> str:
    """The markdown section: rates per set and method, stages of the misses, per kind, time."""
    start = time.perf_counter()
    results = {name: measure(items, methods) for name, items in hollow_sets(per_kind,
                                                                             defect_per_kind)}
    n = sum(len(v) for v in results.values())
    lines = ["## Hollow containers (handlegrasp.synth.hollow): chosen part and contacts", "",
             " ".join(__doc__.split("\n\n")[1].split()), "",
             *_tables(results, methods), "",
             f"{n} plans in {time.perf_counter() - start:.0f} s."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-kind", type=int, default=PER_KIND)
    parser.add_argument("--defect-per-kind", type=int, default=DEFECT_PER_KIND)
    args = parser.parse_args(argv)
    print(hollow_section(args.per_kind, args.defect_per_kind))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
