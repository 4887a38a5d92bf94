"""The regions the contact search tries, in order, once the handle is found.

From the surest faces to the whole part: on an object with a body, the stretch of the handle
(with the pieces the segmentation cut it into) that stands free of the body; else its slim
stretch (not where the object widens into a head); then the whole part; on a bar, each of these
first on its interior (away from its seams). A loop (attached at both ends) keeps its seams'
stretches: trimming both ends cut a mug handle's span for two pinches from ~5 to ~3 cm, and so
the lever arm against the weight's moment (the synthesis's reach checks still keep every
fingertip clear of the body). Then every other part, best scored first. With no handle, the
whole body comes first (docs/ARCHITECTURE.md, "Data flow", step 6).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.region import interior_faces, seams, slim_stretch

if TYPE_CHECKING:
    from handlegrasp.analysis import Analysis
    from handlegrasp.view_completion import ViewCompletion

__all__ = ["Region", "SearchRegions", "search_regions"]


@dataclass(frozen=True)
class Region:
    """One region to search: ``faces`` (m,) int of the planning surface, on part ``part``, and
    ``where``, the words a failure note adds after the face count (e.g. ``", its grip
    stretch"``); ``whole`` marks the whole body of an object with no handle."""

    part: int
    faces: np.ndarray
    where: str
    whole: bool = False


@dataclass(frozen=True)
class SearchRegions:
    """The regions in search order, and the two facts the plan's strategy is named from.

    Attributes
    ----------
    regions : tuple of Region
    loop : bool
        The handle (with its pieces) is attached at two seams or more.
    body : bool
        No part is a handle and there are several parts: the first region is the whole body.
    """

    regions: tuple[Region, ...]
    loop: bool
    body: bool

    def completed(self, completion: ViewCompletion, n_parts: int) -> SearchRegions:
        """The same regions on a single view's completed surface: each part's region with its
        fitted unseen faces (:meth:`~handlegrasp.view_completion.ViewCompletion.region`), the
        whole body with every one of the ``n_parts`` parts' fitted faces."""
        fitted = [completion.fitted_faces(q) for q in range(n_parts)]
        regions = tuple(
            Region(r.part, np.concatenate([r.faces, *fitted]) if r.whole
                   else completion.region(r.part, r.faces), r.where, r.whole)
            for r in self.regions)
        return SearchRegions(regions, self.loop, self.body)


def search_regions(found: Analysis, margin: float) -> SearchRegions:
    """The search order for ``found`` (what :func:`handlegrasp.analysis.find_handle` found) on
    its unit mesh, ``margin`` (the fingertip radius, in unit-mesh lengths) from the seams."""
    unit, part_faces, handle, pieces = found.unit, found.part_faces, found.handle, found.pieces
    grip = _free_grip(found)
    if grip is None:
        grip = slim_stretch(unit, part_faces[handle], margin)
    loop = found.no_handle is None and seams(
        unit, np.concatenate([part_faces[p] for p in pieces])) >= 2
    regions: list[Region] = []
    for faces, what in ((grip, ", its grip stretch"), (part_faces[handle], "")):
        if faces is not None:
            inner = None if loop else interior_faces(unit, faces, margin)
            regions += [Region(handle, f, what + where) for f, where in
                        ((inner, ", away from its seams"), (faces, ""))
                        if f is not None and (f is faces or len(f) < len(faces))]
    regions += [Region(p, part_faces[p], "") for p in found.part_order()[1:]]
    body = found.no_handle is not None and len(part_faces) > 1
    if body:
        regions.insert(0, Region(handle, np.arange(len(unit.faces)), ", the whole body", True))
    return SearchRegions(tuple(regions), bool(loop), bool(body))


def _free_grip(found: Analysis) -> np.ndarray | None:
    """The faces of the handle and its pieces that stand free of the body
    (:func:`handlegrasp.handle.pieces.free_faces`), or None: no body, the handle does not
    stand out, or no face is free."""
    from handlegrasp.handle.pieces import free_faces

    shapes = found.shapes
    if shapes is None or not shapes.has_body or not shapes.stands_out()[found.handle]:
        return None
    free = free_faces(found.unit, found.part_faces, found.pieces, shapes.stands_out())
    return free if len(free) else None
