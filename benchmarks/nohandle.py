"""Calibration of the "no handle" rule (:mod:`handlegrasp.handle.nohandle`) on synthetic objects.

Handle objects: the 12 training templates (``handlegrasp.synth.dataset``) and the novel and
held-out kinds (``handlegrasp.synth.novel``), all labelled with a handle. No-handle objects:
balls, boxes, short capsules, apples, squat bottles and a mustard-like bottle built here with
trimesh (:func:`no_handle_objects`). Each object goes through
:func:`handlegrasp.analysis.find_handle` (seed 0) as ``plan_grasp`` runs it, and the table
gives, per kind, the share the rule answers as the label says.

    python -m benchmarks.nohandle [--per-object N] [--split train] [--out results/nohandle.md]

No YCB mesh and no Princeton cup is used here: they are for validation only.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

__all__ = ["NO_HANDLE_BUILDERS", "no_handle_objects", "Row", "rows", "table", "main"]


def _union(*meshes: trimesh.Trimesh) -> trimesh.Trimesh:
    return trimesh.boolean.union(list(meshes), engine="manifold")


def _ball(rng: np.random.Generator) -> trimesh.Trimesh:
    return trimesh.creation.icosphere(3, radius=rng.uniform(0.03, 0.12))


def _box(rng: np.random.Generator) -> trimesh.Trimesh:
    # cube, brick-like and cereal-box-like proportions, longest side at most 1.6 x the middle one
    sizes = np.array([1.0, rng.uniform(0.65, 1.0), rng.uniform(0.3, 1.0)])
    return trimesh.creation.box(0.1 * rng.uniform(0.5, 2.0) * sizes)


def _capsule(rng: np.random.Generator) -> trimesh.Trimesh:
    radius = rng.uniform(0.02, 0.05)
    return trimesh.creation.capsule(height=radius * rng.uniform(0.0, 1.0), radius=radius,
                                    count=[32, 32])


def _apple(rng: np.random.Generator) -> trimesh.Trimesh:
    r = rng.uniform(0.035, 0.05)
    body = trimesh.creation.icosphere(4, radius=r)
    body.apply_scale([1.0, 1.0, rng.uniform(0.8, 0.95)])
    stem = trimesh.creation.cylinder(radius=r * rng.uniform(0.04, 0.08),
                                     height=r * rng.uniform(0.3, 0.5), sections=16)
    stem.apply_translation([0.0, 0.0, 0.8 * r + 0.5 * stem.extents[2] * 0.8])
    return _union(body, stem)


def _bottle(rng: np.random.Generator) -> trimesh.Trimesh:
    # a squat bottle or jar: body no taller than its diameter's 1.3 times, a narrower neck
    r = rng.uniform(0.03, 0.06)
    h = 2.0 * r * rng.uniform(0.7, 1.3)
    body = trimesh.creation.cylinder(radius=r, height=h, sections=48)
    rn, hn = r * rng.uniform(0.35, 0.6), r * rng.uniform(0.3, 0.8)
    neck = trimesh.creation.cylinder(radius=rn, height=hn, sections=32)
    neck.apply_translation([0.0, 0.0, 0.5 * h + 0.5 * hn - 0.1 * hn])
    return _union(body, neck)


def _mustard(rng: np.random.Generator) -> trimesh.Trimesh:
    # an oval-sectioned squeeze bottle with a cap: section 1 : 0.6, body 1.3-1.5 x its width tall
    w = rng.uniform(0.04, 0.05)
    h = 2.0 * w * rng.uniform(1.3, 1.5)
    body = trimesh.creation.cylinder(radius=w, height=h, sections=48)
    body.apply_scale([1.0, rng.uniform(0.55, 0.7), 1.0])
    cap_r, cap_h = 0.3 * w, 0.5 * w * rng.uniform(0.8, 1.2)
    cap = trimesh.creation.cylinder(radius=cap_r, height=cap_h, sections=24)
    cap.apply_translation([0.0, 0.0, 0.5 * h + 0.5 * cap_h - 0.1 * cap_h])
    return _union(body, cap)


NO_HANDLE_BUILDERS: dict[str, Callable[[np.random.Generator], trimesh.Trimesh]] = {
    "ball": _ball, "box": _box, "capsule": _capsule, "apple": _apple, "bottle": _bottle,
    "mustard": _mustard,
}


def no_handle_objects(per_kind: int = 8, seed: int = 0) -> Iterator[tuple[str, trimesh.Trimesh]]:
    """``per_kind`` randomly posed and scaled variations of each no-handle kind.

    Yields
    ------
    (kind, mesh)
    """
    from handlegrasp.synth import random_pose

    for k, (kind, build) in enumerate(NO_HANDLE_BUILDERS.items()):
        for v in range(per_kind):
            rng = np.random.default_rng([int(seed), 2000 + k, v])
            mesh = build(rng)
            rotation, translation, scale = random_pose(rng)
            matrix = np.eye(4)
            matrix[:3, :3], matrix[:3, 3] = scale * rotation, translation
            mesh.apply_transform(matrix)
            yield kind, mesh


@dataclass(frozen=True)
class Row:
    """One object's answer."""

    group: str  # "train", "novel", "holdout" or "no handle"
    kind: str
    has_handle: bool  # the label
    reason: str | None  # the rule's answer (None: handle found)

    @property
    def right(self) -> bool:
        return (self.reason is None) == self.has_handle


def rows(per_object: int = 5, split: str = "train", per_kind: int = 8,
         seed: int = 0) -> Iterator[Row]:
    """Every calibration object through ``find_handle`` and the rule."""
    from handlegrasp.analysis import find_handle
    from handlegrasp.synth import dataset
    from handlegrasp.synth.novel import novel_dataset

    for obj in dataset(split, seed):
        yield Row(split, obj.name, True, find_handle(obj.mesh, seed=0).no_handle)
    for group in ("novel", "holdout"):
        for obj in novel_dataset(per_object, seed, group):
            yield Row(group, obj.name, True, find_handle(obj.mesh, seed=0).no_handle)
    for kind, mesh in no_handle_objects(per_kind, seed):
        yield Row("no handle", kind, False, find_handle(mesh, seed=0).no_handle)


def table(results: list[Row]) -> str:
    """Markdown: per group and kind, how many objects the rule answers as labelled."""
    lines = ["| group | kind | label | right | n | a wrong answer |", "|---|---|---|---|---|---|"]
    keys = sorted({(r.group, r.kind) for r in results}, key=lambda k: (k[0], k[1]))
    for group, kind in keys:
        some = [r for r in results if (r.group, r.kind) == (group, kind)]
        wrong = next((r for r in some if not r.right), None)
        label = "handle" if some[0].has_handle else "no handle"
        example = "" if wrong is None else (wrong.reason or "handle found")
        lines.append(f"| {group} | {kind} | {label} | {sum(r.right for r in some)} | "
                     f"{len(some)} | {example} |")
    lines += ["", "| group | right | n | share |", "|---|---|---|---|"]
    for group in dict.fromkeys(r.group for r in results):
        some = [r for r in results if r.group == group]
        right = sum(r.right for r in some)
        lines.append(f"| {group} | {right} | {len(some)} | {100 * right / len(some):.1f}% |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-object", type=int, default=5, help="novel variations per kind")
    parser.add_argument("--per-kind", type=int, default=8, help="no-handle objects per kind")
    parser.add_argument("--split", default="train", help="template split: train, test, all")
    parser.add_argument("--out", type=Path, default=None, help="also write the table here")
    args = parser.parse_args(argv)
    text = table(list(rows(args.per_object, args.split, args.per_kind)))
    print(text)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
