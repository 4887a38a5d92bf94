"""handlegrasp: grasp objects nobody modelled by hand the way a person would, by their handles.

The public names below are imported lazily, on first use, so ``import handlegrasp`` stays cheap
(torch, scipy and trimesh load only when the part that needs them is used).
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

__version__ = "0.1.0"

# public name -> module that defines it
_EXPORTS: dict[str, str] = {
    "load_mesh": "handlegrasp.mesh",
    "plan_grasp": "handlegrasp.pipeline",
    "find_handle": "handlegrasp.analysis",
    "Analysis": "handlegrasp.analysis",
    "GraspPlan": "handlegrasp.plan",
    "PlanConfig": "handlegrasp.config",
    "Grasp": "handlegrasp.grasp",
    "SynthesisConfig": "handlegrasp.synthesis",
    "Part": "handlegrasp.plan",
    "PointCloud": "handlegrasp.pointcloud",
    "DepthView": "handlegrasp.depth",
    "ObjectFrame": "handlegrasp.frame",
    "segment": "handlegrasp.segmentation",
    "bundled_path": "handlegrasp.assets",
    "HandleGraspError": "handlegrasp.errors",
    "InputError": "handlegrasp.errors",
    "MeshError": "handlegrasp.errors",
    "FitError": "handlegrasp.errors",
    "SegmentationError": "handlegrasp.errors",
    "GraspError": "handlegrasp.errors",
    "PlanError": "handlegrasp.errors",
    "WeightsError": "handlegrasp.errors",
    "DecompositionError": "handlegrasp.decomposition",
    "MissingExtraError": "handlegrasp.errors",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        if name.startswith("_"):
            raise AttributeError(f"module 'handlegrasp' has no attribute {name!r}")
        try:  # a subpackage such as handlegrasp.forceclosure
            return import_module(f"handlegrasp.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"handlegrasp.{name}":
                raise
            raise AttributeError(f"module 'handlegrasp' has no attribute {name!r}") from None
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
