"""Stability of the handle choice: does a perturbed input choose the unperturbed handle part?

Every perturbation keeps the mesh's face order, so parts are compared as face sets: a plan
chooses the same part when the Jaccard overlap (by face count) of its handle part's faces with
the unperturbed (seed 0) plan's is at least :data:`SAME_JACCARD`. Perturbations: seeds 1-9 on
the same mesh; Gaussian vertex noise of sigma (per coordinate) 1e-5 and 1e-4 of the
bounding-box diagonal (1 um and 10 um on a 10 cm object); a float32 round trip of the
vertices; a random rotation and translation (up to one diagonal); a uniform scale about the
origin by 0.1 and by 10, as the same object given in other units: the fingertip radius is
passed in those units too (the default fingertip rule reads the mesh as metres and clips the
radius to a range, so a 1 cm mug gets a fingertip too big to close a grasp on it, which is no
part of the handle choice). A plan that fails (PlanError, ...) counts as not the same.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import trimesh

from benchmarks.handle_real import Method, RealObject, on_faces

__all__ = ["SAME_JACCARD", "TARGET", "perturbations", "jaccard", "stability", "stability_table",
           "synthetic_objects", "overall"]

SAME_JACCARD = 0.9
TARGET = 0.98  # share of perturbed plans that choose the unperturbed part
NOISE = (1e-5, 1e-4)  # sigma per coordinate over the bounding-box diagonal
#: perturb(mesh, rng) -> (mesh, plan seed, plan options)
Perturb = Callable[[trimesh.Trimesh, np.random.Generator], tuple[trimesh.Trimesh, int, dict]]


def _mesh(mesh: trimesh.Trimesh, vertices: np.ndarray) -> trimesh.Trimesh:
    return trimesh.Trimesh(np.asarray(vertices, dtype=float), mesh.faces.copy(), process=False)


def diagonal(mesh: trimesh.Trimesh) -> float:
    return float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))


def _noise(scale: float) -> Perturb:
    def perturb(mesh: trimesh.Trimesh, rng: np.random.Generator) -> tuple[trimesh.Trimesh, int,
                                                                           dict]:
        sigma = scale * diagonal(mesh)
        noise = rng.normal(scale=sigma, size=mesh.vertices.shape)
        return _mesh(mesh, mesh.vertices + noise), 0, {}
    return perturb


def _rigid(mesh: trimesh.Trimesh, rng: np.random.Generator) -> tuple[trimesh.Trimesh, int, dict]:
    from benchmarks.superquadric import random_rotation

    shift = rng.uniform(-1.0, 1.0, 3) * diagonal(mesh)
    return _mesh(mesh, mesh.vertices @ random_rotation(rng).T + shift), 0, {}


def _scale(factor: float) -> Perturb:
    def perturb(mesh: trimesh.Trimesh, rng: np.random.Generator) -> tuple[trimesh.Trimesh, int,
                                                                           dict]:
        from handlegrasp.fingertip import fingertip_radius

        radius = fingertip_radius(float(np.max(mesh.extents))) * factor
        return _mesh(mesh, mesh.vertices * factor), 0, {"fingertip_radius": radius}
    return perturb


def perturbations(seeds: int = 9) -> dict[str, Perturb]:
    """Name -> perturb(mesh, rng) -> (mesh with the same faces in the same order, plan seed)."""
    out: dict[str, Perturb] = {
        f"seed {s}": (lambda mesh, rng, s=s: (mesh, s, {})) for s in range(1, seeds + 1)
    }
    for scale in NOISE:
        out[f"noise {scale:g} diag"] = _noise(scale)
    out["float32 round trip"] = lambda mesh, rng: (
        _mesh(mesh, mesh.vertices.astype(np.float32).astype(np.float64)), 0, {})
    out["rotation + translation"] = _rigid
    out["scale x0.1"], out["scale x10"] = _scale(0.1), _scale(10.0)
    return out


def jaccard(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.unique(a), np.unique(b)
    union = len(np.union1d(a, b))
    return len(np.intersect1d(a, b, assume_unique=True)) / union if union else 1.0


def _handle_faces(plan: object) -> np.ndarray:
    return plan.parts[plan.handle].faces  # type: ignore[attr-defined]


def _plan(method: Method, mesh: trimesh.Trimesh, seed: int, **opts: object) -> object | None:
    from handlegrasp.errors import HandleGraspError

    try:
        return method(mesh, seed, **opts)
    except HandleGraspError:
        return None


def synthetic_objects(count: int = 3) -> list[RealObject]:
    """The first ``count`` synthetic test objects (one template each), true handles known."""
    from benchmarks.corpora.synthetic import SyntheticCorpus

    out = []
    for b in SyntheticCorpus().objects(limit=count):
        mesh, on = b.mesh(), b.face_labels == b.handle_label
        out.append(RealObject(b.name, "synthetic", mesh, on, on_faces(mesh, on), "true handle"))
    return out


def stability(objects: list[RealObject], methods: dict[str, Method], seeds: int = 9,
              base: dict | None = None, rng_seed: int = 0) -> dict:
    """{method: {perturbation: {object name: Jaccard (nan: a plan failed)}}}.

    ``base[method][name]`` may hold the seed-0 plans already made (None: failed).
    """
    out: dict = {}
    for label, method in methods.items():
        table = out.setdefault(label, {})
        for obj in objects:
            known = (base or {}).get(label, {})
            ref = known[obj.name] if obj.name in known else _plan(method, obj.mesh, 0)
            rng = np.random.default_rng([rng_seed, len(obj.mesh.faces)])
            for name, perturb in perturbations(seeds).items():
                mesh, seed, opts = perturb(obj.mesh, rng)
                got = _plan(method, mesh, seed, **opts) if ref is not None else None
                value = float("nan") if got is None else jaccard(_handle_faces(ref),
                                                                 _handle_faces(got))
                table.setdefault(name, {})[obj.name] = value
            flips = [n for n, row in table.items() if not row[obj.name] >= SAME_JACCARD]
            print(f"  stability {label[:20]} {obj.name:26s} changed: {flips or '-'}", flush=True)
    return out


def overall(result: dict) -> dict[str, float]:
    """Method -> share of all (perturbation, object) plans that keep the unperturbed part."""
    return {m: float(np.mean([v >= SAME_JACCARD for row in rows.values() for v in row.values()]))
            for m, rows in result.items()}


def stability_table(result: dict, objects: list[RealObject]) -> str:
    """Perturbations x methods: share of objects that keep the unperturbed part; who changed."""
    names = list(result)
    lines = ["| perturbation | " + " | ".join(f"{m}: same part" for m in names)
             + " | changed (first method) |", "|---|" + "---|" * (len(names) + 1)]
    rows = list(result[names[0]]) if names else []
    totals = {m: [] for m in names}
    for row in rows:
        cells = []
        for m in names:
            same = [v >= SAME_JACCARD for v in result[m][row].values()]
            totals[m] += same
            cells.append(f"{100 * np.mean(same):.0f}% ({sum(same)}/{len(same)})")
        changed = [f"{k} ({v:.2f})" for k, v in result[names[0]][row].items()
                   if not v >= SAME_JACCARD]
        lines.append(f"| {row} | " + " | ".join(cells) + f" | {', '.join(changed) or '-'} |")
    cells = [f"**{100 * np.mean(t):.1f}%** ({sum(t)}/{len(t)})" for t in totals.values()]
    lines.append("| **all** | " + " | ".join(cells) + " | |")
    sets = sorted({o.set for o in objects})
    for s in sets:
        members = {o.name for o in objects if o.set == s}
        cells = []
        for m in names:
            same = [v >= SAME_JACCARD for row in rows for k, v in result[m][row].items()
                    if k in members]
            cells.append(f"{100 * np.mean(same):.1f}% ({sum(same)}/{len(same)})")
        lines.append(f"| all, {s} only | " + " | ".join(cells) + " | |")
    return "\n".join(lines)
