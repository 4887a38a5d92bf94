"""Planning from one depth view: plan_grasp's time on a 20,000-point cloud, and handle contacts
on random noisy views of the synthetic and YCB objects (:mod:`benchmarks.views`).

``python -m benchmarks.single_view [--corpus synthetic --corpus ycb] [--limit 12] [--views 2]``
prints two markdown tables and writes them to ``results/single_view.md``. A view counts as
"handle visible" when at least half of what one view can see of the true handle is seen: a
quarter of its area (:data:`VISIBLE_SHARE`; a closed part shows at most about half its surface
to one camera) faces the camera unoccluded (face centres within 2 mm of the exact depth).

Each half-visible view whose contacts are not all on the handle is put down to the first stage
that lost it (:func:`loss_stage`): the segmentation (no candidate part lies mostly on the true
handle), the choice (one does, another was chosen), the no-handle rule (the chosen part is the
handle, but the plan says no handle is visible and grasps the body) or the contacts (the plan
knew the handle and still put contacts off it). A third table counts them.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from .views import NoiseModel, intrinsics, look_at, rasterise, render_view

VISIBLE_ATOL = 0.002
VISIBLE_SHARE = 0.25
PART_ON_HANDLE = 0.5  # a view's part is the handle's when at least half its area lies on it
STAGES = ("on the handle", "segmentation", "choice", "no-handle rule", "contacts")
TIMING_POINTS = 20_000


def timing(repeats: int = 5) -> str:
    """Median plan_grasp wall and CPU time on a 20,000-point cloud of the synthetic mug and on
    its depth image, seeds 0..repeats-1 (plans that fail are timed too, and counted)."""
    from handlegrasp import PointCloud, plan_grasp
    from handlegrasp.depth import DepthView
    from handlegrasp.errors import HandleGraspError
    from handlegrasp.synth import make_object

    mug = make_object("mug", 40).mesh
    centre = np.asarray(mug.vertices).mean(axis=0)
    shape = (480, 640)
    K = intrinsics(shape)
    pose = look_at(centre + [0.05, -0.28, 0.16], centre)
    view = DepthView(rasterise(mug.vertices, mug.faces, pose, K, shape), K, pose)
    full = view.point_cloud()
    pick = np.random.default_rng(0).choice(len(full), TIMING_POINTS, replace=False)
    cloud = PointCloud(full.points[pick], camera=full.camera)
    lines = [f"| input | points | wall s (median of {repeats}) | CPU s | plans failed | stages of "
             "the plans made (s, median) |", "|---|---|---|---|---|---|"]
    for name, source, n in (("cloud (view-plane Delaunay)", cloud, len(cloud)),
                            ("depth image (grid)", view, int(view.valid.sum()))):
        runs, wall, cpu, failed = [], [], [], 0
        for seed in range(repeats):
            start, start_cpu = time.perf_counter(), time.process_time()
            try:
                runs.append(plan_grasp(source, seed=seed).timings)
            except HandleGraspError:  # timed too: a failed search is the slow path
                failed += 1
            wall.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
        stages = ", ".join(f"{k} {float(np.median([r[k] for r in runs])):.2f}"
                           for k in (runs[0] if runs else {}) if k != "total")
        lines.append(f"| {name} | {n:,} | {np.median(wall):.2f} | {np.median(cpu):.2f} | "
                     f"{failed} | {stages} |")
    return "\n".join(lines)


def handle_visible(obj, view) -> float:  # type: ignore[no-untyped-def]
    """Share of the true handle's area whose faces the view sees (exact depth)."""
    mesh = obj.mesh()
    handle = obj.face_labels == obj.handle_label
    pose, K = view.camera_to_world, view.K
    exact = rasterise(mesh.vertices, mesh.faces, pose, K, view.depth.shape)
    centres = (np.asarray(mesh.triangles_center) - pose[:3, 3]) @ pose[:3, :3]
    normals = np.asarray(mesh.face_normals) @ pose[:3, :3]
    u = np.round(K[0, 0] * centres[:, 0] / centres[:, 2] + K[0, 2]).astype(int)
    v = np.round(K[1, 1] * centres[:, 1] / centres[:, 2] + K[1, 2]).astype(int)
    h, w = exact.shape
    inside = (centres[:, 2] > 0) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    seen = np.zeros(len(centres), bool)
    seen[inside] = np.abs(exact[v[inside], u[inside]] - centres[inside, 2]) < VISIBLE_ATOL
    seen &= (normals * centres).sum(1) < 0
    area = np.asarray(mesh.area_faces)
    return float(area[handle & seen].sum() / max(area[handle].sum(), 1e-12))


