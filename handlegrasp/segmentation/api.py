"""``segment(mesh, method=...)``: the segmenter registry and the watershed segmenter.

A segmenter is a class with the options as constructor arguments and ``__call__(mesh)`` that
returns one label per face. A new method is one class and one ``@register`` line.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handlegrasp.errors import InputError, SegmentationError, choices
from handlegrasp.segmentation.adjacency import MeshGraph, face_adjacency
from handlegrasp.segmentation.curvature import Curvature, HeatSmoother, curvature
from handlegrasp.segmentation.merge import merge_regions
from handlegrasp.segmentation.metrics import relabel
from handlegrasp.segmentation.refine import refine, to_parent_labels
from handlegrasp.segmentation.sheets import manifold_sheets
from handlegrasp.segmentation.watershed import vertex_to_face_labels, watershed

__all__ = [
    "Segmenter",
    "MergingSegmenter",
    "WatershedSegmenter",
    "SEGMENTERS",
    "register",
    "segmenter",
    "segment",
    "boundary_height",
    "merge_on_height",
]

SEGMENTERS: dict[str, type[Segmenter]] = {}

#: longest edge the curvature segmenters work with, in neighbourhood radii: a heat kernel of
#: that radius then always reaches past a vertex's own ring (see segmentation/refine.py)
REFINE_EDGE = 2.0
#: refinement never makes more faces than this (a 20,000-face mesh segments in well under a
#: second; a coarse mesh refined to this size costs about as much)
MAX_REFINED_FACES = 40_000


def register(name: str) -> Callable[[type[Segmenter]], type[Segmenter]]:
    """Class decorator adding a :class:`Segmenter` to :data:`SEGMENTERS` under ``name``."""

    def add(cls: type[Segmenter]) -> type[Segmenter]:
        SEGMENTERS[name] = cls
        cls.name = name
        return cls

    return add


class Segmenter(ABC):
    """Cuts a mesh into parts: one label 0..k-1 per face, faces as given."""

    name: str = ""

    def __call__(self, mesh: object) -> NDArray[np.int64]:
        """Labels (n_faces,) int, 0..k-1, for the faces of ``mesh`` in their given order.

        ``mesh`` is a ``trimesh.Trimesh`` or anything with ``vertices`` (n, 3) and
        ``faces`` (m, 3).
        """
        graph = MeshGraph.from_mesh(mesh)
        m = len(graph.faces)
        if m < 4 or float(graph.face_areas.sum()) <= 0.0:
            return np.zeros(m, dtype=np.int64)
        fine, parent = self.refined(graph)
        labels = np.asarray(self.segment_graph(fine), dtype=np.int64)
        if labels.shape != (len(fine.faces),):
            raise SegmentationError(
                f"{type(self).__name__} returned {labels.shape} labels for {len(fine.faces)} faces"
            )
        if parent is not None:
            labels = to_parent_labels(parent, labels, fine.face_areas, m)
        return relabel(labels)

    def max_edge(self, graph: MeshGraph) -> float | None:
        """Longest edge (mesh units) this segmenter works with; longer ones are split first.

        None (the default): the mesh is segmented as it is.
        """
        return None

    def refined(self, graph: MeshGraph) -> tuple[MeshGraph, NDArray[np.int64] | None]:
        """``graph`` with its edges longer than :meth:`max_edge` split, and each face's
        original face (m',), or ``(graph, None)`` when no edge is too long."""
        limit = self.max_edge(graph)
        if limit is None:
            return graph, None
        v, e = graph.vertices, graph.edges
        if not np.any(np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1) > limit):
            return graph, None
        rv, rf, parent = refine(v, graph.faces, limit, MAX_REFINED_FACES)
        return MeshGraph.from_indexed(rv, rf, diagonal=graph.diagonal), parent

    @abstractmethod
    def segment_graph(self, graph: MeshGraph) -> NDArray[np.int64]:
        """Face labels (m,) for a welded mesh graph (faces in the input order)."""


def boundary_height(c: Curvature) -> NDArray[np.float64]:
    """How strongly each vertex marks a part boundary, dimensionless, (n,).

    ``-k_min * radius`` clipped at 0, where ``k_min = H - sqrt(H^2 - K)`` is the smaller
    principal curvature: positive exactly where the vertex is concave in some direction, that is
    hyperbolic (K < 0) or concave (H < 0), the paper's two kinds of boundary vertex (the minima
    rule of Hoffman and Richards).
    """
    h, k = c.mean, c.gaussian
    kmin = h - np.sqrt(np.maximum(h * h - k, 0.0))
    return np.maximum(-kmin, 0.0) * c.radius


def merge_on_height(
    graph: MeshGraph,
    labels: NDArray[np.int64],
    height: NDArray[np.float64],
    *,
    min_strength: float,
    min_area: float,
    max_parts: int | None,
    contrast: float,
) -> NDArray[np.int64]:
    """Merge the regions of a face labelling (m,) on the boundary height (n,) along their cuts.

    A shared edge's strength is the mean height of its two vertices; see
    :func:`handlegrasp.segmentation.merge.merge_regions` for the criteria. Returns (m,) labels.
    """
    pairs, edges = face_adjacency(graph.faces)
    v = graph.vertices
    return merge_regions(
        labels,
        graph.face_areas,
        pairs,
        np.linalg.norm(v[edges[:, 0]] - v[edges[:, 1]], axis=1),
        0.5 * (height[edges[:, 0]] + height[edges[:, 1]]),
        min_strength=min_strength,
        min_area=min_area,
        max_parts=max_parts,
        face_level=height[graph.faces].mean(axis=1),
        contrast=contrast,
    )


