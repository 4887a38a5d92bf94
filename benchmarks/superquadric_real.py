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
    """Two-way point-to-plane Chamfer distance between ``mesh``'s ``faces`` and ``sq``."""
    from scipy.spatial import cKDTree

    from handlegrasp.superquadric import surface_normals

    area = mesh.area_faces[faces]
    pick = faces[rng.choice(len(faces), size=n, p=area / area.sum())]
    u, v = rng.random((2, n))
    flip = u + v > 1
    u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
    tri = mesh.triangles[pick]
    pa = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
    na = mesh.face_normals[pick]
    pb = sq.sample_surface(n, rng)  # type: ignore[attr-defined]
    nb = surface_normals(sq, pb)  # type: ignore[arg-type]
    _, ib = cKDTree(pb).query(pa)
    _, ia = cKDTree(pa).query(pb)
    da = np.abs(np.einsum("ij,ij->i", pa - pb[ib], nb[ib]))
    db = np.abs(np.einsum("ij,ij->i", pb - pa[ia], na[ia]))
    return 0.5 * (float(da.mean()) + float(db.mean()))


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
