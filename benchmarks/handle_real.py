"""Real objects for the handle benchmark: Princeton cups with labelled handle faces and YCB
handle objects with a measured grip region (``benchmarks/handle_regions.toml``).

Each object is planned on the mesh the bench uses (``benchmarks.corpora``: simplified to at
most ``MAX_FACES`` faces; the cups, in arbitrary units, rescaled to a 0.10 m longest extent).
A cup's contact is on the handle when its nearest face of the original OFF mesh
(:func:`handlegrasp.geometry.closest_point`) is a labelled handle face; a YCB contact when it
lies in the grip region. A planning-mesh face is on a cup's handle when the nearest OFF face
centroid is (for the area shares only). Validation data: never train or tune on it.

Methods are named callables ``(mesh, seed, **opts) -> GraspPlan``; each is a column of the tables.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from benchmarks.corpora.base import realistic_size, rescale, simplify
from benchmarks.corpora.folder import off_in_frame, psb_seg_dir, read_handles, transfer_faces
from benchmarks.regions import load_regions

#: ``method(mesh, seed, **opts) -> handlegrasp.GraspPlan``; opts are plan_grasp's (the
#: stability table passes ``fingertip_radius`` for a mesh given in other units)
Method = Callable[..., object]


def _method(name: str) -> Method:
    def plan(mesh: trimesh.Trimesh, seed: int, **opts: object) -> object:
        from handlegrasp import plan_grasp

        return plan_grasp(mesh, seed=seed, handle_method=name, **opts)
    return plan


#: column name -> planner (``plan_grasp(..., handle_method=...)``); a method is one more entry
METHODS: dict[str, Method] = {
    "paper (HandleNet, 8-number code)": _method("paper"),
    "thin-part (net + thin-part rule)": _method("thin-part"),
    "geometric (default: + stand-out rule)": _method("geometric"),
}


@dataclass
class RealObject:
    """A mesh to plan on, the handle faces on it, and a test of contact points."""

    name: str
    set: str  # "psb cups" or "ycb"
    mesh: trimesh.Trimesh
    face_on: np.ndarray  # (F,) bool: planning-mesh faces on the handle
    contacts_on: Callable[[np.ndarray], np.ndarray]  # (k, 3) points -> (k,) bool
    grip: str = ""


def ycb_mesh(name: str) -> trimesh.Trimesh:
    """A YCB object as the bench plans on it (``simplify(load_mesh(path))``)."""
    from benchmarks.corpora.ycb import ycb_dir
    from handlegrasp.mesh import load_mesh

    return simplify(load_mesh(ycb_dir() / f"{name}.stl"))


def ycb_objects() -> tuple[list[RealObject], str | None]:
    """The labelled YCB objects, or [] and why not."""
    try:
        from benchmarks.corpora.ycb import ycb_dir

        folder = ycb_dir()
    except ImportError as exc:
        return [], f"skipped: {exc}"
    out = []
    for name, region in load_regions().items():
        if not (folder / f"{name}.stl").is_file():
            return [], f"skipped: {name} not in {folder}"
        mesh = ycb_mesh(name)
        out.append(RealObject(name, "ycb", mesh, region.contains(mesh.triangles_center),
                              region.contains, region.grip))
    return out, None


def on_faces(mesh: trimesh.Trimesh, faces: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """A test of points: is the nearest face of ``mesh`` (``closest_point``) in ``faces``
    ((F,) bool)?"""
    from handlegrasp.geometry import closest_point

    def test(points: np.ndarray) -> np.ndarray:
        return faces[closest_point(mesh, np.asarray(points, dtype=float).reshape(-1, 3))[2]]
    return test


def cup_objects(root: Path | None = None,
                limit: int | None = None) -> tuple[list[RealObject], str | None]:
    """The (first ``limit``) Princeton cups of ``handles.json``, or [] and why not."""
    from handlegrasp.mesh import load_mesh

    root = psb_seg_dir() if root is None else Path(root)
    labels = root / "handles.json"
    if not labels.is_file():
        return [], f"skipped: data not found ({labels})"
    out = []
    for key, faces in list(read_handles(root).items())[:limit]:
        path = root / "off" / f"{key}.off"
        prepared = simplify(load_mesh(path))
        mesh, factor = rescale(prepared, realistic_size("cup"))
        original = off_in_frame(path, prepared.bounds.mean(axis=0), factor)
        handle = np.zeros(len(original.faces), dtype=bool)
        handle[faces] = True
        out.append(RealObject(f"cup {key}", "psb cups", mesh,
                              transfer_faces(original, handle, mesh),
                              on_faces(original, handle), "the handle loop"))
    return out, None


def score(obj: RealObject, plan: object) -> dict:
    """Contacts on the handle, the chosen part's area share on it, the handle part's score."""
    area = obj.mesh.area_faces
    parts = plan.parts  # type: ignore[attr-defined]
    on = [float(area[p.faces][obj.face_on[p.faces]].sum()) for p in parts]
    share = [o / max(float(area[p.faces].sum()), 1e-300) for o, p in zip(on, parts, strict=True)]
    handle_part = int(np.argmax(on))  # the part holding most of the handle's area
    scores = np.array([p.score for p in parts], dtype=float)
    others = np.delete(scores, handle_part)
    inside = obj.contacts_on(np.asarray(plan.contacts))  # type: ignore[attr-defined]
    return {
        "parts": len(parts), "chosen": int(plan.handle),  # type: ignore[attr-defined]
        "grasp_part": int(plan.grasp_part),  # type: ignore[attr-defined]
        "share": share[int(plan.handle)],  # type: ignore[attr-defined]
        "handle_part": handle_part, "handle_score": float(scores[handle_part]),
        "other_score": float(np.nanmax(others)) if len(others) else float("nan"),
        "on": int(inside.sum()), "n": len(inside), "hit": bool(inside.all()),
    }


def run(objects: list[RealObject], methods: dict[str, Method], seed: int = 0,
        plans: dict | None = None) -> dict:
    """{method: {object name: score dict, or {"error": text}}}; the plans (None: failed) go to
    ``plans[method][name]`` when given."""
    from handlegrasp.errors import HandleGraspError

    out: dict = {}
    for label, method in methods.items():
        rows = out.setdefault(label, {})
        for obj in objects:
            plan = None
            try:
                plan = method(obj.mesh, seed)
                rows[obj.name] = score(obj, plan)
            except HandleGraspError as exc:
                rows[obj.name] = {"error": str(exc).splitlines()[0][:100]}
            if plans is not None:
                plans.setdefault(label, {})[obj.name] = plan
            r = rows[obj.name]
            word = "error" if "error" in r else ("hit" if r["hit"] else "miss")
            print(f"  {label[:20]} {obj.name:26s} {word}", flush=True)
    return out


def _cell(r: dict) -> str:
    if "error" in r:
        return f"error: {r['error']}"
    return f"{'**yes**' if r['hit'] else 'no'} ({r['on']}/{r['n']})"


def side_by_side(objects: list[RealObject], results: dict, skipped: str | None) -> str:
    """Objects x methods: all contacts on the handle? (contacts on it / all), and k of n."""
    names = list(results)
    lines = ["| object | grip | " + " | ".join(names) + " |",
             "|---|---|" + "---|" * len(names)]
    if skipped:
        return "\n".join([*lines, f"| {skipped} | |" + " |" * len(names)])
    for obj in objects:
        lines.append(f"| {obj.name} | {obj.grip} | "
                     + " | ".join(_cell(results[m][obj.name]) for m in names) + " |")
    hits = [sum(bool(r.get("hit")) for r in results[m].values()) for m in names]
    lines.append("| **all 4 contacts on the handle** | | "
                 + " | ".join(f"**{h} of {len(objects)}**" for h in hits) + " |")
    return "\n".join(lines)


def detail(objects: list[RealObject], rows: dict) -> str:
    """One method's parts: chosen part's share on the handle, handle part's score vs others."""
    lines = ["| object | parts | chosen (grasped) | chosen part: area share on handle "
             "| handle part | its score | best other score | contacts on handle |",
             "|---|---|---|---|---|---|---|---|"]
    for obj in objects:
        r = rows[obj.name]
        if "error" in r:
            lines.append(f"| {obj.name} | error: {r['error']} | | | | | | |")
            continue
        grasped = "" if r["grasp_part"] == r["chosen"] else f" ({r['grasp_part']})"
        lines.append(f"| {obj.name} | {r['parts']} | {r['chosen']}{grasped} | "
                     f"{100 * r['share']:.0f}% | {r['handle_part']} | {r['handle_score']:.3f} | "
                     f"{r['other_score']:.3f} | {r['on']}/{r['n']} |")
    return "\n".join(lines)


def real_section(methods: dict[str, Method] = METHODS, seed: int = 0,
                 plans: dict | None = None) -> tuple[str, list[RealObject]]:
    """The markdown of the real-object rows (each set skipped cleanly when its data is absent)
    and the objects planned; their plans go to ``plans`` when given."""
    parts: list[str] = []
    planned: list[RealObject] = []
    for title, (objects, skipped) in (
        ("Princeton cups (psb-seg handles.json)", cup_objects()),
        ("YCB handle objects (grip regions of benchmarks/handle_regions.toml)", ycb_objects()),
    ):
        print(f"  real: {title}", flush=True)
        results = {m: {} for m in methods} if skipped else run(objects, methods, seed, plans)
        planned += objects
        parts += [f"## {title}, seed {seed}", "", side_by_side(objects, results, skipped), ""]
        if not skipped:
            for m in methods:
                parts += [f"{m}: parts (handle part = the part holding most of the handle's "
                          "area; scores are HandleNet's):", "", detail(objects, results[m]), ""]
    return "\n".join(parts), planned