@dataclass(frozen=True)
class MergingSegmenter(Segmenter):
    """A segmenter whose first regions are merged on the curvature boundary height.

    Holds the options the watershed and the CoACD variant share, their checks, and the merge.

    Parameters
    ----------
    radius : neighbourhood radius as a fraction of the object's size (the diagonal of its box in
        its principal axes), so a remeshed copy sees the same neighbourhood
    min_strength : boundaries weaker than this, on average, are merged away
    contrast : a boundary counts by how much it rises above its regions' mean height
    min_area : parts smaller than this fraction of the area join a neighbour
    max_parts : at most this many parts (None: no limit)
    """

    radius: float = 0.03
    min_strength: float = 0.05
    contrast: float = 1.0
    min_area: float = 0.02
    max_parts: int | None = None

    def __post_init__(self) -> None:
        for field in ("radius", "min_area", "contrast"):
            value = getattr(self, field)
            if not np.isfinite(value) or value < 0:
                raise InputError(f"{field} must be a finite number >= 0, got {value!r}")
        if not 0 < self.radius < 1:
            raise InputError(f"radius is a fraction of the diagonal in (0, 1), got {self.radius}")
        if not self.min_area < 1:
            raise InputError(f"min_area is a fraction of the area in [0, 1), got {self.min_area}")
        if self.max_parts is not None and (
            int(self.max_parts) != self.max_parts or self.max_parts < 1
        ):
            raise InputError(
                f"max_parts must be a positive integer or None, got {self.max_parts!r}"
            )

    def max_edge(self, graph: MeshGraph) -> float:
        """``REFINE_EDGE`` neighbourhood radii, in mesh units (edges longer are split)."""
        return REFINE_EDGE * self.radius * graph.diagonal

    def height(self, graph: MeshGraph) -> NDArray[np.float64]:
        """Boundary height (n,) per vertex over this segmenter's neighbourhood.

        Measured on the mesh's manifold sheets (:func:`manifold_sheets`: the two sides of a
        wall that simplification snapped together are apart again) and carried back to the
        vertices of ``graph``; on a manifold mesh the sheets are the mesh.
        """
        sheets = manifold_sheets(graph)
        g = sheets.graph
        height = boundary_height(curvature(g, HeatSmoother(g, self.radius * graph.diagonal)))
        return height if sheets.is_identity else sheets.to_vertices(height, len(graph.vertices))

    def merge(
        self, graph: MeshGraph, labels: NDArray[np.int64], height: NDArray[np.float64]
    ) -> NDArray[np.int64]:
        """Face labels (m,) after merging the regions of ``labels`` (m,) on ``height`` (n,)."""
        return merge_on_height(
            graph,
            labels,
            height,
            min_strength=self.min_strength,
            min_area=self.min_area,
            max_parts=self.max_parts,
            contrast=self.contrast,
        )


@register("watershed")
@dataclass(frozen=True)
class WatershedSegmenter(MergingSegmenter):
    """Curvature + concaveness watershed with region merging (paper III.B).

    Parameters
    ----------
    threshold : boundary height above which a vertex is a boundary (not inner) vertex
    slope : how much flooding slows on high ground during plateau erosion
    radius, min_strength, contrast, min_area, max_parts : see :class:`MergingSegmenter`

    The defaults were tuned on the odd-numbered half of the Princeton Cup, Plier and Vase meshes
    (benchmarks/segmentation.py reports the held-out even half separately) and checked on the
    synthetic assemblies of :mod:`handlegrasp.synth`.
    """

    threshold: float = 0.03
    slope: float = 20.0

    def __post_init__(self) -> None:
        super().__post_init__()
        for field in ("threshold", "slope"):
            value = getattr(self, field)
            if not np.isfinite(value) or value < 0:
                raise InputError(f"{field} must be a finite number >= 0, got {value!r}")

    def segment_graph(self, graph: MeshGraph) -> NDArray[np.int64]:
        """Face labels (m,) for a welded mesh graph."""
        height = self.height(graph)
        vertex_labels = watershed(graph, height, self.threshold, self.slope)
        return self.merge(graph, vertex_to_face_labels(graph.faces, vertex_labels), height)


def segmenter(method: str = "watershed", **opts: object) -> Segmenter:
    """The registered segmenter ``method`` built with ``opts``; raises InputError if unknown."""
    _load_builtin()
    try:
        cls = SEGMENTERS[method]
    except (KeyError, TypeError):
        raise InputError(
            f"unknown segmentation method {method!r}; valid: {choices(sorted(SEGMENTERS))}"
        ) from None
    try:
        return cls(**opts)
    except TypeError as exc:
        raise InputError(f"bad options for segmentation method {method!r}: {exc}") from None


def segment(mesh: object, method: str = "watershed", **opts: object) -> NDArray[np.int64]:
    """Cut a mesh into parts.

    Parameters
    ----------
    mesh : trimesh.Trimesh or anything with ``vertices`` (n, 3) and ``faces`` (m, 3)
    method : a name in :data:`SEGMENTERS` ("watershed", the default, or "coacd")
    **opts : the segmenter's options (see its class)

    Returns
    -------
    (m,) int labels 0..k-1, one per face in the given order.
    """
    return segmenter(method, **opts)(mesh)


def _load_builtin() -> None:
    # coacd_parts registers itself; imported here, not at package import, to keep import light.
    import handlegrasp.segmentation.coacd_parts  # noqa: F401
