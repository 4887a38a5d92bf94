"""Synthetic objects: superquadric parts, the welded mesh, per-face part labels, the handle.

A :class:`SynthSpec` is the cheap description (parameters and label, no mesh), enough to train
on ideal codes; :meth:`SynthSpec.build` welds the parts into a watertight :class:`SynthObject`
so the whole pipeline (segmentation, fitting) can run on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from handlegrasp.errors import InputError, choices
from handlegrasp.synth.primitives import N_PARAMS
from handlegrasp.synth.templates import TEMPLATE_FUNCTIONS, TEMPLATES
from handlegrasp.synth.weld import weld

__all__ = [
    "SynthSpec",
    "SynthObject",
    "N_VARIATIONS",
    "N_TRAIN",
    "SPLITS",
    "RESOLUTION",
    "template_spec",
    "make_object",
    "specs",
    "dataset",
    "transformed",
    "random_pose",
]

N_VARIATIONS = 72  # paper IV.A: 72 examples of each object
N_TRAIN = 36  # the first 36 variations train, the other 36 test
SPLITS = ("train", "test", "all")
RESOLUTION = 20  # superquadric mesh resolution: 1,520 faces per part before the union


def _check_params(params: np.ndarray, handle: int) -> np.ndarray:
    p = np.asarray(params, dtype=float)
    if p.ndim != 2 or p.shape[1] != N_PARAMS or len(p) < 1 or not np.isfinite(p).all():
        raise InputError(f"params must be a finite (S, {N_PARAMS}) array, got shape {p.shape}")
    if not 0 <= handle < len(p):
        raise InputError(f"handle must index one of the {len(p)} parts, got {handle}")
    p.setflags(write=False)
    return p


@dataclass(frozen=True)
class SynthSpec:
    """The description of one synthetic object.

    Attributes
    ----------
    name : str
        Template or object name (``"mug"``, ``"pan"``, ...).
    variation : int
        Which variation of that object.
    params : (S, 15) float
        Superquadric parameters of the parts (in the order of
        docs/ARCHITECTURE.md, "Superquadric parameters").
    handle : int
        Index of the part people grasp.
    category : str
        ``"train"`` or ``"test"`` for templates; a room (``"kitchen"``...) for novel objects.
    """

    name: str
    variation: int
    params: np.ndarray
    handle: int
    category: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", _check_params(self.params, self.handle))

    @property
    def parts(self) -> list:
        """The parts as :class:`handlegrasp.superquadric.Superquadric` values."""
        from handlegrasp.superquadric import Superquadric

        return [Superquadric(p) for p in self.params]

    def build(self, resolution: int = RESOLUTION) -> SynthObject:
        """Weld the parts into one watertight mesh with per-face part labels."""
        meshes = [part.to_mesh(resolution) for part in self.parts]
        mesh, labels = weld(meshes)
        return SynthObject(self, mesh, labels)


@dataclass(frozen=True)
class SynthObject:
    """A synthetic object with its welded mesh.

    Attributes
    ----------
    spec : SynthSpec
    mesh : trimesh.Trimesh
        One connected, watertight body.
    face_labels : (n_faces,) int
        For each face, the index of the part whose surface it lies on.
    """

    spec: SynthSpec
    mesh: trimesh.Trimesh
    face_labels: np.ndarray

    def __post_init__(self) -> None:
        labels = np.asarray(self.face_labels, dtype=np.int64)
        if labels.shape != (len(self.mesh.faces),):
            raise InputError(
                f"face_labels must be ({len(self.mesh.faces)},), one per face, got {labels.shape}"
            )
        if labels.min() < 0 or labels.max() >= len(self.spec.params):
            raise InputError(f"face_labels must lie in [0, {len(self.spec.params)})")
        labels.setflags(write=False)
        object.__setattr__(self, "face_labels", labels)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def handle(self) -> int:
        return self.spec.handle

    @property
    def params(self) -> np.ndarray:
        return self.spec.params

    @property
    def parts(self) -> list:
        return self.spec.parts

    def part_faces(self, index: int) -> np.ndarray:
        """(m,) int: indices of the faces of part ``index``."""
        return np.flatnonzero(self.face_labels == index)


def _template_index(template: str | int) -> int:
    if isinstance(template, (int, np.integer)) and not isinstance(template, bool):
        if 0 <= template < len(TEMPLATES):
            return int(template)
    elif template in TEMPLATE_FUNCTIONS:
        return TEMPLATES.index(template)
    raise InputError(f"unknown template {template!r}; valid: {choices(TEMPLATES)}")


def template_spec(template: str | int, variation: int, seed: int = 0) -> SynthSpec:
    """The parameters and label of one variation of a training template (no mesh).

    Deterministic: the same (template, variation, seed) always gives the same object.
    """
    index = _template_index(template)
    if not 0 <= variation < N_VARIATIONS:
        raise InputError(f"variation must be in [0, {N_VARIATIONS}), got {variation}")
    rng = np.random.default_rng([int(seed), index, int(variation)])
    parts, handle = TEMPLATE_FUNCTIONS[TEMPLATES[index]](rng)
    split = "train" if variation < N_TRAIN else "test"
    return SynthSpec(TEMPLATES[index], int(variation), np.stack(parts), handle, split)


def make_object(
    template: str | int, variation: int, seed: int = 0, resolution: int = RESOLUTION
) -> SynthObject:
    """One variation of a training template, welded (see :func:`template_spec`)."""
    return template_spec(template, variation, seed).build(resolution)


def _variations(split: str) -> range:
    if split == "train":
        return range(N_TRAIN)
    if split == "test":
        return range(N_TRAIN, N_VARIATIONS)
    if split == "all":
        return range(N_VARIATIONS)
    raise InputError(f"unknown split {split!r}; valid: {choices(SPLITS)}")


def specs(split: str = "train", seed: int = 0) -> list[SynthSpec]:
    """Every template's variations of one split, without meshes (cheap)."""
    return [template_spec(t, v, seed) for t in TEMPLATES for v in _variations(split)]


def dataset(split: str = "train", seed: int = 0, resolution: int = RESOLUTION) -> list[SynthObject]:
    """Every template's variations of one split, welded (about 20 ms per object)."""
    return [s.build(resolution) for s in specs(split, seed)]


def transformed(
    spec: SynthSpec, rotation: np.ndarray, translation, scale: float = 1.0
) -> SynthSpec:
    """The same object after ``x -> scale * rotation @ x + translation``."""
    from handlegrasp.synth.primitives import transform_params

    moved = np.stack([transform_params(p, rotation, translation, scale) for p in spec.params])
    return SynthSpec(spec.name, spec.variation, moved, spec.handle, spec.category)


def random_pose(rng: np.random.Generator, scale_range: tuple[float, float] = (0.5, 2.0)):
    """A random rotation (3, 3), translation (3,) and log-uniform scale."""
    from scipy.spatial.transform import Rotation

    rotation = Rotation.random(random_state=rng).as_matrix()
    translation = rng.uniform(-1.0, 1.0, 3)
    scale = float(np.exp(rng.uniform(*np.log(scale_range))))
    return rotation, translation, scale
