"""One superquadric per part of a mesh: points sampled by area on each part's faces, then
:func:`~handlegrasp.superquadric.fit.fit`, and a plausibility test on the result (paper III.C).

The analysis (:func:`handlegrasp.analysis.find_handle`) and the network's training data
(:mod:`handlegrasp.handle.data`) fit parts this one way.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.errors import FitError
from handlegrasp.sampling import sample_triangles, triangle_areas
from handlegrasp.superquadric.fit import FitConfig, fit
from handlegrasp.superquadric.model import Superquadric

if TYPE_CHECKING:
    import trimesh

__all__ = ["FIT_POINTS", "MAX_MODEL_SPAN", "VIEW_FIT", "SEEN_MARGIN", "CURVED_SHARE",
           "sample_part", "fit_parts", "fit_parts_explained", "trim_to_seen"]

FIT_POINTS = 1500  # points sampled on each part's surface for the superquadric fit
# A fit whose surface spans more than this many times its points' bounding box is no model of
# them (an open shell, one wall of a scan, fitted by a huge superquadric): it is dropped, so
# its sizes neither enter the choice nor rescale every other part's code.
MAX_MODEL_SPAN = 2.0
_SPAN_SAMPLES = 256
# The fit of a single view's parts, each seen from one side: the radial cost throughout, the
# arc starts in the plane of the two largest axes only, and the cheapest straight start stands
# unless another's two-way distance is 20% lower. Close to the fit before issue 13 item 5, not
# the same: the two cheapest straight starts and the arc go on (not the two cheapest of all),
# and an arc round a closed section is refused. With arc starts in all three planes the bench's
# single views held 15 of 24, not 17.
# The default fit's thin bent slabs (the "normal" cost, no margin, arcs across the thickness)
# model a wall whose both faces are in the data, or a sheet; a one-sided patch may be the face
# of a thick part, and the radial cost's pull towards volume is the view's guess at the unseen
# side (:mod:`handlegrasp.view_completion` puts contacts on it; with the default fit, 3 of its
# tests lost their fitted or their observed contacts).
VIEW_FIT = FitConfig(arc_cost=None, refine_cost=None, select_margin=0.8,
                     arc_planes=((0, 1, 2),))
# A one-sided part's radial fit is free to run on past the part's ends (the rays from its
# centre to points on its side meet the side however long it is), and an elongated part seen
# from one side, the camera seeing its side and not its end caps, comes out two to five times
# its length (the synthetic hammer's handle strip: 3.5 times). The same holds on a whole mesh
# for a bar whose two ends are seams with other parts (a golf club's shaft, an umbrella's, a
# dumbbell's bar): an open tube, whose length no point constrains (the umbrella's shaft: 10.4
# times its points). :func:`trim_to_seen` cuts such a model back to the points' reach along
# each of its axes, this much beyond the farthest point.
SEEN_MARGIN = 0.05
# Only a part seen curved across is cut back: its points' thickness (least principal extent)
# at least this share of their width (the middle one), the sagitta over the chord of an arc of
# 60 degrees, tan(15 deg) / 2: the side of a round or rounded part, of which a camera sees up
# to 180 degrees. A flat patch (a blade or a box's side seen face on, its thickness the depth
# noise) is no evidence of the volume a model guesses behind it, and stays without one.
CURVED_SHARE = float(np.tan(np.radians(15.0)) / 2)


def sample_part(triangles: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, 3) points spread uniformly by area over a part's (m, 3, 3) triangles.

    Raises
    ------
    FitError
        The triangles have no area.
    """
    tri = np.asarray(triangles, dtype=float)
    area = triangle_areas(tri)
    if not area.sum() > 0:
        raise FitError(f"the {len(tri)} faces of the part have no area to sample points on")
    return sample_triangles(tri, n, rng, areas=area)[0]


def trim_to_seen(sq: Superquadric, points: np.ndarray,
                 margin: float = SEEN_MARGIN) -> Superquadric:
    """The model ``sq`` no longer than the data ``points`` (n, 3) reach along its axes.

    Each size ``a_i`` becomes at most ``(1 + margin)`` times the largest ``|c_i|`` of the points
    in the model's canonical (undeformed) frame: a model axis along which the points reach the
    surface on either side (the seen face of a part whose back the camera missed lies at
    ``-a_i``) keeps its size; one along which no point comes near either end (the unseen
    continuation of a handle strip past its ends) is cut back to the points, never below the
    model's smallest size (its thickness: points in a plane through its centre do not make it
    a sheet). The tapering is
    rescaled with ``a3`` so the section at every seen height stays the same; position,
    orientation, exponents and bending are kept (bending within its limit, which a shorter
    part only loosens).
    """
    reach = np.abs(sq.to_canonical(points)).max(axis=0) * (1.0 + margin)
    size = np.minimum(sq.size, np.maximum(reach, sq.size.min()))
    if np.array_equal(size, sq.size):
        return sq
    return sq.replace(size=size, taper=sq.taper * size[2] / sq.size[2])


