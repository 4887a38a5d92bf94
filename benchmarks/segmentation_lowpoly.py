"""Segmentation of meshes as they come: synthetic objects decimated the way the bench does it.

The bench plans on meshes simplified by vertex clustering (``benchmarks.corpora.base.simplify``)
and real files are often low-poly. This benchmark decimates the synthetic assemblies of
:mod:`handlegrasp.synth` (the training templates' train split and the novel objects; their true
part labels carried to the decimated faces by the nearest original face centroid) to

- ``as built``: the welded mesh as :mod:`handlegrasp.synth` makes it (~3,000 faces);
- ``low-poly``: that mesh clustered to at most ``LOW_FACES`` faces (500-1,000);
- ``bench``: a finer build (``FINE_RESOLUTION``, ~25,000 faces, like a YCB scan) clustered to
  at most ``benchmarks.corpora.base.MAX_FACES``;

and reports, per level, the share of objects whose handle comes out as its own segment (area
IoU >= ``IOU_GOAL``), the mean IoU, the mean segment count, how many came out as one segment,
and the seconds per object. The bundled low-poly mug (``handlegrasp/assets/mug.off``) gets one
line of its own (segments; its handle is the faces off the cup's axis, see :func:`mug_handle`).

    python -m benchmarks.segmentation_lowpoly [--per-template N] [--out FILE]

Development data only: the YCB and Princeton meshes are validation and are not read here.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import trimesh

from benchmarks.corpora.base import MAX_FACES, simplify
from benchmarks.publish import publish
from handlegrasp.segmentation import handle_iou, segment

IOU_GOAL = 0.8  # as benchmarks.segmentation: the handle is its own segment at this area IoU
LOW_FACES = 1000  # vertex clustering of a ~3,000-face assembly to this gives 500-900 faces
FINE_RESOLUTION = 60  # superquadric resolution giving ~25,000 faces, a YCB scan's order
MIN_FACES = 4  # the clustering can collapse a thin object (a pencil) to nothing: left out
#: m: mug.off's wall is a 0.04 m cylinder (its faces' centroids lie inside it), the handle beyond
MUG_AXIS_RADIUS = 0.0401


def decimated(mesh: trimesh.Trimesh, labels: np.ndarray, target: trimesh.Trimesh) -> np.ndarray:
    """Part labels (F',) of ``target``'s faces: the label of the nearest face centroid of
    ``mesh`` (labels (F,))."""
    from scipy.spatial import cKDTree

    _, nearest = cKDTree(mesh.triangles_center).query(target.triangles_center)
    return labels[nearest]


def objects(per_template: int) -> list[tuple[str, Callable[[int], object]]]:
    """(name, build(resolution) -> SynthObject): ``per_template`` train variations of every
    template, evenly spread, and variation 0 of every novel object."""
    from handlegrasp.synth import N_TRAIN, NOVEL, TEMPLATES, make_novel, make_object

    out: list[tuple[str, Callable[[int], object]]] = []
    for template in TEMPLATES:
        for var in np.linspace(0, N_TRAIN - 1, per_template).round().astype(int).tolist():
            out.append((f"{template}/{var}",
                        lambda res, t=template, v=var: make_object(t, v, resolution=res)))
    for name in NOVEL:
        out.append((f"{name}/0", lambda res, n=name: make_novel(n, 0, resolution=res)))
    return out


def levels(build: Callable[[int], object]) -> dict[str, tuple[trimesh.Trimesh, np.ndarray]]:
    """Level name -> (mesh, (F,) bool true handle faces)."""
    from handlegrasp.synth import RESOLUTION

    coarse = build(RESOLUTION)
    fine = build(FINE_RESOLUTION)
    out = {}
    for name, source, target in (
        ("as built", coarse, coarse.mesh),  # type: ignore[attr-defined]
        ("low-poly", coarse, simplify(coarse.mesh, LOW_FACES)),  # type: ignore[attr-defined]
        ("bench", fine, simplify(fine.mesh, MAX_FACES)),  # type: ignore[attr-defined]
    ):
        truth = source.face_labels == source.handle  # type: ignore[attr-defined]
        out[name] = (target, decimated(source.mesh, truth, target))  # type: ignore[attr-defined]
    return out


def mug_handle(mesh: trimesh.Trimesh) -> np.ndarray:
    """(F,) bool: faces of the bundled mug whose centroid lies off the cup (its handle)."""
    c = mesh.triangles_center
    return np.hypot(c[:, 0], c[:, 1]) > MUG_AXIS_RADIUS


def run(per_template: int) -> tuple[dict[str, dict[str, list]], str]:
    """Per level: lists of IoU, segments, seconds, faces, and the miss names; and the mug line."""
    rows: dict[str, dict[str, list]] = {}
    for name, build in objects(per_template):
        for level, (mesh, truth) in levels(build).items():
            r = rows.setdefault(level, {"iou": [], "segments": [], "seconds": [], "faces": [],
                                        "misses": [], "collapsed": []})
            if len(mesh.faces) < MIN_FACES:
                r["collapsed"].append(name)
                continue
            start = time.perf_counter()
            labels = segment(mesh)
            seconds = time.perf_counter() - start
            iou = handle_iou(labels, truth, mesh.area_faces)
            r["iou"].append(iou)
            r["segments"].append(int(labels.max()) + 1)
            r["seconds"].append(seconds)
            r["faces"].append(len(mesh.faces))
            if iou < IOU_GOAL:
                r["misses"].append(f"{name} ({iou:.2f}, {labels.max() + 1} seg)")
    from handlegrasp.assets import bundled_path

    mug = trimesh.load(bundled_path("mug"), process=False)
    labels = segment(mug)
    iou = handle_iou(labels, mug_handle(mug), mug.area_faces)
    mug_line = (f"bundled mug.off: {len(mug.faces)} faces, {labels.max() + 1} segments, "
                f"handle IoU {iou:.2f}")
    return rows, mug_line


def table(rows: dict[str, dict[str, list]], mug_line: str) -> str:
    """The markdown report."""
    lines = [
        "## Segmentation of decimated synthetic objects (vertex clustering)", "",
        f"| level | objects | faces (median) | handle IoU >= {IOU_GOAL} | mean IoU | segments "
        "| one segment | s / object |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for level, r in rows.items():
        iou = np.array(r["iou"])
        seg = np.array(r["segments"])
        lines.append(
            f"| {level} | {len(iou)} | {int(np.median(r['faces']))} | "
            f"{int((iou >= IOU_GOAL).sum())} ({(iou >= IOU_GOAL).mean():.0%}) | {iou.mean():.3f} | "
            f"{seg.mean():.1f} | {int((seg == 1).sum())} | {np.mean(r['seconds']):.3f} |"
        )
    lines += ["", mug_line, ""]
    for level, r in rows.items():
        lines.append(f"- misses, {level}: {', '.join(r['misses']) or 'none'}")
        if r["collapsed"]:
            gone = ", ".join(r["collapsed"])
            lines.append(f"- left out, {level} (simplify left no faces): {gone}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--per-template", type=int, default=3,
                        help="train variations per template (default 3)")
    parser.add_argument("--out", type=Path, default=Path("results/segmentation_lowpoly.md"))
    args = parser.parse_args(argv)
    rows, mug_line = run(args.per_template)
    publish(table(rows, mug_line), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
