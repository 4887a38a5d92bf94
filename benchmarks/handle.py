"""Handle-choice benchmark: HandleNet on the synthetic set, on fitted and segmented parts, on
novel objects, on YCB scans, on hollow containers (and there: are all contacts on the handle?,
benchmarks/handle_hollow.py), on everyday objects built as CAD models are (the same question,
benchmarks/handle_everyday.py: fused, assembled of closed shells, and low-poly at a coarse factor
of 2); real objects (Princeton cups, YCB handle objects: are all contacts on the handle?) and the
stability of the choice under perturbations; plan_grasp time on a 20k-face mesh; training time.

Each accuracy row is the share of objects whose chosen part is the labelled one; a segment
counts as the labelled part when most of its area lies on it. The columns are the handle
methods (``handlegrasp.handle.choose.HANDLE_METHODS``): "paper" is HandleNet alone,
"thin-part" adds the thin-part rule, "geometric" (the default of ``plan_grasp``) adds the
stand-out rule, measured on the welded mesh's parts (true parts for the ideal and fitted rows).

    python -m benchmarks.handle [--every N] [--per-object N] [--no-train] [--no-seeds]
        [--no-real] [--no-stability] [--stability-seeds N] [--hollow-per-kind N]
        [--hollow-defect-per-kind N] [--no-hollow-contacts] [--no-everyday]
        [--out results/handle.md]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from benchmarks.handle_everyday import everyday_section
from benchmarks.handle_hollow import DEFECT_PER_KIND, PER_KIND, hollow_section, hollow_sets
from benchmarks.handle_real import METHODS, real_section
from benchmarks.handle_stability import (
    SAME_JACCARD,
    TARGET,
    overall,
    stability,
    stability_table,
    synthetic_objects,
)
from benchmarks.handle_stability import __doc__ as STABILITY_DOC
from benchmarks.handle_ycb import plan_times, ycb_rows, ycb_table
from benchmarks.publish import publish
from handlegrasp.analysis import find_handle
from handlegrasp.handle import choose_handle, load_weights, weights_meta
from handlegrasp.handle.data import ideal_codes, object_codes, pairs, recovered_codes
from handlegrasp.synth import specs
from handlegrasp.synth.novel import novel_specs

#: column -> (thin-part rule, stand-out rule)
MODES = {"paper": (False, False), "thin-part": (True, False), "geometric": (True, True)}
SEEDS = (1, 2, 3)  # networks retrained from other seeds, to show the spread of novel accuracy


def _score(items: Sequence, choose: Callable, weights) -> dict:
    """choose(item, weights, rules) -> chosen part's true index; accuracy per mode."""
    out: dict = {"n": len(items)}
    start = time.perf_counter()
    for mode, rules in MODES.items():
        misses: dict[str, int] = {}
        hits = 0
        for item in items:
            ok = choose(item, weights, rules) == item.handle
            hits += ok
            if not ok:
                misses[item.name] = misses.get(item.name, 0) + 1
        out[mode], out[mode + " misses"] = hits / max(len(items), 1), misses
    out["seconds"] = time.perf_counter() - start
    return out


class _Codes:
    """Choosers that compute an item's codes and part shapes once and cache them (every mode
    reuses them)."""

    def __init__(self, source: str) -> None:
        self.source, self.cache = source, {}

    def __call__(self, item, weights, rules: tuple[bool, bool]) -> int:
        key = (item.name, item.variation, item.category)
        if key not in self.cache:
            self.cache[key] = self._compute(item)
        codes, to_true, shapes = self.cache[key]
        thin, standout = rules
        index = choose_handle(codes, weights, geometry=thin,
                              shapes=shapes if standout else None)[0]
        return to_true[index]

    def _compute(self, item):
        from handlegrasp.frame import normalised
        from handlegrasp.handle.standout import part_shapes

        obj = item.build()
        if self.source in ("ideal", "fitted"):
            codes = ideal_codes(item) if self.source == "ideal" else recovered_codes(obj)
            true_parts = [obj.part_faces(i) for i in range(len(codes))]
            shapes = part_shapes(normalised(obj.mesh)[2], true_parts)
            return codes, list(range(len(codes))), shapes
        found = find_handle(obj.mesh, seed=0)  # segmented: the pipeline's own parts
        # the loaded mesh's faces are the input's through face_index (the identity unless
        # loading dropped degenerate faces or kept one body of several: hollow defects)
        index = found.mesh.metadata.get("face_index", np.arange(len(found.mesh.faces)))
        labels = np.asarray(obj.face_labels)[np.asarray(index)]
        n_labels = int(labels.max()) + 1
        truth = [int(np.argmax(np.bincount(labels[f], weights=found.unit.area_faces[f],
                                           minlength=n_labels))) for f in found.part_faces]
        shapes = found.shapes.subset(found.candidates) if found.shapes is not None else None
        return found.codes[found.candidates], [truth[i] for i in found.candidates], shapes


