"""The real rows of ``python -m benchmarks.handle`` alone, in a minute or two: every contact of
``plan_grasp(mesh, fingers=4, mu=0.5, seed=0)`` on the part people grasp, for the 11 YCB handle
objects and the 13 labelled Princeton cups, scored as ``benchmarks/handle_real.py`` scores them,
with each plan's wall time.

    python tools/real_rows.py [ycb|cups|both] [HANDLE_METHOD]

The full benchmark adds the paper's method beside ours and the stability table. The cups need
``../shared/data/psb-seg`` (or ``$HANDLEGRASP_PSB_SEG``); without it their row is skipped.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main() -> None:
    from benchmarks.handle_real import cup_objects, score, ycb_objects
    from handlegrasp import plan_grasp
    from handlegrasp.errors import HandleGraspError
    from handlegrasp.methods import HANDLE_METHODS

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("which", nargs="?", default="both", choices=("ycb", "cups", "both"))
    parser.add_argument("method", nargs="?", default="geometric", choices=sorted(HANDLE_METHODS))
    args = parser.parse_args()
    rows = []
    if args.which in ("ycb", "both"):
        rows.append(("YCB handle objects", ycb_objects()[0]))
    if args.which in ("cups", "both"):
        rows.append(("Princeton cups", cup_objects()[0]))
    for title, objects in rows:
        if not objects:
            print(f"== {title}: skipped (data not found)")
            continue
        hits, walls = 0, []
        for obj in objects:
            start = time.perf_counter()
            try:
                plan = plan_grasp(obj.mesh, fingers=4, mu=0.5, seed=0, handle_method=args.method)
            except HandleGraspError as exc:
                print(f"{obj.name:26s} no plan: {exc}")
                continue
            walls.append(time.perf_counter() - start)
            result = score(obj, plan)
            hits += bool(result["hit"])
            print(f"{obj.name:26s} {'hit ' if result['hit'] else 'MISS'} {result['on']}/"
                  f"{result['n']} contacts on the grip, {walls[-1]:.2f} s")
        print(f"== {title}: {hits}/{len(objects)} with every contact on the grip; median "
              f"plan_grasp {np.median(walls) if walls else float('nan'):.2f} s wall")


if __name__ == "__main__":
    main()
