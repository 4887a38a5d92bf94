"""The everyday kinds, each with the part a person grasps, fused the way CAD models are.

Every kind is a fixed design in natural size (metres), upright as it stands or lies, made of
closed primitives (:mod:`benchmarks.everyday.shapes`) fused by one manifold3d boolean: the
union of the solids, minus the union of the hollows. manifold3d's provenance says which solid
each face of the result lies on (as in :mod:`handlegrasp.synth.weld`), so a face is on the
handle exactly when it lies on a solid marked ``handle``. ``KINDS`` is the table of the kinds
and their grasped parts; ``probe`` marks the 16 designs of the session-7 probe.

Two other builds of the same kinds, as real model sets hold them: :func:`assemble`, an
assembly (each solid its own closed shell, pushed into the others, never fused), and any build
at a coarse :class:`~benchmarks.everyday.shapes.Detail` (a low-poly model: about 1/F of the
sections of every primitive).

A measuring set only: it is not in the training data and nothing is tuned to it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import trimesh

from benchmarks.everyday import kitchen, tools
from benchmarks.everyday.shapes import FULL, Detail, Solid
from handlegrasp.errors import InputError, MeshError

__all__ = ["Kind", "KINDS", "EverydayObject", "fuse", "shells", "build", "assemble",
           "kind_names"]


@dataclass(frozen=True)
class Kind:
    """An everyday kind: its name, the part a person grasps, its solids' maker (given the
    :class:`~benchmarks.everyday.shapes.Detail` to tessellate them at), and whether the
    session-7 probe had it."""

    name: str
    grasped: str
    solids: Callable[[Detail], list[Solid]]
    probe: bool = False


KINDS: tuple[Kind, ...] = (
    # the session-7 probe's 16
    Kind("kettle", "the arch over the lid", kitchen.kettle, True),
    Kind("suitcase", "the carry handle (arch) on top", tools.suitcase, True),
    Kind("basket", "the bail (thin arch) over the opening", kitchen.basket, True),
    Kind("iron", "the grip bar and its two posts over the soleplate", tools.iron, True),
    Kind("racket", "the grip, the thick lower shaft", tools.racket, True),
    Kind("umbrella", "the grip and the shaft", tools.umbrella, True),
    Kind("stein", "the D handle on the side", kitchen.stein, True),
    Kind("scissors", "the two finger loops", tools.scissors, True),
    Kind("flashlight", "the barrel below the head", tools.flashlight, True),
    Kind("cleaver", "the grip behind the blade", kitchen.cleaver, True),
    Kind("toolbox", "the grip bar and its two posts on the lid", tools.toolbox, True),
    Kind("cooler", "the bail (wide thin arch)", tools.cooler, True),
    Kind("hairdryer", "the pistol grip below the barrel", tools.hairdryer, True),
    Kind("pot_lid", "the knob (stem and top)", kitchen.pot_lid, True),
    Kind("mug", "the D handle on the side", kitchen.mug, True),
    Kind("drill", "the pistol grip between motor and battery", tools.drill, True),
    # kitchen
    Kind("frying_pan", "the long handle", kitchen.frying_pan),
    Kind("saucepan", "the long handle", kitchen.saucepan),
    Kind("wok", "the long handle or the helper lug", kitchen.wok),
    Kind("colander", "either side lug", kitchen.colander),
    Kind("teapot", "the D handle opposite the spout", kitchen.teapot),
    Kind("watering_can", "the arch on top", kitchen.watering_can),
    Kind("jug", "the D handle on the side", kitchen.jug),
    Kind("wine_glass", "the stem", kitchen.wine_glass),
    Kind("rolling_pin", "either end handle", kitchen.rolling_pin),
    Kind("ladle", "the long handle", kitchen.ladle),
    # tools, sports, household
    Kind("spray_bottle", "the neck under the head, with the trigger", tools.spray_bottle),
    Kind("plunger", "the stick", tools.plunger),
    Kind("golf_club", "the grip (not the thin shaft below it)", tools.golf_club),
    Kind("baseball_bat", "the thin handle and its knob", tools.baseball_bat),
    Kind("dumbbell", "the bar between the plates", tools.dumbbell),
    Kind("kettlebell", "the arch", tools.kettlebell),
    Kind("handbag", "the strap (tall thin arch)", tools.handbag),
    Kind("door_lever", "the lever arm", tools.door_lever),
    Kind("screwdriver", "the thick handle (not the thin shaft)", tools.screwdriver),
    Kind("paint_roller", "the grip at the end of the wire frame", tools.paint_roller),
    Kind("magnifying_glass", "the handle", tools.magnifying_glass),
    Kind("hand_bell", "the handle and its knob", tools.hand_bell),
    Kind("hand_saw", "the closed grip loop", tools.hand_saw),
)


def kind_names() -> list[str]:
    return [k.name for k in KINDS]


@dataclass(frozen=True)
class EverydayObject:
    """A fused (or assembled) everyday object.

    Attributes
    ----------
    name, grasped : the kind and its grasped part (:data:`KINDS`).
    mesh : trimesh.Trimesh
        One watertight body, metres (assembled: several closed shells that interpenetrate).
    solid_labels : (n_faces,) int
        The index into ``solid_names`` of the solid each face lies on (assembled: of the
        solid whose shell it belongs to).
    solid_names : tuple of str
    handle_solids : tuple of int
        The solids that make up the grasped part.
    assembled : bool
        The mesh is an assembly (:func:`shells`): the faces of each solid label are one closed
        shell of their own.
    """

    name: str
    grasped: str
    mesh: trimesh.Trimesh
    solid_labels: np.ndarray
    solid_names: tuple[str, ...]
    handle_solids: tuple[int, ...]
    assembled: bool = False

    @property
    def on_handle(self) -> np.ndarray:
        """(n_faces,) bool: the face lies on a solid of the grasped part."""
        return np.isin(self.solid_labels, self.handle_solids)

    def stretched(self, factors: Sequence[float]) -> EverydayObject:
        """The object scaled by ``factors`` (3,) along x, y, z about the origin: other
        proportions, the same faces and labels."""
        f = np.asarray(factors, dtype=float)
        if f.shape != (3,) or not np.all(f > 0):
            raise InputError(f"factors must be 3 positive numbers, got {factors}")
        mesh = self.mesh.copy()
        mesh.apply_scale(f)
        return replace(self, mesh=mesh)

    def shuffled(self, rng: np.random.Generator) -> EverydayObject:
        """The same mesh with its faces and its vertices in random orders (``rng``), the
        labels following their faces."""
        faces = rng.permutation(len(self.mesh.faces))
        order = rng.permutation(len(self.mesh.vertices))
        new_index = np.empty_like(order)
        new_index[order] = np.arange(len(order))
        mesh = trimesh.Trimesh(self.mesh.vertices[order], new_index[self.mesh.faces[faces]],
                               process=False)
        return replace(self, mesh=mesh, solid_labels=self.solid_labels[faces])

    def subdivided(self, max_edge: float) -> EverydayObject:
        """The same surface in finer triangles: every face split until no edge is longer than
        ``max_edge`` (metres), each new face keeping its face's solid label."""
        if not max_edge > 0:
            raise InputError(f"max_edge must be positive, got {max_edge}")
        vertices, faces, index = trimesh.remesh.subdivide_to_size(
            self.mesh.vertices, self.mesh.faces, max_edge, return_index=True)
        mesh = trimesh.Trimesh(vertices, faces, process=False)  # the split edges share vertices
        if len(mesh.faces) != len(faces) or not mesh.is_watertight:
            raise MeshError(f"subdividing {self.name} to {max_edge} m broke its surface")
        return replace(self, mesh=mesh, solid_labels=self.solid_labels[index])