_SEGMENTED = _Codes("segmented")  # shared by the rows of the shipped and the other-seed nets


def accuracy_rows(every: int, per_object: int, weights, hollow: int = PER_KIND,
                  hollow_defects: int = DEFECT_PER_KIND) -> list[dict]:
    train, test = specs("train"), specs("test")
    novel, holdout = novel_specs(per_object), novel_specs(per_object, group="holdout")
    ideal, fitted, segmented = _Codes("ideal"), _Codes("fitted"), _SEGMENTED
    plan = [
        ("synthetic train", "ideal", train, ideal),
        ("synthetic test", "ideal", test, ideal),
        ("synthetic test", "fitted to true parts", test[::every], fitted),
        ("synthetic test", "segmented + fitted", test[::every], segmented),
        ("novel (20 kinds)", "ideal", novel, ideal),
        ("novel (20 kinds)", "fitted to true parts", novel, fitted),
        ("novel (20 kinds)", "segmented + fitted", novel, segmented),
        ("held-out novel (8 kinds)", "ideal", holdout, ideal),
        ("held-out novel (8 kinds)", "segmented + fitted", holdout, segmented),
    ]
    plan += [(name, "segmented + fitted", items, segmented)
             for name, items in hollow_sets(hollow, hollow_defects)]
    rows = []
    for name, source, items, choose in plan:
        rows.append({"set": name, "codes": source, **_score(items, choose, weights)})
        print(f"  {name:26s} {source:22s} {rows[-1]['seconds']:6.1f} s", flush=True)
    return rows


def seed_rows(per_object: int) -> list[dict]:
    """Novel accuracy (segmented) of networks trained from other seeds on the same data."""
    from handlegrasp.handle.train import RECOVERED_EVERY, fit_network

    train = specs("train")
    sub = train[::RECOVERED_EVERY]
    x1, y1 = pairs(object_codes(train, "ideal"), [s.handle for s in train])
    x2, y2 = pairs(object_codes(sub, "recovered"), [s.handle for s in sub])
    x3, y3 = pairs(object_codes(sub, "segmented"))
    x, y = np.concatenate([x1, x2, x3]), np.concatenate([y1, y2, y3])
    novel, segmented = novel_specs(per_object), _SEGMENTED
    rows = []
    for seed in SEEDS:
        net = fit_network(x, y, seed)
        rows.append({"set": "novel (20 kinds)", "codes": f"segmented, net seed {seed}",
                     **_score(novel, segmented, net)})
    return rows


def train_row() -> dict:
    from handlegrasp.handle import train

    with tempfile.TemporaryDirectory() as tmp:
        result = train(Path(tmp) / "w.npz", seed=0)
        again, shipped = load_weights(result["path"]), load_weights()
        same = all(np.array_equal(getattr(again, k), v) for k, v in shipped.arrays().items())
    return {"seconds": result["seconds"], "cpu": result["cpu_seconds"], "identical": same,
            "metrics": result["metrics"]}


def table(rows: list[dict]) -> str:
    lines = ["| set | codes | objects | " + " | ".join(MODES) + " | misses (geometric) |",
             "|---|---|---|" + "---|" * len(MODES) + "---|"]
    for r in rows:
        misses = ", ".join(f"{k} {v}" for k, v in r["geometric misses"].items()) or "-"
        lines.append(f"| {r['set']} | {r['codes']} | {r['n']} | "
                     + " | ".join(f"{100 * r[m]:.1f}%" for m in MODES) + f" | {misses} |")
    return "\n".join(lines)


