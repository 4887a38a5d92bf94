"""Digest every bench planner's plan on the default bench's objects, to prove a refactor changes
no plan (issue 16: "plans are bit-identical before and after").

    python tools/plan_digest.py --out before.json           # on the old commit
    python tools/plan_digest.py --check before.json         # on the new one: exits 1 on a change
    PYTHONPATH=. python tools/plan_digest.py --check ...     # from a git worktree (see below)

One line per (corpus, object, planner, seed): a SHA-256 of the contacts' and normals' bytes and
of the plan's JSON-ready info (timings left out, since they are not part of a plan).

Run as a script, Python puts ``tools/`` on ``sys.path``, not the checkout, so the editable
install of the shared venv imports the checkout it was installed from (``/work/main``) even
from another worktree; the first line printed says which code is digested.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np


def _digest(contacts: np.ndarray, normals: np.ndarray, info: dict) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(contacts, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(normals, dtype=np.float64).tobytes())
    h.update(json.dumps(info, sort_keys=True, default=str).encode())
    return h.hexdigest()[:16]


def digests(corpora: list[str], limit: int, planners: list[str], seeds: list[int]) -> dict:
    from benchmarks.corpora import get_corpus
    from benchmarks.planners import get_planner
    from benchmarks.trial import GRAVITY_DIRECTION, fingertip_radius
    from handlegrasp.errors import HandleGraspError

    out: dict[str, str] = {}
    for corpus_name in corpora:
        for obj in get_corpus(corpus_name).objects(limit):
            mesh = obj.mesh()
            radius = fingertip_radius(mesh, None)
            for name in planners:
                planner = get_planner(name)
                for seed in seeds:
                    key = f"{corpus_name}/{obj.name}/{name}/{seed}"
                    t0 = time.perf_counter()
                    try:
                        g = planner.plan(mesh, fingers=4, mu=0.5,
                                         gravity=np.array(GRAVITY_DIRECTION),
                                         rng=np.random.default_rng(seed), seed=seed,
                                         fingertip_radius=radius)
                        out[key] = _digest(g.contacts, g.normals, g.info)
                    except HandleGraspError as exc:
                        out[key] = f"error: {type(exc).__name__}: {exc}"[:200]
                    print(f"{key:60s} {out[key][:40]} {time.perf_counter() - t0:6.2f}s",
                          flush=True)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--corpus", action="append", default=None)
    p.add_argument("--limit", type=int, default=12)
    p.add_argument("--planner", action="append", default=None)
    p.add_argument("--seed", type=int, action="append", default=None)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--out")
    g.add_argument("--check")
    a = p.parse_args(argv)
    import benchmarks
    import handlegrasp
    from benchmarks.planners import planner_names

    # run as a script, tools/ (not the checkout) is on sys.path, and the editable install's
    # finder serves the checkout it was installed from: say which code is being digested
    print(f"digesting the code of {Path(handlegrasp.__file__).parent.parent} (benchmarks: "
          f"{Path(benchmarks.__file__).parent.parent}); another checkout: PYTHONPATH=CHECKOUT",
          flush=True)

    got = digests(a.corpus or ["synthetic", "ycb"], a.limit, a.planner or planner_names(),
                  a.seed or [0])
    if a.out:
        with open(a.out, "w") as fh:
            json.dump(got, fh, indent=1, sort_keys=True)
        print(f"{len(got)} digests written to {a.out}")
        return 0
    with open(a.check) as fh:
        want = json.load(fh)
    changed = sorted(k for k in got if want.get(k) != got[k])
    for k in changed:
        print(f"CHANGED {k}: {want.get(k)} -> {got[k]}")
    print(f"{len(got) - len(changed)} of {len(got)} plans identical")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
