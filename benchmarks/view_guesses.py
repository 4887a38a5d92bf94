"""How far a single-view plan's guessed contacts lie from the object the trial ran on.

A contact on a part's fitted unseen side is a guess (``plan_info.observed`` False). For each
guess of a bench run's single-view trials this measures, against the true mesh:

- its signed distance to the surface (positive outside: the guess lies in the air in front of
  the true surface, and the closing finger travels on to it);
- the angle between its planned normal and the true surface normal at the nearest point, and
  whether that is within the friction cone (``atan(mu)``);

and the observed contacts alike, as the control. A second table gives the trials' success by
how many of their contacts were guesses.

``python -m benchmarks.view_guesses RESULTS_DIR [--mu 0.5]`` reads ``RESULTS_DIR/trials.jsonl``
(a ``handlegrasp bench --view single|both`` run), prints two markdown tables and writes them to
``RESULTS_DIR/guesses.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from .errors import BenchError

__all__ = ["contact_errors", "guess_tables", "main"]


def contact_errors(mesh: trimesh.Trimesh, contacts: np.ndarray, normals: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance (n,) (m, positive outside) of each of the (n, 3) contacts to ``mesh``,
    and the angle (n,) (degrees) between its (n, 3) normal and the surface normal at the
    nearest surface point."""
    from handlegrasp.geometry import closest_point, signed_distance, surface_normals

    c = np.asarray(contacts, dtype=float).reshape(-1, 3)
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    nearest, _, _ = closest_point(mesh, c)
    true = surface_normals(mesh, nearest)
    angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", true, n), -1.0, 1.0)))
    return signed_distance(mesh, c), angle


def _records(results: Path) -> list[dict[str, Any]]:
    path = results / "trials.jsonl"
    if not path.is_file():
        raise BenchError(f"{path} does not exist: give the folder of a handlegrasp bench run")
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    views = [r for r in rows if r.get("contacts") and (r.get("view") or {}).get("view") == "single"
             and "observed" in (r.get("plan_info") or {})]
    if not views:
        raise BenchError(f"{path} holds no planned single-view trial with observed flags: run "
                         "handlegrasp bench --view single (or both) with the handle planner")
    return views


def _meshes(rows: list[dict[str, Any]]) -> dict[tuple[str, str], trimesh.Trimesh]:
    from .corpora import get_corpus

    wanted = {(r["corpus"], r["object"]) for r in rows}
    meshes: dict[tuple[str, str], trimesh.Trimesh] = {}
    for corpus in sorted({c for c, _ in wanted}):
        for obj in get_corpus(corpus).objects():
            if (corpus, obj.name) in wanted:
                meshes[(corpus, obj.name)] = obj.mesh()
    missing = sorted(wanted - set(meshes))
    if missing:
        raise BenchError(f"objects of the run are not in their corpora: {missing[:5]}")
    return meshes


def guess_tables(rows: list[dict[str, Any]], meshes: dict[tuple[str, str], trimesh.Trimesh],
                 mu: float = 0.5) -> str:
    """The two markdown tables of the module docstring for the single-view ``rows``."""
    cone = math.degrees(math.atan(mu))
    acc: dict[tuple[str, str], dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    by_guesses: dict[tuple[str, int], list[bool]] = defaultdict(list)
    for r in rows:
        observed = np.asarray(r["plan_info"]["observed"], dtype=bool)
        dist, angle = contact_errors(meshes[(r["corpus"], r["object"])],
                                     np.asarray(r["contacts"]), np.asarray(r["normals"]))
        for kind, rows_of in (("guessed", ~observed), ("observed", observed)):
            a = acc[(r["planner"], r["corpus"])]
            a[kind + "_d"] += (dist[rows_of] * 1000).tolist()
            a[kind + "_a"] += angle[rows_of].tolist()
        by_guesses[(r["planner"], int((~observed).sum()))].append(bool(r["success"]))
    lines = [f"| planner | corpus | guesses | distance median (mm) | signed median (mm) | "
             f"outside | normal error median | within the cone ({cone:.1f} deg) | "
             "observed: normal error median |", "|---|---|---|---|---|---|---|---|---|"]
    for (planner, corpus), a in sorted(acc.items()):
        d, g, o = np.array(a["guessed_d"]), np.array(a["guessed_a"]), np.array(a["observed_a"])
        cells = ([f"{len(d)}", f"{np.median(np.abs(d)):.1f}", f"{np.median(d):+.1f}",
                  f"{np.mean(d > 0):.0%}", f"{np.median(g):.1f} deg", f"{np.mean(g <= cone):.0%}"]
                 if len(d) else ["0", "-", "-", "-", "-", "-"])
        cells.append(f"{np.median(o):.1f} deg" if len(o) else "-")
        lines.append(f"| {planner} | {corpus} | " + " | ".join(cells) + " |")
    lines += ["", "| planner | guessed contacts | trials | held |", "|---|---|---|---|"]
    for (planner, k), held in sorted(by_guesses.items()):
        lines.append(f"| {planner} | {k} | {len(held)} | {np.mean(held):.1%} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.view_guesses")
    parser.add_argument("results", type=Path, help="the folder of a handlegrasp bench run")
    parser.add_argument("--mu", type=float, default=0.5, help="friction of the cone (0.5)")
    args = parser.parse_args(argv)
    try:
        if not args.mu > 0:
            raise BenchError(f"--mu must be > 0, got {args.mu}")
        rows = _records(args.results)
        text = guess_tables(rows, _meshes(rows), args.mu)
    except BenchError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(text)
    (args.results / "guesses.md").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