def fit_parts(mesh: trimesh.Trimesh, part_faces: Sequence[np.ndarray], rng: np.random.Generator,
              n_points: int = FIT_POINTS,
              config: FitConfig | None = None) -> list[Superquadric | None]:
    """One superquadric per part, fitted to points sampled on its faces.

    None where the fit failed or is implausible: its surface spans more than
    :data:`MAX_MODEL_SPAN` times the bounding-box diagonal of the part's points.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    part_faces : sequence of (m_i,) int
        Face indices of each part.
    rng : np.random.Generator
        Draws the samples and the fit's subsamples, in part order.
    n_points : int
    config : FitConfig or None (the default fit; :data:`VIEW_FIT` for a single view's parts)
    """
    return [sq for sq, _ in fit_parts_explained(mesh, part_faces, rng, n_points, config)]


def fit_parts_explained(mesh: trimesh.Trimesh, part_faces: Sequence[np.ndarray],
                        rng: np.random.Generator, n_points: int = FIT_POINTS,
                        config: FitConfig | None = None, trim: bool = False,
                        camera: np.ndarray | None = None, support: np.ndarray | None = None,
                        seen: np.ndarray | None = None,
                        ) -> list[tuple[Superquadric | None, str | None]]:
    """:func:`fit_parts` with the reason for each missing superquadric.

    With ``trim`` (as :func:`handlegrasp.parts.take_apart` fits), a model of a part curved
    across (:data:`CURVED_SHARE`) that fails the span test is cut back to its points' reach
    (:func:`trim_to_seen`) and tested again: kept when it passes.

    With ``camera`` (3,), the mesh is one view seen from there: each part's fit keeps its
    surface out of the space the view saw empty, and out from under the ``support`` plane (4,)
    where it is given (:mod:`handlegrasp.superquadric.free_space`); ``seen`` (V, 3) are every
    point the view observed (None: the mesh's vertices).

    Returns
    -------
    list of (Superquadric or None, str or None)
        Per part, the model and None, or None and why there is no model (the fit's error, or
        the span test that rejected it). Same draws from ``rng`` as :func:`fit_parts`
        (with a ``camera``, the free points' draws come between each part's sample and fit).
    """
    from handlegrasp.superquadric.free_space import free_points

    triangles = np.asarray(mesh.triangles)
    fitted: list[tuple[Superquadric | None, str | None]] = []
    for faces in part_faces:
        try:
            points = sample_part(triangles[faces], n_points, rng)
            free = (None if camera is None else
                    free_points(points, np.asarray(mesh.vertices if seen is None else seen),
                                camera, rng, support))
            sq = fit(points, rng=rng, config=config, free=free)
        except FitError as exc:
            fitted.append((None, f"the fit failed: {exc}"))
            continue
        model_span = _span(sq.sample_surface(_SPAN_SAMPLES, np.random.default_rng(0)))
        if trim and model_span > MAX_MODEL_SPAN * _span(points) and _curved(points):
            trimmed = trim_to_seen(sq, points)
            trimmed_span = _span(trimmed.sample_surface(_SPAN_SAMPLES, np.random.default_rng(0)))
            if trimmed_span <= MAX_MODEL_SPAN * _span(points):
                sq, model_span = trimmed, trimmed_span
        if model_span <= MAX_MODEL_SPAN * _span(points):
            fitted.append((sq, None))
        else:
            ratio = model_span / max(_span(points), np.finfo(float).tiny)
            fitted.append((None, f"the fitted surface spans {ratio:.3g} times its part's points, "
                                 f"more than {MAX_MODEL_SPAN:g}: no model of them (a flat or "
                                 "open part)"))
    return fitted


def _span(points: np.ndarray) -> float:
    return float(np.linalg.norm(np.ptp(points, axis=0)))


def _curved(points: np.ndarray) -> bool:
    """Whether points (n, 3) are at least :data:`CURVED_SHARE` as thick as they are wide."""
    centred = points - points.mean(axis=0)
    axes = np.linalg.svd(centred, full_matrices=False)[2]
    extent = np.ptp(centred @ axes.T, axis=0)  # largest first
    return bool(extent[2] >= CURVED_SHARE * extent[1])
