"""Segmentation benchmark: the Princeton subset (Cup, Plier, Vase) and synthetic handles.

Per category and overall: area-weighted Rand Index error (1 - RI) of ``handlegrasp.segment``
against each human segmentation of a mesh, averaged over the humans and then the meshes; Cut
Discrepancy (Euclidean, see :func:`handlegrasp.segmentation.cut_discrepancy`); number of
segments; CPU and wall seconds per 10k faces (the machine is shared: CPU time is the one-core
figure); and the Rand Index error between the segmentation of a mesh and
that of its subdivided copy (each face cut in four), the resolution-independence check. Then
the synthetic assemblies of :mod:`handlegrasp.synth` (the training templates' test split and the
novel everyday objects): the share whose handle comes out as its own segment (area IoU >= 0.8).

    python -m benchmarks.segmentation [--limit N] [--method M] [--synthetic N] [--out FILE]

``--limit N`` takes the first N meshes of each category; ``--synthetic N`` at most N synthetic
objects of each kind (0: skip). The Princeton data is looked for at ``../shared/data/psb-seg``
beside the project (or ``--data DIR``); without it only the synthetic part runs.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from benchmarks.publish import publish
from handlegrasp.errors import HandleGraspError
from handlegrasp.segmentation import cut_discrepancy, handle_iou, rand_index_error, segment

CATEGORIES = {"Cup": range(21, 41), "Plier": range(201, 221), "Vase": range(361, 381)}
DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "psb-seg"
IOU_GOAL = 0.8  # the handle is "its own segment" when a segment covers it with this area IoU
SUBDIVIDE_EVERY = 3  # the subdivision check runs on every third mesh (it costs 4x the faces)
HOLES = 0.03  # scan-like copies: this share of the faces removed ...
NOISE = 0.002  # ... and Gaussian vertex noise of this fraction of the size


def cpu_seconds() -> float:
    """CPU time of this process and of its finished children (CoACD runs in a child)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def load_off(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) and triangle faces (m, 3) of an OFF file, faces in file order."""
    import trimesh

    mesh = trimesh.load(path, process=False)
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)


def face_areas(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(m,) triangle areas."""
    return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)


def subdivided_agreement(v: np.ndarray, f: np.ndarray, labels: np.ndarray, opts: dict) -> float:
    """Rand Index error between ``labels`` carried to the subdivided mesh and its own labels."""
    import trimesh
    from trimesh import remesh

    sv, sf, index = remesh.subdivide(v, f, return_index=True)
    parent = np.empty(len(sf), dtype=np.int64)
    for face, children in index.items():
        parent[children] = face
    fine = segment(trimesh.Trimesh(sv, sf, process=False), **opts)
    return rand_index_error(labels[parent], fine, face_areas(sv, sf))


def run_psb(data: Path, limit: int | None, opts: dict) -> tuple[list[dict], list[str]]:
    """One row per mesh (category, faces, segments, seconds, RI error, CD, subdivision error)
    and one line per mesh the method failed on (a CoACD time-out, say)."""
    import trimesh

    rows, failures = [], []
    for category, ids in CATEGORIES.items():
        for count, n in enumerate(list(ids)[:limit]):
            v, f = load_off(data / "off" / f"{n}.off")
            humans = [
                np.loadtxt(p, dtype=np.int64) for p in sorted((data / "seg" / str(n)).glob("*.seg"))
            ]
            start, cpu = time.perf_counter(), cpu_seconds()
            try:
                labels = segment(trimesh.Trimesh(v, f, process=False), **opts)
            except HandleGraspError as exc:
                failures.append(f"{category} {n}: {exc}")
                print(f"  {failures[-1]}", flush=True)
                continue
            seconds, cpu = time.perf_counter() - start, cpu_seconds() - cpu
            area = face_areas(v, f)
            ri = [rand_index_error(labels, h, area) for h in humans]
            cd = [cut_discrepancy(v, f, labels, h) for h in humans]
            sub = np.nan
            if count % SUBDIVIDE_EVERY == 0:
                try:
                    sub = subdivided_agreement(v, f, labels, opts)
                except HandleGraspError as exc:
                    failures.append(f"{category} {n} subdivided: {exc}")
            rows.append(
                dict(
                    category=category,
                    mesh=n,
                    faces=len(f),
                    segments=int(labels.max()) + 1,
                    seconds=seconds,
                    cpu=cpu,
                    ri=float(np.mean(ri)),
                    cd=float(np.nanmean(cd)) if not np.all(np.isnan(cd)) else np.nan,
                    sub=sub,
                )
            )
            print(
                f"  {category} {n}: {len(f)} faces, {rows[-1]['segments']} segments, "
                f"RI err {rows[-1]['ri']:.3f}, {seconds:.2f} s",
                flush=True,
            )
    return rows, failures


def scan_like(obj: object, rng: np.random.Generator) -> object:
    """A copy of a SynthObject with holes (HOLES of the faces gone) and vertex noise."""
    import trimesh

    from handlegrasp.synth import SynthObject

    mesh = obj.mesh  # type: ignore[attr-defined]
    keep = rng.random(len(mesh.faces)) > HOLES
    noisy = mesh.vertices + rng.normal(0, NOISE * mesh.scale, mesh.vertices.shape)
    cut = trimesh.Trimesh(noisy, mesh.faces[keep], process=False)
    return SynthObject(obj.spec, cut, obj.face_labels[keep])  # type: ignore[attr-defined]