def part_handle_shares(obj, mesh, plan, surface) -> np.ndarray:  # type: ignore[no-untyped-def]
    """(S,) float: share of each plan part's area whose faces of the view's ``surface`` (the
    mesh the plan's part faces index) lie nearest a face of the true handle (by face centres)."""
    from scipy.spatial import cKDTree

    nearest = cKDTree(np.asarray(mesh.triangles_center)).query(
        np.asarray(surface.triangles_center))[1]
    on = obj.face_labels[nearest] == obj.handle_label
    area = np.asarray(surface.area_faces)
    return np.array([float(area[p.faces][on[p.faces]].sum() / max(area[p.faces].sum(), 1e-12))
                     for p in plan.parts])


def loss_stage(rate: float, shares: np.ndarray, candidates: list[int], chosen: int,
               handle_found: bool) -> str:
    """The first stage that lost the handle on a view (one of :data:`STAGES`).

    ``rate`` is the share of contacts on the true handle, ``shares`` (S,) each part's share of
    area on it, ``candidates`` the parts the choice was among and ``chosen`` the part it chose.
    "contacts" also holds the plans that went off the handle by design: a braced grasp (a
    finger on the body) and a grasp on another part after none closed on the handle.
    """
    if rate >= 1.0:
        return "on the handle"
    if not any(shares[i] >= PART_ON_HANDLE for i in candidates):
        return "segmentation"
    if shares[chosen] < PART_ON_HANDLE:
        return "choice"
    return "contacts" if handle_found else "no-handle rule"


def handle_contacts(corpora: list[str], limit: int, views: int, seed: int) -> str:
    """Per object: views, views with the handle half visible, plans, handle-contact rate."""
    from benchmarks.corpora import get_corpus
    from benchmarks.placement import handle_contact_rate
    from handlegrasp import plan_grasp
    from handlegrasp.errors import HandleGraspError
    from handlegrasp.view_surface import single_view_input

    lines = ["| object | views | handle visible | planned | handle contacts (visible "
             "views) | handle found | plan s (median) |", "|---|---|---|---|---|---|---|"]
    totals: dict = {"visible": 0, "rate": []}
    stages: dict[str, int] = dict.fromkeys(STAGES, 0)
    for name in corpora:
        for obj in get_corpus(name).objects(limit):
            if not obj.labelled or not obj.has_handle:
                continue
            mesh = obj.mesh()
            rng = np.random.default_rng([seed, sum(map(ord, obj.name))])
            n_vis, n_ok, rates, found, secs = 0, 0, [], 0, []
            for _ in range(views):
                try:
                    view = render_view(mesh, rng, NoiseModel())
                except HandleGraspError:  # the object covers too few pixels
                    continue
                visible = handle_visible(obj, view) >= VISIBLE_SHARE
                n_vis += visible
                try:
                    start = time.perf_counter()
                    plan = plan_grasp(view, seed=0)
                    secs.append(time.perf_counter() - start)
                except HandleGraspError:
                    continue
                n_ok += 1
                found += plan.handle_found
                if visible:
                    rates.append(handle_contact_rate(obj, mesh, plan.contacts))
                    surface = single_view_input(view).world_mesh()  # type: ignore[union-attr]
                    shares = part_handle_shares(obj, mesh, plan, surface)
                    candidates = [i for i, p in enumerate(plan.parts) if np.isfinite(p.score)]
                    stages[loss_stage(rates[-1], shares, candidates or [plan.handle],
                                      plan.handle, plan.handle_found)] += 1
            totals["visible"] += n_vis
            totals["rate"] += rates
            rate = f"{np.mean(rates):.0%} ({len(rates)})" if rates else "-"
            lines.append(f"| {obj.corpus}/{obj.name} | {views} | {n_vis} | {n_ok} | {rate} | "
                         f"{found} | {np.median(secs) if secs else float('nan'):.2f} |")
    rate = np.mean(totals["rate"]) if totals["rate"] else float("nan")
    lines.append(f"| **all** | | {totals['visible']} | | **{rate:.1%}** "
                 f"({len(totals['rate'])} planned visible views) | | |")
    n = max(len(totals["rate"]), 1)
    lines += ["", "Where the half-visible views lost the handle (the first stage that lost it; "
              "see the module docstring):", "", "| " + " | ".join(STAGES) + " |",
              "|" + "---|" * len(STAGES),
              "| " + " | ".join(f"{stages[k]} ({stages[k] / n:.0%})" for k in STAGES) + " |"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.single_view")
    parser.add_argument("--corpus", action="append", help="default: synthetic and ycb")
    parser.add_argument("--limit", type=int, default=12)
    parser.add_argument("--views", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-timing", action="store_true")
    args = parser.parse_args(argv)
    parts = []
    if not args.no_timing:
        parts.append("## plan_grasp on a 20,000-point view\n\n" + timing())
        print(parts[-1], flush=True)
    parts.append("## handle contacts on noisy single views\n\n" + handle_contacts(
        args.corpus or ["synthetic", "ycb"], args.limit, args.views, args.seed))
    print(parts[-1])
    out = Path("results")
    out.mkdir(exist_ok=True)
    (out / "single_view.md").write_text("\n\n".join(parts) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