def fuse(solids: Sequence[Solid]) -> tuple[trimesh.Trimesh, np.ndarray]:
    """One watertight body: the union of the solids that are not cuts, minus the union of the
    cuts; (mesh, (n_faces,) int index into ``solids`` of the solid each face lies on).

    Raises MeshError when a solid is not closed, or the result is not one watertight body.
    """
    import manifold3d

    from handlegrasp.synth.weld import labelled_mesh, to_manifold

    made = [to_manifold(s.mesh, i) for i, s in enumerate(solids)]
    ids = {m.original_id(): i for i, m in enumerate(made)}
    adds = [m for m, s in zip(made, solids, strict=True) if not s.cut]
    cuts = [m for m, s in zip(made, solids, strict=True) if s.cut]
    if not adds:
        raise InputError("an object needs at least one solid that is not a cut")
    body = manifold3d.Manifold.batch_boolean(adds, manifold3d.OpType.Add)
    if cuts:
        body = manifold3d.Manifold.batch_boolean([body, *cuts], manifold3d.OpType.Subtract)
    pieces = len(body.decompose())
    if pieces != 1:
        raise MeshError(f"the fused solids make {pieces} separate bodies, not one")
    mesh, labels = labelled_mesh(body, ids)
    if not mesh.is_watertight:
        raise MeshError("the fused mesh is not watertight")
    return mesh, labels