def real_parts(args: argparse.Namespace) -> list[str]:
    """The real-object rows and the stability table (methods side by side as columns)."""
    if args.no_real:
        return []
    plans: dict = {}
    text, objects = real_section(METHODS, seed=0, plans=plans)
    out = [text]
    if args.no_stability:
        return out
    objects = objects + synthetic_objects(args.stability_synthetic)
    # the paper's method against the default; the thin-part column differs from the paper's
    # only on tools, and its stability adds run time and nothing new
    compared = {k: v for k, v in METHODS.items() if not k.startswith("thin-part")}
    result = stability(objects, compared, seeds=args.stability_seeds, base=plans)
    doc = " ".join(STABILITY_DOC.split("\n\n")[1].split())  # the definitions paragraph
    out += ["## Stability of the handle choice", "", doc, "",
            f"Same part: Jaccard >= {SAME_JACCARD}; target >= {100 * TARGET:.0f}% overall. "
            f"Objects: {len(objects)} ({', '.join(o.name for o in objects)}).", "",
            stability_table(result, objects), ""]
    out += [f"{m}: {100 * v:.1f}% overall, target {'met' if v >= TARGET else 'NOT met'}."
            for m, v in overall(result).items()] + [""]
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--every", type=int, default=2,
                        help="fitted/segmented synthetic rows use every N-th test object")
    parser.add_argument("--per-object", type=int, default=5, help="posed variations per novel kind")
    parser.add_argument("--weights", default=None, help="weights file (default: shipped)")
    parser.add_argument("--no-train", action="store_true", help="skip the training-time row")
    parser.add_argument("--no-seeds", action="store_true", help="skip the other-seed rows")
    parser.add_argument("--no-real", action="store_true",
                        help="skip the Princeton cup / YCB handle rows and the stability table")
    parser.add_argument("--no-stability", action="store_true", help="skip the stability table")
    parser.add_argument("--stability-seeds", type=int, default=9,
                        help="stability: seeds 1..N against seed 0")
    parser.add_argument("--stability-synthetic", type=int, default=3,
                        help="stability: this many synthetic objects besides the real ones")
    parser.add_argument("--hollow-per-kind", type=int, default=PER_KIND,
                        help="hollow containers: variations of each of the 6 kinds")
    parser.add_argument("--hollow-defect-per-kind", type=int, default=DEFECT_PER_KIND,
                        help="hollow containers: variations per kind of each defect (0: none)")
    parser.add_argument("--no-hollow-contacts", action="store_true",
                        help="skip the hollow containers' plan_grasp contacts section")
    parser.add_argument("--no-everyday", action="store_true",
                        help="skip the everyday objects' plan_grasp section")
    parser.add_argument("--out", default="results/handle.md")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    meta = weights_meta(args.weights)
    rows = accuracy_rows(args.every, args.per_object, args.weights, args.hollow_per_kind,
                         args.hollow_defect_per_kind)
    if not args.no_seeds:
        rows += seed_rows(args.per_object)
    ycb = ycb_rows(args.weights)
    times = plan_times()
    parts = [
        "# Handle choice (benchmarks/handle.py)", "",
        f"Weights: {args.weights or 'shipped'} (seed {meta.get('seed')}, {meta.get('epochs')} "
        f"epochs, trained on {' + '.join(meta.get('sources', []))} codes). Fitted and segmented "
        f"synthetic rows use every {args.every}-th test object; novel objects: {args.per_object} "
        "random poses (rotation, translation, scale 0.5-2) of each kind. Misses: kind count.", "",
        table(rows), "", "## YCB scans (segmented + fitted, through find_handle)", "",
        ycb_table(ycb), "", *real_parts(args),
        *([] if args.no_hollow_contacts else
          [hollow_section(args.hollow_per_kind, args.hollow_defect_per_kind)]),
        *([] if args.no_everyday else [everyday_section(assembled=True, coarse=(2,))]),
        "## plan_grasp time (one process, CoACD not used)", "", times, "",
    ]
    if not args.no_train:
        t = train_row()
        parts += ["## Training", "",
                  f"`handlegrasp train` (seed 0): {t['seconds']:.1f} s wall, {t['cpu']:.1f} s CPU; "
                  "weights bit-identical to "
                  f"the shipped file: {'yes' if t['identical'] else 'NO'}; {t['metrics']}", ""]
    parts.append(f"Total benchmark time {time.perf_counter() - start:.0f} s.")
    publish("\n".join(parts) + "\n", args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
