"""A rerun recording of a grasp plan: the mesh coloured by part, each part's superquadric, the
handle highlighted, the contacts and their friction cones.

rerun is imported here, on use; nothing in the maths imports this module.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.errors import MissingExtraError

if TYPE_CHECKING:
    from handlegrasp.mesh import MeshSource
    from handlegrasp.plan import GraspPlan

__all__ = ["log_plan", "part_colors"]

HANDLE_COLOR = (230, 60, 40, 255)


def part_colors(n: int) -> np.ndarray:
    """(n, 4) uint8 distinct colours (golden-angle hues)."""
    import colorsys

    hues = (np.arange(n) * 0.618034) % 1.0
    rgb = np.array([colorsys.hsv_to_rgb(h, 0.45, 0.85) for h in hues]) * 255
    return np.concatenate([rgb, np.full((n, 1), 255)], axis=1).astype(np.uint8)


def _rerun():  # type: ignore[no-untyped-def]
    try:
        import rerun as rr
    except ImportError as exc:  # pragma: no cover - rerun-sdk is a dependency
        raise MissingExtraError(
            "rerun-sdk is needed for recordings: pip install rerun-sdk"
        ) from exc
    return rr


def log_plan(mesh_or_path: MeshSource, plan: GraspPlan, path: str | Path, *,
             cone_length: float | None = None) -> Path:
    """Write a rerun recording (.rrd) of ``plan`` on its mesh; returns the path."""
    from handlegrasp.forceclosure import friction_cone
    from handlegrasp.mesh import load_mesh

    rr = _rerun()
    mesh = load_mesh(mesh_or_path)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream("handlegrasp-plan")
    rec.save(str(path))
    rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    colors = part_colors(len(plan.parts))
    face_colors = np.tile(np.array([128, 128, 128, 255], np.uint8), (len(mesh.faces), 1))
    given = mesh.metadata.get("face_index", range(len(mesh.faces)))
    index = {int(f): i for i, f in enumerate(given)}
    for i, part in enumerate(plan.parts):
        rows = [index[int(f)] for f in part.faces if int(f) in index]
        face_colors[rows] = HANDLE_COLOR if i == plan.handle else colors[i]
    # per-face colours: unshare the vertices so each face carries its own
    tri = np.asarray(mesh.vertices)[np.asarray(mesh.faces)].reshape(-1, 3)
    rec.log("object/mesh", rr.Mesh3D(vertex_positions=tri,
                                     triangle_indices=np.arange(len(tri)).reshape(-1, 3),
                                     vertex_colors=np.repeat(face_colors, 3, axis=0)), static=True)
    for i, part in enumerate(plan.parts):
        if part.superquadric is None:
            continue
        sq_mesh = part.superquadric.to_mesh(24)
        color = HANDLE_COLOR if i == plan.handle else colors[i]
        rec.log(f"object/parts/{i}", rr.Mesh3D(vertex_positions=sq_mesh.vertices,
                                               triangle_indices=sq_mesh.faces,
                                               albedo_factor=(*color[:3], 110)), static=True)
    size = float(np.linalg.norm(mesh.extents))
    length = cone_length if cone_length is not None else 0.15 * size
    rec.log("grasp/contacts", rr.Points3D(plan.contacts, radii=0.01 * size,
                                          colors=(250, 220, 30)), static=True)
    edges = friction_cone(plan.normals, plan.mu, 8)  # (n, m, 3) unit force directions
    n, m, _ = edges.shape
    origins = np.repeat(plan.contacts, m, axis=0)
    rec.log("grasp/cones", rr.Arrows3D(vectors=-edges.reshape(-1, 3) * length, origins=origins,
                                       colors=(250, 220, 30, 160)), static=True)
    rec.log("grasp/normals", rr.Arrows3D(vectors=plan.normals * length, origins=plan.contacts,
                                         colors=(40, 120, 250)), static=True)
    rec.log("grasp/summary", rr.TextDocument(
        (f"handle: part {plan.handle} of {len(plan.parts)}" if plan.handle_found
         else f"no handle found: {plan.no_handle_reason}; grasped part {plan.grasp_part}")
        + f"; force closure {plan.force_closure}"),
        static=True)
    rec.flush()
    return path
