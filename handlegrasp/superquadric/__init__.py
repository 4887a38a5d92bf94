"""Deformable superquadrics: the 15-parameter model, sampling, meshing, recovery, 7 shapes."""

from __future__ import annotations

from handlegrasp.superquadric.distance import bbox_diagonal, chamfer_distance, surface_normals
from handlegrasp.superquadric.fit import MIN_POINTS, FitConfig, FitResult, fit, fit_with_info
from handlegrasp.superquadric.model import (
    E_MAX,
    E_MIN,
    MAX_BEND_ANGLE,
    PARAM_NAMES,
    TAPER_MAX,
    Superquadric,
    max_curvature,
)
from handlegrasp.superquadric.parts import (
    FIT_POINTS,
    MAX_MODEL_SPAN,
    fit_parts,
    fit_parts_explained,
)
from handlegrasp.superquadric.shapes import (
    SHAPE_NAMES,
    representative_shapes,
    shape_class,
)

__all__ = [
    "Superquadric",
    "PARAM_NAMES",
    "E_MIN",
    "E_MAX",
    "TAPER_MAX",
    "MAX_BEND_ANGLE",
    "max_curvature",
    "SHAPE_NAMES",
    "representative_shapes",
    "shape_class",
    "fit",
    "fit_with_info",
    "FitConfig",
    "FitResult",
    "MIN_POINTS",
    "FIT_POINTS",
    "MAX_MODEL_SPAN",
    "fit_parts",
    "fit_parts_explained",
    "chamfer_distance",
    "bbox_diagonal",
    "surface_normals",
]