def shells(solids: Sequence[Solid]) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The solids as an assembly: each solid that is not a cut its own closed shell, that solid
    minus the union of the cuts (dropped when nothing is left), the shells concatenated as they
    are (interpenetrating, not fused); (mesh, (n_faces,) int index into ``solids`` of the shell
    each face belongs to: a face of a shell's cut wall is labelled with the shell's solid).

    Raises MeshError when a solid is not closed, a shell's faces come from neither its solid nor
    a cut, or a shell is not watertight.
    """
    import manifold3d

    from handlegrasp.synth.weld import labelled_mesh, to_manifold

    made = [to_manifold(s.mesh, i) for i, s in enumerate(solids)]
    ids = {m.original_id(): i for i, m in enumerate(made)}
    cut_ids = {i for i, s in enumerate(solids) if s.cut}
    cuts = [made[i] for i in sorted(cut_ids)]
    if len(cut_ids) == len(solids):
        raise InputError("an object needs at least one solid that is not a cut")
    meshes, labels = [], []
    for i, (m, s) in enumerate(zip(made, solids, strict=True)):
        if s.cut:
            continue
        shell = (manifold3d.Manifold.batch_boolean([m, *cuts], manifold3d.OpType.Subtract)
                 if cuts else m)
        if shell.is_empty():
            continue
        mesh, origin = labelled_mesh(shell, ids)
        if not set(np.unique(origin).tolist()) <= {i} | cut_ids:
            raise MeshError(f"the shell of solid {s.name!r} has faces of another solid")
        if not mesh.is_watertight:
            raise MeshError(f"the shell of solid {s.name!r} is not watertight")
        meshes.append(mesh)
        labels.append(np.full(len(mesh.faces), i, dtype=np.int64))
    if not meshes:
        raise MeshError("the cuts leave nothing of the solids")
    return trimesh.util.concatenate(meshes), np.concatenate(labels)


def _kind(kind: Kind | str) -> Kind:
    if isinstance(kind, Kind):
        return kind
    found = [k for k in KINDS if k.name == kind]
    if not found:
        raise InputError(f"unknown everyday kind {kind!r}; known: {', '.join(kind_names())}")
    return found[0]


def _made(kind: Kind | str, detail: Detail,
          join: Callable[[Sequence[Solid]], tuple[trimesh.Trimesh, np.ndarray]],
          ) -> EverydayObject:
    """The object of ``kind`` at ``detail``, its solids joined into one mesh by ``join``."""
    kind = _kind(kind)
    solids = kind.solids(detail)
    try:
        mesh, labels = join(solids)
    except MeshError as err:
        where = "" if detail == FULL else f" at coarse {detail.coarse}"
        raise MeshError(f"everyday kind {kind.name!r}{where}: {err}") from err
    return EverydayObject(kind.name, kind.grasped, mesh, labels,
                          tuple(s.name for s in solids),
                          tuple(i for i, s in enumerate(solids) if s.handle),
                          assembled=join is shells)


def build(kind: Kind | str, detail: Detail = FULL) -> EverydayObject:
    """The fused, labelled object of ``kind`` (a :class:`Kind` or its name) at ``detail``
    (:func:`fuse`)."""
    return _made(kind, detail, fuse)


def assemble(kind: Kind | str, detail: Detail = FULL) -> EverydayObject:
    """The object of ``kind`` (a :class:`Kind` or its name) at ``detail`` as an assembly of
    closed shells, each face labelled with its shell's solid (:func:`shells`)."""
    return _made(kind, detail, shells)
