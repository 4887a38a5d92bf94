"""Segmentation of a mesh into parts (paper III.B).

Curvature and concaveness over a surface neighbourhood of fixed relative size, a bottom-up
watershed (minima detection, plateau erosion), region merging on cut cost and size, and a CoACD
variant; plus the Princeton benchmark's metrics.
"""

from __future__ import annotations

from handlegrasp.segmentation.adjacency import MeshGraph, face_adjacency, k_ring, vertex_adjacency
from handlegrasp.segmentation.api import (
    SEGMENTERS,
    MergingSegmenter,
    Segmenter,
    WatershedSegmenter,
    boundary_height,
    merge_on_height,
    register,
    segment,
    segmenter,
)
from handlegrasp.segmentation.coacd_parts import CoacdSegmenter
from handlegrasp.segmentation.curvature import Curvature, HeatSmoother, angle_deficit, curvature
from handlegrasp.segmentation.merge import merge_regions
from handlegrasp.segmentation.metrics import (
    cut_discrepancy,
    handle_iou,
    rand_index_error,
    relabel,
)
from handlegrasp.segmentation.watershed import watershed

__all__ = [
    "segment",
    "segmenter",
    "register",
    "SEGMENTERS",
    "Segmenter",
    "MergingSegmenter",
    "WatershedSegmenter",
    "CoacdSegmenter",
    "MeshGraph",
    "face_adjacency",
    "vertex_adjacency",
    "k_ring",
    "HeatSmoother",
    "Curvature",
    "curvature",
    "angle_deficit",
    "boundary_height",
    "merge_on_height",
    "watershed",
    "merge_regions",
    "rand_index_error",
    "cut_discrepancy",
    "relabel",
    "handle_iou",
]
