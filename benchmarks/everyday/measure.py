"""One everyday object planned and scored: did the plan choose the grasped part, are all its
contacts on it, and, when not, which stage lost it (``benchmarks.handle_everyday``'s
docstring defines the stages) and which parts competed, in words.

The plan's parts index the input mesh's faces (``Part.faces``, each once; on an assembly a
face cut by a seam may be in two parts): a part's handle share is over the input faces it
holds (on an assembly, over the fused surface the plan analysed: :func:`analysed_shares`),
and a contact's face is the nearest face among those the plan's parts hold. On an
assembly (closed shells pushed into each other) a contact inside another shell is buried:
no fingertip reaches it, so it is not on the handle whatever face it lies on."""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
import trimesh

from benchmarks.everyday.objects import EverydayObject
from handlegrasp.errors import HandleGraspError

__all__ = ["STAGES", "part_shares", "analysed_shares", "part_text", "winding_numbers",
           "measure_one"]

STAGES = ("ok", "segmentation", "fit/size", "no handle", "choice", "grasp", "plan failed")
INSIDE_WINDING = 0.75  # a point is inside a closed shell (winding 1), not on it (1/2) or out (0)


def winding_numbers(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """(k,) float: the winding number of the closed, outward-wound ``mesh`` about each of the
    (k, 3) ``points`` (1 inside, 0 outside, 1/2 on the surface), the sum of its triangles'
    solid angles (Van Oosterom and Strackee) over 4 pi."""
    d = np.asarray(mesh.triangles)[None] - np.asarray(points, dtype=float)[:, None, None]
    a, b, c = d[:, :, 0], d[:, :, 1], d[:, :, 2]  # (k, F, 3) each
    la, lb, lc = (np.linalg.norm(v, axis=2) for v in (a, b, c))
    numerator = np.einsum("kfi,kfi->kf", a, np.cross(b, c))
    denominator = (la * lb * lc + np.einsum("kfi,kfi->kf", a, b) * lc
                   + np.einsum("kfi,kfi->kf", a, c) * lb + np.einsum("kfi,kfi->kf", b, c) * la)
    return np.arctan2(numerator, denominator).sum(axis=1) / (2 * np.pi)


def part_shares(obj: EverydayObject, parts: Sequence[np.ndarray]) -> list[float]:
    """Per part (its (m,) indices into the input mesh's faces, repeats allowed), the share of
    the area of its distinct faces that lies on the grasped solids."""
    area, on = obj.mesh.area_faces, obj.on_handle
    out = []
    for faces in parts:
        f = np.unique(faces)
        out.append(float(area[f][on[f]].sum() / max(area[f].sum(), 1e-300)))
    return out


def analysed_shares(obj: EverydayObject, plan) -> list[float] | None:
    """Per part of ``plan``, the share of its area on the grasped solids, measured on the surface
    the plan analysed: for an assembly, the union of its shells
    (:func:`handlegrasp.shells.fuse_shells`), each of whose faces lies on one input face, where
    an input face along a seam (a bowl's long sliver where a lug sinks in) is split between
    parts and its whole area would count for each. The analysis is repeated with the plan's
    own settings; None when it does not give the plan's parts and handle again."""
    from handlegrasp.analysis import find_handle

    c = plan.config
    found = find_handle(obj.mesh, c.fit_seed, segment=c.segment, fit_points=c.fit_points,
                        weights=c.weights, load=c.load, handle_method=c.handle_method,
                        fingertip_radius="rule" if c.fingertip_radius is None
                        else c.fingertip_radius)
    index = np.asarray(found.mesh.metadata.get("face_index", np.arange(len(found.mesh.faces))))
    if (len(found.part_faces) != len(plan.parts) or found.handle != plan.handle
            or any(not np.array_equal(np.unique(index[f]), p.faces)
                   for f, p in zip(found.part_faces, plan.parts, strict=True))):
        return None
    area, on = np.asarray(found.mesh.area_faces), obj.on_handle[index]
    return [float(area[f][on[f]].sum() / max(area[f].sum(), 1e-300)) for f in found.part_faces]


def _buried(obj: EverydayObject, points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(k,) bool: on an assembly, the point (on face ``faces[j]``) lies inside a shell other
    than its own (the shells are the faces of one solid label each); never on a fused body."""
    out = np.zeros(len(points), dtype=bool)
    if not obj.assembled:
        return out
    for label in np.unique(obj.solid_labels):
        shell = obj.solid_labels == label
        other = obj.solid_labels[faces] != label
        if other.any():
            mesh = trimesh.Trimesh(obj.mesh.vertices, obj.mesh.faces[shell], process=False)
            out[other] |= winding_numbers(mesh, points[other]) > INSIDE_WINDING
    return out


def part_text(plan, index: int, obj: EverydayObject, share: float | None = None) -> str:
    """One part in words: its index, area (cm^2), share on the handle (``share``, else over its
    input faces), network score, the superquadric's half-sizes (cm) and the solids it mostly
    lies on."""
    faces = np.unique(plan.parts[index].faces)
    part = plan.parts[index]
    area = obj.mesh.area_faces[faces]
    share = part_shares(obj, [faces])[0] if share is None else share
    by_solid = np.bincount(obj.solid_labels[faces], weights=area,
                           minlength=len(obj.solid_names))
    top = [obj.solid_names[i] for i in np.argsort(by_solid)[::-1][:2]
           if by_solid[i] > 0.2 * area.sum()]
    size = ("no fit" if part.superquadric is None else "x".join(
        f"{100 * a:.1f}" for a in sorted(np.asarray(part.superquadric.params[:3]))[::-1]))
    score = "-" if np.isnan(part.score) else f"{part.score:.2f}"
    return (f"#{index} {'+'.join(top) or 'mixed'} ({1e4 * area.sum():.0f} cm2, "
            f"{100 * share:.0f}% handle, score {score}, half-sizes {size} cm)")


def measure_one(obj: EverydayObject, seed: int = 0, method: str | None = None) -> dict:
    """The record of one object: chose, contacts, strategy, no handle, stage, parts, seconds,
    and the chosen and best handle parts in words (``method``: the handle method, None: the
    default of ``plan_grasp``)."""
    from handlegrasp import plan_grasp
    from handlegrasp.geometry import closest_point

    rec: dict = {"name": obj.name, "grasped": obj.grasped, "faces": len(obj.mesh.faces)}
    start = time.perf_counter()
    try:
        plan = (plan_grasp(obj.mesh, seed=seed) if method is None
                else plan_grasp(obj.mesh, seed=seed, handle_method=method))
    except HandleGraspError as err:
        return {**rec, "stage": "plan failed", "chose": False, "contacts": False,
                "contact_share": 0.0, "strategy": "-", "no_handle": False, "parts": 0,
                "seconds": time.perf_counter() - start, "error": f"{type(err).__name__}: {err}"}
    seconds = time.perf_counter() - start
    area, on = obj.mesh.area_faces, obj.on_handle
    part_faces = [np.unique(p.faces) for p in plan.parts]
    share = (analysed_shares(obj, plan) if obj.assembled else None) or part_shares(obj, part_faces)
    handle_parts = [i for i, s in enumerate(share) if s > 0.5]
    planned = np.unique(np.concatenate(part_faces))
    near = planned[closest_point(trimesh.Trimesh(obj.mesh.vertices, obj.mesh.faces[planned],
                                                 process=False), plan.contacts)[2]]
    buried = _buried(obj, np.asarray(plan.contacts, dtype=float), near)
    contact_on = on[near] & ~buried
    chose = plan.handle_found and plan.handle in handle_parts
    contacts = bool(np.all(contact_on))
    if chose and contacts:
        stage = "ok"
    elif not handle_parts:
        stage = "segmentation"
    elif not any(np.isfinite(plan.parts[i].score) for i in handle_parts):
        stage = "fit/size"
    elif not plan.handle_found:
        stage = "no handle"
    else:
        stage = "grasp" if chose else "choice"
    scores = np.array([p.score for p in plan.parts])
    on_area = [float(area[f][on[f]].sum()) for f in part_faces]
    best = max(range(len(plan.parts)), key=lambda i: (share[i] > 0.5, on_area[i]))
    top = int(np.nanargmax(scores)) if np.isfinite(scores).any() else plan.handle
    return {**rec, "stage": stage, "chose": bool(chose), "contacts": contacts,
            "contact_share": float(contact_on.mean()), "buried": int(buried.sum()),
            "strategy": plan.strategy,
            "no_handle": not plan.handle_found, "no_handle_reason": plan.no_handle_reason,
            "parts": len(plan.parts), "handle": plan.handle, "grasp_part": plan.grasp_part,
            "seconds": seconds,
            "chosen_text": part_text(plan, plan.handle, obj, share[plan.handle]),
            "top_text": part_text(plan, top, obj, share[top]),
            "best_text": part_text(plan, best, obj, share[best]),
            "scores": [None if np.isnan(s) else round(float(s), 2) for s in scores],
            "parts_text": [part_text(plan, i, obj, share[i]) for i in range(len(plan.parts))],
            "notes": list(plan.notes)}
