"""Superquadric fits on real parts: every part of the Princeton cups and the YCB handle objects,
as the pipeline segments them (:func:`handlegrasp.analysis.find_handle`, seed 0, on the meshes of
:mod:`benchmarks.handle_real`), against its fitted superquadric.

The distance is the two-way point-to-plane Chamfer distance of
:func:`handlegrasp.superquadric.chamfer_distance`, between area-uniform samples of the part's
faces (normals: the face normals) and of the superquadric's surface, over the bounding-box
diagonal of the whole object. A part is an open patch cut out of the surface while its
superquadric is closed, so the superquadric-to-part half also counts the part's cut-open ends.
Parts whose fit failed are counted apart.
"""

from __future__ import annotations

import numpy as np
import trimesh

from benchmarks.handle_real import RealObject, cup_objects, ycb_objects

__all__ = ["SAMPLES", "TARGET", "part_chamfer", "real_parts_row"]

SAMPLES = 5000  # points per surface (the part's and the superquadric's)
TARGET = {"median": 0.01, "p90": 0.03}  # of the object's bounding-box diagonal


def part_chamfer(mesh: trimesh.Trimesh, faces: np.ndarray, sq: object,
                 rng: np.random.Generator, n: int = SAMPLES) -> float:
    """Two-way point-to-plane Chamfer distance between ``mesh``'s ``faces`` and ``sq``: ``n``
    area-uniform samples of the faces (:func:`handlegrasp.sampling.sample_triangles`, the face
    normals at them) against ``sq``'s surface (:func:`benchmarks.tubes.points_chamfer`)."""
    from benchmarks.tubes import points_chamfer
    from handlegrasp.sampling import sample_triangles

    faces = np.asarray(faces)
    points, rows = sample_triangles(mesh.triangles[faces], n, rng, areas=mesh.area_faces[faces])
    return points_chamfer(points, mesh.face_normals[faces[rows]], sq, rng, n)


def _errors(objects: list[RealObject], rng: np.random.Generator) -> tuple[list[float], int, dict]:
    from handlegrasp.analysis import find_handle
    from handlegrasp.errors import HandleGraspError

    errors, failed, worst = [], 0, {}
    for obj in objects:
        try:
            found = find_handle(obj.mesh, seed=0)
        except HandleGraspError:
            failed += 1
            continue
        unit = found.unit
        diag = float(np.linalg.norm(np.ptp(unit.vertices, axis=0)))
        for i, (faces, sq) in enumerate(zip(found.part_faces, found.fitted, strict=True)):
            if sq is None:
                failed += 1
                continue
            errors.append(part_chamfer(unit, np.asarray(faces), sq, rng) / diag)
            if errors[-1] > worst.get(obj.name, (0.0, -1))[0]:
                worst[obj.name] = (errors[-1], i)
        print(f"  real parts {obj.name:26s} {len(found.part_faces)} parts", flush=True)
    return errors, failed, worst


def real_parts_row(seed: int = 0) -> list[str]:
    """Markdown lines: the real-parts table (median, p90, count), or why it was skipped."""
    rng = np.random.default_rng(seed)
    lines = ["| parts of | count | median Chamfer/diag | p90 Chamfer/diag | no fit | "
             "worst parts |", "|---|---|---|---|---|---|"]
    total: list[float] = []
    for title, (objects, skipped) in (("Princeton cups (13)", cup_objects()),
                                      ("YCB handle objects (11)", ycb_objects())):
        if skipped:
            lines.append(f"| {title} | {skipped} | | | | |")
            continue
        errors, failed, worst = _errors(objects, rng)
        total += errors
        top = sorted(worst.items(), key=lambda kv: -kv[1][0])[:3]
        names = ", ".join(f"{k} part {i} {100 * e:.1f}%" for k, (e, i) in top)
        lines.append(f"| {title} | {len(errors)} | {100 * np.median(errors):.2f}% | "
                     f"{100 * np.percentile(errors, 90):.2f}% | {failed} | {names} |")
    if total:
        med, p90 = float(np.median(total)), float(np.percentile(total, 90))
        met = med <= TARGET["median"] and p90 <= TARGET["p90"]
        lines.append(f"| **all** | {len(total)} | **{100 * med:.2f}%** | **{100 * p90:.2f}%** | "
                     f"| target median <= 1%, p90 <= 3%: {'met' if met else 'NOT met'} |")
    return ["## Real parts (pipeline segmentation, seed 0)", "", " ".join(__doc__.split()), "",
            *lines, ""]
