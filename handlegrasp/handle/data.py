"""Training data for HandleNet: part codes of synthetic objects, as ordered pairs.

Two sources of codes:

- ``"ideal"``: from the superquadric parameters the object was built from;
- ``"recovered"``: from superquadrics *fitted* to points sampled on each part's true faces of the
  welded mesh (what the network meets at run time, where parts come from fitting).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from handlegrasp.errors import FitError, InputError, choices
from handlegrasp.handle.find import FIT_POINTS
from handlegrasp.synth.objects import SynthObject, SynthSpec

__all__ = ["SOURCES", "FIT_POINTS", "ideal_codes", "recovered_codes", "object_codes", "pairs"]

SOURCES = ("ideal", "recovered")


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
    from handlegrasp.handle.find import fit_parts, normalised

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


def object_codes(
    items: Sequence[SynthSpec | SynthObject], source: str = "ideal", seed: int = 0
) -> list[np.ndarray | None]:
    """Codes of many objects: a list of (S, 8) arrays, in order.

    ``"recovered"`` welds specs on the fly; an object with a part that cannot be fitted gets
    None (and is left out of :func:`pairs` and of the accuracy).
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
    raise InputError(f"unknown code source {source!r}; valid: {choices(SOURCES)}")


def pairs(
    codes: Sequence[np.ndarray | None], handles: Sequence[int]
) -> tuple[np.ndarray, np.ndarray]:
    """Both orders of every two-part object as network inputs and targets.

    For objects with more than two parts, every (handle, other) pair is used; None codes
    (objects that could not be fitted) are skipped.

    Returns
    -------
    x : (n, 16) float
    y : (n,) float
        1 where the first part of the pair is the handle.
    """
    xs, ys = [], []
    for c, h in zip(codes, handles, strict=True):
        if c is None:
            continue
        for other in range(len(c)):
            if other == h:
                continue
            xs += [np.concatenate([c[h], c[other]]), np.concatenate([c[other], c[h]])]
            ys += [1.0, 0.0]
    return np.asarray(xs, dtype=np.float64), np.asarray(ys, dtype=np.float64)
