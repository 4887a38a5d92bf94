"""Training data for HandleNet: part codes of synthetic objects, as ordered pairs.

Three sources of codes:

- ``"ideal"``: from the superquadric parameters the object was built from;
- ``"recovered"``: from superquadrics *fitted* to points sampled on each part's true faces of the
  welded mesh;
- ``"segmented"``: the pipeline's own parts (:func:`handlegrasp.parts.take_apart`:
  segmentation, then fitting, as :func:`handlegrasp.analysis.find_handle` takes an object
  apart), each labelled by the true part holding most of its area: what the network meets at
  run time.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from handlegrasp.errors import FitError, InputError, choices
from handlegrasp.superquadric.parts import FIT_POINTS
from handlegrasp.synth.objects import SynthObject, SynthSpec

__all__ = ["SOURCES", "FIT_POINTS", "ideal_codes", "recovered_codes", "segmented_codes",
           "object_codes", "pairs"]

SOURCES = ("ideal", "recovered", "segmented")


def _part_codes(superquadrics: Sequence) -> np.ndarray:
    from handlegrasp.coding import part_codes

    return np.asarray(part_codes(superquadrics), dtype=np.float64)


def ideal_codes(spec: SynthSpec | SynthObject) -> np.ndarray:
    """(S, 8) float: codes of the parts the object was built from."""
    return _part_codes(spec.parts)


def recovered_codes(obj: SynthObject, seed: int = 0, n_points: int = FIT_POINTS) -> np.ndarray:
    """(S, 8) float: codes of superquadrics fitted to each part's true faces.

    The fit runs exactly as in :func:`handlegrasp.plan_grasp` (object frame, unit size, the same
    sampling and fit), only on the true parts instead of the segmentation's. Seeded by ``seed``
    and the object's variation.
    """
    from handlegrasp.frame import normalised
    from handlegrasp.superquadric.parts import fit_parts

    _, _, unit = normalised(obj.mesh)
    rng = np.random.default_rng([int(seed), obj.spec.variation, len(obj.mesh.faces)])
    parts = [obj.part_faces(index) for index in range(len(obj.spec.params))]
    fitted = fit_parts(unit, parts, rng, n_points)
    missing = [i for i, s in enumerate(fitted) if s is None]
    if missing:
        raise FitError(
            f"{obj.name} variation {obj.spec.variation}: parts {missing} could not be fitted"
        )
    return _part_codes(fitted)


def segmented_codes(obj: SynthObject, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The pipeline's parts of a synthetic object and which of them are its handle.

    Returns
    -------
    codes : (K, 8) float
        Codes of the candidate segments (fitted, not tiny), as the tournament sees them.
    handle : (K,) bool
        Segments whose area lies mostly on the labelled handle.
    """
    from handlegrasp.parts import take_apart

    parts = take_apart(obj.mesh, seed)
    area = parts.unit.area_faces
    truth = [int(np.argmax(np.bincount(obj.face_labels[f], weights=area[f],
                                       minlength=len(obj.params)))) for f in parts.part_faces]
    # one part without a superquadric: its code is NaN, the only candidate (as find_handle)
    cands = parts.candidates() or [0]
    return parts.codes()[cands], np.array([truth[i] == obj.handle for i in cands])


def object_codes(
    items: Sequence[SynthSpec | SynthObject], source: str = "ideal", seed: int = 0
) -> list[np.ndarray | None]:
    """Codes of many objects: a list of (S, 8) arrays, in order.

    ``"recovered"`` and ``"segmented"`` weld specs on the fly; an object with a part that
    cannot be fitted gets None (and is left out of :func:`pairs` and of the accuracy).
    ``"segmented"`` gives ``(codes, handle mask)`` pairs (:func:`segmented_codes`).
    """
    if source == "ideal":
        return [ideal_codes(item) for item in items]
    if source == "recovered":
        out = []
        for item in items:
            obj = item.build() if isinstance(item, SynthSpec) else item
            try:
                out.append(recovered_codes(obj, seed))
            except FitError:
                out.append(None)
        return out
    if source == "segmented":
        return [segmented_codes(item.build() if isinstance(item, SynthSpec) else item, seed)
                for item in items]
    raise InputError(f"unknown code source {source!r}; valid: {choices(SOURCES)}")


def pairs(
    codes: Sequence, handles: Sequence[int] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Both orders of every (handle part, other part) pair as network inputs and targets.

    Parameters
    ----------
    codes
        Per object: an (S, 8) array (then ``handles`` gives its handle index), a
        ``(codes, handle mask)`` pair from :func:`segmented_codes` (every handle segment is
        paired with every other segment), or None (skipped: could not be fitted).
    handles
        Handle index per object, for plain arrays.

    Returns
    -------
    x : (n, 16) float
    y : (n,) float
        1 where the first part of the pair is the handle.
    """
    xs, ys = [], []
    for k, item in enumerate(codes):
        if item is None:
            continue
        if isinstance(item, tuple):
            c, mask = item
        else:
            c, mask = item, np.arange(len(item)) == handles[k]
        for h in np.flatnonzero(mask):
            for other in np.flatnonzero(~mask):
                xs += [np.concatenate([c[h], c[other]]), np.concatenate([c[other], c[h]])]
                ys += [1.0, 0.0]
    return np.asarray(xs, dtype=np.float64).reshape(-1, 16), np.asarray(ys, dtype=np.float64)