def run_synthetic(per_kind: int, opts: dict) -> dict[str, tuple[int, int, float]]:
    """Kind -> (objects, handles found with IoU >= IOU_GOAL, mean segments)."""
    from handlegrasp.synth import dataset, novel_dataset

    kinds = {
        "templates (test split)": lambda: dataset("test"),
        "novel objects": lambda: novel_dataset(per_object=3),
        f"templates, {HOLES:.0%} faces removed + {NOISE:.1%} noise": lambda: [
            scan_like(obj, np.random.default_rng(i)) for i, obj in enumerate(dataset("test"))
        ],
    }
    out = {}
    for kind, make in kinds.items():
        objects = make()
        if per_kind < len(objects):  # an even spread over the templates / objects
            pick = np.linspace(0, len(objects) - 1, per_kind).round().astype(int)
            objects = [objects[i] for i in pick]
        hits, segments, misses = 0, [], []
        for obj in objects:
            try:
                labels = segment(obj.mesh, **opts)
            except HandleGraspError as exc:  # a failure counts as a miss
                misses.append(f"{obj.name}/{obj.spec.variation} (failed: {exc})")
                continue
            iou = handle_iou(labels, obj.face_labels == obj.handle, obj.mesh.area_faces)
            hits += iou >= IOU_GOAL
            segments.append(labels.max() + 1)
            if iou < IOU_GOAL:
                misses.append(f"{obj.name}/{obj.spec.variation} ({iou:.2f})")
        out[kind] = (len(objects), hits, float(np.mean(segments)) if segments else np.nan)
        print(f"  {kind}: {hits}/{len(objects)}; misses: {', '.join(misses[:20])}", flush=True)
    return out


def table(
    rows: list[dict], synth: dict, method: str, opts: dict, failures: list[str] | None = None
) -> str:
    """The markdown report."""
    lines = [f"## Segmentation, method `{method}` {opts or ''}".rstrip(), ""]
    if failures:
        lines += ["Failed (left out of the table):", ""] + [f"- {f}" for f in failures] + [""]
    if rows:
        lines += [
            "| category | meshes | RI error | Cut Discrepancy | segments | CPU s / 10k faces "
            "| wall s / 10k faces "
            "| subdivided RI error |",
            "|---|---|---|---|---|---|---|---|",
        ]
        groups = {c: [r for r in rows if r["category"] == c] for c in CATEGORIES}
        groups["overall"] = rows
        # The watershed defaults were tuned on the odd-numbered meshes: the even ones are held out.
        groups["tuning half (odd ids)"] = [r for r in rows if r["mesh"] % 2]
        groups["held-out half (even ids)"] = [r for r in rows if not r["mesh"] % 2]
        for name, group in groups.items():
            if not group:
                continue
            col = {
                k: np.array([r[k] for r in group], dtype=float) for k in group[0] if k != "category"
            }
            per10k = col["seconds"].sum() / col["faces"].sum() * 1e4
            cpu10k = col["cpu"].sum() / col["faces"].sum() * 1e4
            lines.append(
                f"| {name} | {len(group)} | {col['ri'].mean():.3f} | {np.nanmean(col['cd']):.3f} | "
                f"{col['segments'].mean():.1f} | {cpu10k:.3f} | {per10k:.3f} | "
                f"{np.nanmean(col['sub']):.3f} (max {np.nanmax(col['sub']):.3f}) |"
            )
        lines.append("")
    if synth:
        lines += [
            f"| synthetic | objects | handle IoU >= {IOU_GOAL} | rate | segments |",
            "|---|---|---|---|---|",
        ]
        total, found = 0, 0
        for kind, (n, hits, segs) in synth.items():
            lines.append(f"| {kind} | {n} | {hits} | {hits / n:.1%} | {segs:.1f} |")
            if "noise" not in kind:  # the goal is on the clean assemblies
                total, found = total + n, found + hits
        if total:
            lines.append(
                f"| clean assemblies (goal >= 95%) | {total} | {found} | {found / total:.1%} | |"
            )
    return "\n".join(lines) + "\n"


def parse_value(text: str) -> object:
    """An option value from the command line: int, float, None or the string."""
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return None if text == "None" else text


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--limit", type=int, default=None, help="meshes per category (default all)")
    parser.add_argument("--method", default="watershed", help="segmentation method")
    parser.add_argument("--synthetic", type=int, default=1000, help="synthetic objects per kind")
    parser.add_argument("--data", type=Path, default=DATA, help="the psb-seg folder")
    parser.add_argument(
        "--opt",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a segmenter option, e.g. --opt radius=0.04 (repeatable)",
    )
    parser.add_argument("--out", type=Path, default=Path("results/segmentation.md"))
    args = parser.parse_args(argv)
    opts = {"method": args.method}
    extra = dict(item.split("=", 1) for item in args.opt)
    opts.update({k: parse_value(v) for k, v in extra.items()})
    rows, failures = [], []
    if (args.data / "off").is_dir():
        rows, failures = run_psb(args.data, args.limit, opts)
    else:
        print(f"no Princeton data at {args.data}: synthetic part only")
    synth = run_synthetic(args.synthetic, opts) if args.synthetic > 0 else {}
    publish(table(rows, synth, args.method, extra, failures), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
