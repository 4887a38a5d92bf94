"""The bench's view modes: plan on the whole mesh (``full``) or on one noisy depth view of it
(``single``); the trial always executes on the whole object.

In ``single`` mode a trial renders the object as it rests on the table from a camera drawn
from the trial's seed (:func:`benchmarks.views.render_view`, with its noise model; the table is
never drawn, so no table pixel reaches the planner), and the planner sees only what the view
gives:

- ``handle``: the depth view itself (:class:`handlegrasp.depth.DepthView`), as ``plan_grasp``
  takes it: contacts on the observed surface or on the unseen side of its parts' fitted
  superquadrics (:mod:`handlegrasp.view_completion`);
- ``handle-hull`` and ``random``: the open surface triangulated on the depth grid
  (:func:`handlegrasp.view_surface.grid_mesh`), so every contact lies on the observed surface;
- the hull baselines (``hull-random``, ``hull-best``): the convex hull of the visible points.

Records of a single-view trial carry the planner's name with :data:`SINGLE_SUFFIX`
(``handle@single``), so every table of the report shows them beside the full-mesh rows, with
the same trial seeds (paired).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import trimesh

from benchmarks.errors import BenchError
from handlegrasp.depth import DepthView
from handlegrasp.errors import choices

__all__ = ["VIEW_MODES", "SINGLE_SUFFIX", "views_of", "planner_label", "planning_mesh",
           "HULL_PLANNERS", "VIEW_PLANNERS", "HULL_SEEN_TOL", "seen_on_hull", "side_by_side"]

VIEW_MODES = ("full", "single", "both")
SINGLE_SUFFIX = "@single"
#: planners that get the convex hull of the visible points instead of the open view surface
HULL_PLANNERS = ("hull-random", "hull-best")
#: planners that get the depth view itself (``plan_grasp`` reconstructs and completes it)
VIEW_PLANNERS = ("handle",)
#: a hull baseline's contact this close to a visible point was seen (the views' axial noise is
#: 1.2 mm at 0.4 m, their pixels about 1 mm apart at 0.6 m)
HULL_SEEN_TOL = 0.003  # m


def views_of(mode: str) -> tuple[str, ...]:
    """The views a ``--view`` mode runs: ``("full",)``, ``("single",)`` or both."""
    if mode not in VIEW_MODES:
        raise BenchError(f"unknown view mode {mode!r}; valid are {choices(VIEW_MODES)}")
    return ("full", "single") if mode == "both" else (mode,)


def planner_label(planner: str, view: str) -> str:
    """The name a record carries: the planner's, with ``@single`` for a single view."""
    return planner if view == "full" else planner + SINGLE_SUFFIX


def planning_mesh(mesh: trimesh.Trimesh, planner: str, seed: int
                  ) -> tuple[trimesh.Trimesh | DepthView, dict[str, Any]]:
    """What ``planner`` sees of ``mesh`` (metres, +z up) in a single view drawn from the
    trial's ``seed`` (a mesh, or for :data:`VIEW_PLANNERS` the depth view), and facts for the
    record (pixels seen, camera position)."""
    from handlegrasp.view_surface import grid_mesh

    from .views import render_view

    view = render_view(mesh, np.random.default_rng([seed, 2]))
    info: dict[str, Any] = {"view": "single", "pixels": int(view.valid.sum()),
                            "camera": np.round(view.camera, 4).tolist()}
    if planner in HULL_PLANNERS:
        points = view.point_cloud().points
        hull = trimesh.convex.convex_hull(points)
        hull.metadata["view_points"] = points  # for seen_on_hull: which contacts were seen
        info["surface"] = "convex hull of the visible points"
        return hull, info
    if planner in VIEW_PLANNERS:
        info["surface"] = "the depth view (plan_grasp's grid surface and fitted unseen side)"
        return view, info
    surface = grid_mesh(view)
    info["surface"] = f"open depth-grid surface, {len(surface.faces)} faces"
    return surface, info


def seen_on_hull(seen: trimesh.Trimesh | DepthView, contacts: np.ndarray) -> np.ndarray | None:
    """(n,) bool: which of the ``(n, 3)`` contacts a hull baseline planned on the convex hull of
    a view's points (``planning_mesh``) lie within :data:`HULL_SEEN_TOL` of a visible point;
    None for any other planning surface. The others lie on hull faces that bridge what the
    camera did not see: guesses, as a ``handle`` contact on a fitted unseen side is, and the
    trial treats them alike (``benchmarks.placement.perturb_hand``,
    ``TrialConfig.guess_search``)."""
    points = getattr(seen, "metadata", {}).get("view_points")
    if points is None:
        return None
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(points).query(np.asarray(contacts, dtype=float).reshape(-1, 3))
    return dist <= HULL_SEEN_TOL


def side_by_side(records: list[dict[str, Any]]) -> str:
    """A markdown table: per planner and corpus, success and handle contacts, full and single
    view, over the same trial seeds."""
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for r in records:
        name = str(r["planner"])
        view = "single" if name.endswith(SINGLE_SUFFIX) else "full"
        base = name.removesuffix(SINGLE_SUFFIX)
        groups.setdefault((base, str(r["corpus"]), view), []).append(r)
    lines = ["| planner | corpus | full: success | single: success | single / full | full: "
             "handle contacts | single: handle contacts | single: plan failed |",
             "|---|---|---|---|---|---|---|---|"]

    def rate(rs: list[dict[str, Any]], key: str) -> float:
        values = [float(r[key]) for r in rs if r.get(key) is not None]
        return float(np.mean(values)) if values else float("nan")

    def cell(value: float, form: str) -> str:  # "-" where nothing was measured
        return "-" if not np.isfinite(value) else format(value, form)

    for base, corpus in sorted({(b, c) for b, c, _ in groups}):
        full = groups.get((base, corpus, "full"), [])
        single = groups.get((base, corpus, "single"), [])
        s_full, s_single = rate(full, "success"), rate(single, "success")
        ratio = s_single / s_full if s_full > 0 else float("nan")
        failed = sum(r.get("status") == "plan_failed" for r in single)
        lines.append(f"| {base} | {corpus} | {cell(s_full, '.1%')} ({len(full)}) | "
                     f"{cell(s_single, '.1%')} ({len(single)}) | {cell(ratio, '.2f')} | "
                     f"{cell(rate(full, 'handle_contact_rate'), '.1%')} | "
                     f"{cell(rate(single, 'handle_contact_rate'), '.1%')} | {failed} |")
    return "\n".join(lines)
