"""What a corpus is: a named, ordered source of :class:`BenchObject` values, in metres.

An object carries its mesh as plain arrays (cheap to pickle to worker processes and Ray tasks),
its category (for the per-category tables), and, where the corpus knows them, per-face part
labels with the label of the true handle (for the handle-contact rate).
"""

from __future__ import annotations

import re
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import trimesh

from benchmarks.errors import BenchError

__all__ = ["BenchObject", "Corpus", "DEFAULT_SIZE", "CATEGORY_SIZES", "MAX_FACES",
           "realistic_size", "rescale", "simplify"]

#: longest extent (m) given to an object in arbitrary units whose category is unknown
DEFAULT_SIZE = 0.2

#: realistic longest extents (m) of everyday categories, for corpora in arbitrary units
CATEGORY_SIZES: dict[str, float] = {
    "mug": 0.12, "cup": 0.10, "teacup": 0.10, "glass": 0.12, "vase": 0.25, "bottle": 0.25,
    "plier": 0.20, "pliers": 0.20, "hammer": 0.30, "knife": 0.22, "spoon": 0.18, "fork": 0.19,
    "spatula": 0.30, "screwdriver": 0.20, "wrench": 0.20, "scissors": 0.20, "teapot": 0.25,
    "kettle": 0.25, "pitcher": 0.24, "jug": 0.24, "pan": 0.40, "pot": 0.30, "bucket": 0.30,
    "bag": 0.35, "handbag": 0.35, "toothbrush": 0.19, "pencil": 0.18, "pen": 0.14,
    "watch": 0.08, "bowl": 0.16, "lamp": 0.40, "chair": 0.40, "glasses": 0.15, "bust": 0.30,
    "teddy": 0.30, "hand": 0.20, "airplane": 0.30, "fish": 0.25, "bird": 0.20,
}

#: meshes with more faces are simplified (quadric decimation) before the bench uses them
MAX_FACES = 6000


def realistic_size(category: str) -> float:
    """Realistic longest extent (m) of a category: a known word in its name, else 0.2 m."""
    words = [w for w in re.split(r"[^a-z]+", category.lower()) if w]
    for word in words:
        if word in CATEGORY_SIZES:
            return CATEGORY_SIZES[word]
        if word.endswith("s") and word[:-1] in CATEGORY_SIZES:
            return CATEGORY_SIZES[word[:-1]]
    return DEFAULT_SIZE


def rescale(mesh: trimesh.Trimesh, size: float) -> tuple[trimesh.Trimesh, float]:
    """A copy of ``mesh`` scaled about its bounding-box centre so its longest extent is ``size``.

    Returns the scaled mesh and the factor applied.
    """
    extent = float(np.max(mesh.extents))
    if not extent > 0:
        raise BenchError("cannot scale a mesh of zero extent")
    factor = size / extent
    out = mesh.copy()
    centre = out.bounds.mean(axis=0)
    out.apply_translation(-centre)
    out.apply_scale(factor)
    return out, factor


def simplify(mesh: trimesh.Trimesh, max_faces: int = MAX_FACES) -> trimesh.Trimesh:
    """``mesh`` with at most about ``max_faces`` faces: the harness's
    :func:`envs.decompose.simplify` (vertex clustering, recorded in ``metadata["simplified"]``)
    with the corpora's default size. Small meshes are returned unchanged.
    """
    from envs.decompose import simplify as harness_simplify

    return harness_simplify(mesh, max_faces)


@dataclass(frozen=True)
class BenchObject:
    """One object of a corpus.

    Attributes
    ----------
    corpus, name : str
        ``corpus/name`` identifies the object in the results.
    category : str
        Kind of object (``"mug"``, ``"hammer"``...), for the per-category tables.
    vertices : (V, 3) float
        In metres.
    faces : (F, 3) int
    face_labels : (F,) int or None
        Part label of each face, where the corpus knows the parts.
    handle_label : int or None
        The label of the true handle among ``face_labels``.
    has_handle : bool or None
        Whether the object has a part people grasp it by (None: unknown).
    source : str
        Where the mesh came from (path or generator call).
    scale : float
        Factor applied to the source's units to get metres.
    """

    corpus: str
    name: str
    category: str
    vertices: np.ndarray
    faces: np.ndarray
    face_labels: np.ndarray | None = None
    handle_label: int | None = None
    has_handle: bool | None = None
    source: str = ""
    scale: float = 1.0
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        v = np.ascontiguousarray(self.vertices, dtype=float)
        f = np.ascontiguousarray(self.faces, dtype=np.int64)
        if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
            raise BenchError(f"{self.uid}: need vertices (V, 3) and faces (F, 3), got "
                             f"{v.shape} and {f.shape}")
        if not np.isfinite(v).all() or f.min() < 0 or f.max() >= len(v):
            raise BenchError(f"{self.uid}: non-finite vertices or face indices out of range")
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)
        if self.face_labels is not None:
            labels = np.asarray(self.face_labels, dtype=np.int64)
            if labels.shape != (len(f),):
                raise BenchError(f"{self.uid}: face_labels must be ({len(f)},), got {labels.shape}")
            object.__setattr__(self, "face_labels", labels)
        if self.handle_label is not None and self.face_labels is None:
            raise BenchError(f"{self.uid}: a handle label needs face labels")

    @property
    def uid(self) -> str:
        return f"{self.corpus}/{self.name}"

    @property
    def labelled(self) -> bool:
        """True when the true handle faces are known."""
        return self.face_labels is not None and self.handle_label is not None

    def handle_faces(self) -> np.ndarray:
        """(m,) int: the faces of the true handle (empty when unknown)."""
        if not self.labelled:
            return np.zeros(0, dtype=np.int64)
        return np.flatnonzero(self.face_labels == self.handle_label)

    def mesh(self) -> trimesh.Trimesh:
        """The mesh, faces in this object's order (``process=False``)."""
        return trimesh.Trimesh(self.vertices, self.faces, process=False)

    def describe(self) -> dict[str, Any]:
        """JSON-ready facts recorded with each trial."""
        return {
            "corpus": self.corpus, "name": self.name, "category": self.category,
            "faces": int(len(self.faces)), "labelled": self.labelled, "has_handle": self.has_handle,
            "source": self.source, "scale": float(self.scale),
            "extent": float(np.max(self.vertices.max(axis=0) - self.vertices.min(axis=0))),
            **({"simplified": self.meta["simplified"]} if "simplified" in self.meta else {}),
        }


class Corpus(ABC):
    """A named source of objects. Subclasses set :attr:`name` and implement :meth:`objects`."""

    name: ClassVar[str] = ""
    description: ClassVar[str] = ""

    @abstractmethod
    def objects(self, limit: int | None = None) -> list[BenchObject]:
        """The first ``limit`` objects (all when None), in the corpus's fixed order."""

    def available(self) -> bool:
        """Whether the corpus's data is on this machine."""
        return True

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"
