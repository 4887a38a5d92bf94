"""Hollow, open-topped, thin-walled containers with handles, labelled face by face (issue 13).

Built as real ones are: the body is an outer solid of revolution minus an inner one (the
cavity, which pokes out above the rim so the top is open), and the handles are tubes unioned
to the outside wall, all by manifold3d, whose provenance tracking says for every face which
input solid it lies on (:func:`handlegrasp.synth.weld.labelled_mesh`). Label 0 is the body
(outer wall, base, rim, inner wall, inside base), label 1 the handle (every handle tube: a
pot's two lugs are one label).

The kinds and their proportions are in :mod:`handlegrasp.synth.containers`; a scanner's or a
modeller's defects (a body with no thickness, few faces, noise) in
:mod:`handlegrasp.synth.defects`. Evaluation only: never among the training templates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from handlegrasp.errors import InputError, MeshError, choices
from handlegrasp.synth.containers import KIND_FUNCTIONS, KINDS, Design
from handlegrasp.synth.defects import DEFECTS, apply_defect
from handlegrasp.synth.sweep import revolve, tube
from handlegrasp.synth.weld import labelled_mesh, to_manifold

__all__ = ["HollowSpec", "HollowObject", "hollow_spec", "hollow_specs", "make_hollow",
           "N_HOLLOW_VARIATIONS", "OUTER", "INNER", "HANDLE", "BODY_LABEL", "HANDLE_LABEL"]

N_HOLLOW_VARIATIONS = 100  # variations a kind can draw (the benchmark uses the first few)
OUTER, INNER, HANDLE = 0, 1, 2  # which input solid a face lies on (``HollowObject.surface``)
BODY_LABEL, HANDLE_LABEL = 0, 1  # part labels (``HollowObject.face_labels``)
# The cavity rises this many walls above the rim, so the subtraction opens the top cleanly
# (no coplanar faces at the rim).
CAVITY_OVERSHOOT = 3.0


@dataclass(frozen=True)
class HollowSpec:
    """One hollow container: kind, variation, seed and defect (cheap; no mesh).

    ``name`` is the kind and ``category`` the defect, so the benchmark's caches and miss counts
    tell the variants apart.
    """

    name: str
    variation: int
    seed: int = 0
    defect: str = "none"

    def __post_init__(self) -> None:
        if self.name not in KIND_FUNCTIONS:
            raise InputError(f"unknown container kind {self.name!r}; valid: {choices(KINDS)}")
        if not 0 <= self.variation < N_HOLLOW_VARIATIONS:
            raise InputError(f"variation must be in [0, {N_HOLLOW_VARIATIONS}), "
                             f"got {self.variation}")
        if self.defect not in DEFECTS:
            raise InputError(f"unknown defect {self.defect!r}; valid: {choices(DEFECTS)}")

    @property
    def category(self) -> str:
        return self.defect

    @property
    def handle(self) -> int:
        return HANDLE_LABEL

    def _key(self) -> list[int]:
        return [int(self.seed), KINDS.index(self.name), int(self.variation)]

    def design(self) -> Design:
        """The drawn proportions (the same for every defect of this kind/variation/seed)."""
        return KIND_FUNCTIONS[self.name](np.random.default_rng(self._key()))

    def build(self) -> HollowObject:
        """Mesh the design, then apply the defect (its randomness seeded apart from the shape)."""
        design = self.design()
        mesh, surface = carve(design)
        mesh, surface = apply_defect(self.defect, mesh, surface, design.height,
                                     np.random.default_rng([*self._key(), 1]))
        labels = np.where(surface == HANDLE, HANDLE_LABEL, BODY_LABEL)
        return HollowObject(self, design, mesh, labels, surface)


def carve(design: Design) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The welded container of ``design``: (outer - cavity) + handles.

    Returns
    -------
    mesh : trimesh.Trimesh
        One watertight body.
    surface : (n_faces,) int
        :data:`OUTER`, :data:`INNER` or :data:`HANDLE`: the input solid of each face.
    """
    import manifold3d

    z, r = design.heights, design.radii
    inner_z = np.concatenate([[design.base], z[z > design.base],
                              [design.height + CAVITY_OVERSHOOT * design.wall]])
    inner_r = np.interp(inner_z, z, r) - design.wall
    if np.any(inner_r <= 0):
        raise MeshError("the wall is thicker than the body's radius")
    pieces = [revolve(r, z), revolve(inner_r, inner_z)]
    pieces += [tube(h.path, h.cross, h.normal) for h in design.handles]
    solids = [to_manifold(m, i) for i, m in enumerate(pieces)]
    ids = {s.original_id(): min(i, HANDLE) for i, s in enumerate(solids)}
    body = manifold3d.Manifold.batch_boolean(solids[:2], manifold3d.OpType.Subtract)
    whole = manifold3d.Manifold.batch_boolean([body, *solids[2:]], manifold3d.OpType.Add)
    if len(whole.decompose()) != 1:
        raise MeshError("the handles do not weld to the body into one piece")
    mesh, surface = labelled_mesh(whole, ids)
    if not mesh.is_watertight:
        raise MeshError("the carved container is not watertight")
    return mesh, surface


@dataclass(frozen=True)
class HollowObject:
    """A hollow container's mesh and labels.

    Attributes
    ----------
    spec : HollowSpec
    design : Design
    mesh : trimesh.Trimesh
        Watertight unless the defect removed the inner wall (``"single-surface"``).
    face_labels : (n_faces,) int
        :data:`BODY_LABEL` or :data:`HANDLE_LABEL`.
    surface : (n_faces,) int
        The input solid of each face (:data:`OUTER`, :data:`INNER`, :data:`HANDLE`).
    """

    spec: HollowSpec
    design: Design
    mesh: trimesh.Trimesh
    face_labels: np.ndarray
    surface: np.ndarray

    def __post_init__(self) -> None:
        for name in ("face_labels", "surface"):
            value = np.asarray(getattr(self, name), dtype=np.int64)
            if value.shape != (len(self.mesh.faces),):
                raise InputError(f"{name} must be ({len(self.mesh.faces)},), one per face, "
                                 f"got {value.shape}")
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    name = property(lambda self: self.spec.name)
    variation = property(lambda self: self.spec.variation)
    category = property(lambda self: self.spec.category)
    handle = property(lambda self: HANDLE_LABEL)
    n_parts = property(lambda self: 2)

    def part_faces(self, index: int) -> np.ndarray:
        """(m,) int: indices of the faces of part ``index``."""
        return np.flatnonzero(self.face_labels == index)


def hollow_spec(kind: str, variation: int, seed: int = 0, defect: str = "none") -> HollowSpec:
    """One container; deterministic in (kind, variation, seed), the defect aside."""
    return HollowSpec(kind, int(variation), int(seed), defect)


def make_hollow(kind: str, variation: int, seed: int = 0, defect: str = "none") -> HollowObject:
    """One container, meshed (see :func:`hollow_spec`)."""
    return hollow_spec(kind, variation, seed, defect).build()


def hollow_specs(per_kind: int = 5, seed: int = 0, defect: str = "none",
                 kinds: tuple[str, ...] = KINDS) -> list[HollowSpec]:
    """The first ``per_kind`` variations of each kind, kind-major."""
    return [hollow_spec(k, v, seed, defect) for k in kinds for v in range(per_kind)]
