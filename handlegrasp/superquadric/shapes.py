"""The paper's 7 representative superquadrics (III.C.1, Fig. 2-3) and the nearest-shape test.

The paper spans superellipsoid space with ``e1, e2`` in ``{0.1, 1.0}`` (Fig. 2: four simple
solids) and adds deformed ones (Fig. 3). The figures are not in the text we have, so this is
our reading, chosen to cover the parts of everyday objects: the four simple solids, a tapered
cylinder (a cone frustum: bottles, knife handles), a tapered box (a wedge: blades) and a bent
cylinder (a mug handle).
"""

from __future__ import annotations

import numpy as np

from handlegrasp.superquadric.model import Superquadric

__all__ = ["SHAPE_NAMES", "representative_shapes", "shape_class", "shape_features"]

SHAPE_NAMES = (
    "ellipsoid",  # e1 = e2 = 1
    "cylinder",  # e1 = 0.1, e2 = 1: flat ends, round cross-section
    "box",  # e1 = e2 = 0.1
    "square_ellipsoid",  # e1 = 1, e2 = 0.1: square cross-section, round profile
    "tapered_cylinder",
    "tapered_box",
    "bent_cylinder",
)
_TAPER_REF = 0.6  # |kx|, |ky| of the tapered representatives; features are relative to it
_BEND_REF = 0.8  # bend half-angle |k|*a3 (rad) of the bent representative


def representative_shapes() -> dict[str, Superquadric]:
    """The 7 shapes, canonical pose, long axis z, largest size 1 (name -> Superquadric)."""
    straight = (0.4, 0.4, 1.0)
    thin = (0.25, 0.25, 1.0)
    return {
        "ellipsoid": Superquadric.from_parts(size=(0.6, 0.6, 1.0), shape=(1.0, 1.0)),
        "cylinder": Superquadric.from_parts(size=straight, shape=(0.1, 1.0)),
        "box": Superquadric.from_parts(size=(0.5, 0.3, 1.0), shape=(0.1, 0.1)),
        "square_ellipsoid": Superquadric.from_parts(size=(0.6, 0.6, 1.0), shape=(1.0, 0.1)),
        "tapered_cylinder": Superquadric.from_parts(
            size=straight, shape=(0.1, 1.0), taper=(_TAPER_REF, _TAPER_REF)
        ),
        "tapered_box": Superquadric.from_parts(
            size=(0.5, 0.3, 1.0), shape=(0.1, 0.1), taper=(_TAPER_REF, _TAPER_REF)
        ),
        "bent_cylinder": Superquadric.from_parts(
            size=thin, shape=(0.1, 1.0), bend=(_BEND_REF / thin[2], 0.0)
        ),
    }


def shape_features(sq: Superquadric) -> np.ndarray:
    """(4,) float in [0, 1]: roundness of profile and section, tapering, bending.

    ``e`` is clipped to [0.1, 1] (pinched shapes, e > 1, count as round) and rescaled to
    [0, 1]; tapering is ``max(|kx|, |ky|)`` and bending ``|k|*a3``, each relative to the
    representatives' value and clipped at 1.
    """
    e = (np.clip(sq.shape, 0.1, 1.0) - 0.1) / 0.9
    t = min(float(np.max(np.abs(sq.taper))) / _TAPER_REF, 1.0)
    b = min(abs(float(sq.bend[0])) * float(sq.size[2]) / _BEND_REF, 1.0)
    return np.array([e[0], e[1], t, b])


def shape_class(sq: Superquadric) -> str:
    """Name of the representative shape nearest to ``sq`` in :func:`shape_features`."""
    reps = representative_shapes()
    feats = np.array([shape_features(reps[n]) for n in SHAPE_NAMES])
    d = np.linalg.norm(feats - shape_features(sq), axis=1)
    return SHAPE_NAMES[int(np.argmin(d))]
