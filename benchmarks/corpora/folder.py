"""Corpora from folders of meshes: any folder, the Princeton Shape Benchmark layout, psb-seg.

Meshes in such folders are in arbitrary units, so each is scaled about its centre to the
realistic longest extent of its category (:func:`~benchmarks.corpora.base.realistic_size`,
0.2 m when unknown). Categories come from Princeton ``.cla`` class files when the folder has
them (``db/*/m*/m*.off`` models are named ``m<ID>``), else from the mesh's parent folder.
"""

from __future__ import annotations

import csv
import json
import os
import re
from pathlib import Path

import numpy as np
import trimesh

from benchmarks.errors import BenchError
from handlegrasp.errors import choices

from .base import MAX_FACES, BenchObject, Corpus, realistic_size, rescale, simplify

__all__ = ["FolderCorpus", "PSBSegCorpus", "read_cla", "MESH_SUFFIXES", "psb_seg_dir",
           "read_handles", "off_in_frame", "transfer_faces"]

MESH_SUFFIXES = (".off", ".obj", ".stl", ".ply", ".glb", ".gltf")


def read_cla(path: str | os.PathLike[str]) -> dict[int, str]:
    """Model id -> class name from a Princeton Shape Benchmark ``.cla`` file.

    The format: ``PSB 1``, then ``numClasses numModels``, then per class a line
    ``name parent count`` followed by ``count`` model ids.
    """
    tokens = Path(path).read_text(errors="replace").split("\n")
    lines = [t.strip() for t in tokens if t.strip()]
    if len(lines) < 2 or not lines[0].startswith("PSB"):
        raise BenchError(f"{path}: not a Princeton .cla file (no 'PSB' header)")
    out: dict[int, str] = {}
    i = 2
    while i < len(lines):
        parts = lines[i].split()
        if len(parts) != 3 or not parts[2].isdigit():
            raise BenchError(f"{path}: line {lines[i]!r} is not 'name parent count'")
        name, count = parts[0], int(parts[2])
        for model in lines[i + 1:i + 1 + count]:
            out[int(model)] = name
        i += 1 + count
    return out


def _interleave(groups: dict[str, list[Path]]) -> list[Path]:
    """Round-robin over categories, so that any limit keeps every category."""
    out: list[Path] = []
    queues = [list(v) for _, v in sorted(groups.items())]
    while any(queues):
        for q in queues:
            if q:
                out.append(q.pop(0))
    return out


#: the up axes a folder corpus may be given (``--up``), as unit vectors
UP_AXES: dict[str, tuple[float, float, float]] = {
    "x": (1.0, 0.0, 0.0), "-x": (-1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0),
    "-y": (0.0, -1.0, 0.0), "z": (0.0, 0.0, 1.0), "-z": (0.0, 0.0, -1.0),
}


def up_axis(name: str | None) -> tuple[float, float, float] | None:
    """The unit vector of an up-axis name (``"y"``, ``"-z"``...), None for None.

    Raises
    ------
    BenchError
        Not one of :data:`UP_AXES` (the message lists them).
    """
    if name is None:
        return None
    key = str(name).strip().lower()
    if key.startswith("+"):
        key = key[1:]
    if key not in UP_AXES:
        raise BenchError(f"unknown up axis {name!r}: one of {choices(UP_AXES)}")
    return UP_AXES[key]


class FolderCorpus(Corpus):
    """Every mesh under a folder (searched recursively, ``.off .obj .stl .ply .glb .gltf``).

    Parameters
    ----------
    root : path
        The folder.
    name : str or None
        Corpus name in the results (default: the folder's name).
    size : float or None
        Longest extent (m) to scale every mesh to; None: by category (0.2 m when unknown).
    max_faces : int
        Larger meshes are simplified first.
    up : str or None
        The files' up axis (one of :data:`UP_AXES`, e.g. ``"y"`` for the +y-up convention of
        OBJ and glTF exports); None: the class's :attr:`up`.

    Attributes
    ----------
    up : (3,) float or None
        The files' up axis, turned to the bench's +z (the table's normal) after rescaling; None
        (any folder, unless given): as stored, since a folder of meshes states no convention.
    """

    description = "a folder of meshes (Princeton .off layout with .cla classes, NTU .obj...)"
    up: tuple[float, float, float] | None = None

    def __init__(self, root: str | os.PathLike[str], name: str | None = None,
                 size: float | None = None, max_faces: int = MAX_FACES,
                 up: str | None = None) -> None:
        self.root = Path(root)
        if up is not None:
            self.up = up_axis(up)
        if not self.root.is_dir():
            raise BenchError(f"{self.root}: not a folder of meshes")
        self.name = name or self.root.resolve().name  # type: ignore[misc]
        self.size = size
        self.max_faces = int(max_faces)

    def _classes(self) -> dict[int, str]:
        classes: dict[int, str] = {}
        for cla in sorted(self.root.rglob("*.cla")):
            classes.update(read_cla(cla))
        return classes

    def _category(self, path: Path, classes: dict[int, str]) -> str:
        match = re.fullmatch(r"m(\d+)", path.stem)
        if match and int(match.group(1)) in classes:
            return classes[int(match.group(1))]
        parent = path.parent
        if parent.resolve() != self.root.resolve() and not re.fullmatch(r"m?\d+", parent.name):
            return parent.name
        return "unknown"

    def paths(self) -> list[tuple[Path, str]]:
        """The meshes and their categories, in corpus order."""
        classes = self._classes()
        groups: dict[str, list[Path]] = {}
        for path in sorted(p for p in self.root.rglob("*") if p.suffix.lower() in MESH_SUFFIXES):
            groups.setdefault(self._category(path, classes), []).append(path)
        category = {p: c for c, ps in groups.items() for p in ps}
        return [(p, category[p]) for p in _interleave(groups)]

    def _has_handle(self, path: Path, category: str) -> bool | None:
        return None

    def _handle_labels(self, path: Path, mesh: trimesh.Trimesh, centre: np.ndarray,
                       factor: float) -> np.ndarray | None:
        """(F,) int face labels of ``mesh`` (1 on the true handle, 0 elsewhere), or None where
        the folder does not say where the handle is."""
        return None

    def objects(self, limit: int | None = None) -> list[BenchObject]:
        from handlegrasp.mesh import load_mesh

        found = self.paths()
        if not found:
            raise BenchError(f"{self.root}: holds no mesh ({', '.join(MESH_SUFFIXES)})")
        out = []
        used: set[str] = set()
        for path, category in found[:limit]:
            mesh = simplify(load_mesh(path), self.max_faces)
            meta = {k: mesh.metadata[k] for k in ("simplified",) if k in mesh.metadata}
            size = self.size if self.size is not None else realistic_size(category)
            centre = mesh.bounds.mean(axis=0)  # rescale's centre, in the file's units
            mesh, factor = rescale(mesh, size)
            labels = self._handle_labels(path, mesh, centre, factor)
            if self.up is not None:  # turning keeps the faces' order, so the labels still hold
                mesh.apply_transform(trimesh.geometry.align_vectors(self.up, [0.0, 0.0, 1.0]))
            name = path.relative_to(self.root).with_suffix("").as_posix()
            if name in used:
                name = path.relative_to(self.root).as_posix()
            used.add(name)
            out.append(BenchObject(
                corpus=self.name, name=name, category=category.lower(), vertices=mesh.vertices,
                faces=mesh.faces, has_handle=self._has_handle(path, category),
                face_labels=labels, handle_label=None if labels is None else 1,
                source=str(path), scale=factor, meta=meta,
            ))
        return out


def read_handles(root: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """Mesh number (``"21"``) -> (m,) int handle faces of the OFF file, from psb-seg's
    ``handles.json`` (empty where the file is absent)."""
    path = Path(root) / "handles.json"
    if not path.is_file():
        return {}
    return {str(k): np.asarray(v["handle_faces"], dtype=np.int64)
            for k, v in json.loads(path.read_text()).items()}


def off_in_frame(path: str | os.PathLike[str], centre: np.ndarray,
                 factor: float) -> trimesh.Trimesh:
    """The mesh file as stored (its own face order, ``process=False``), moved by ``-centre``
    and scaled by ``factor``: into the frame of the bench's (simplified, rescaled) copy."""
    raw = trimesh.load(path, process=False)
    return trimesh.Trimesh((np.asarray(raw.vertices) - centre) * factor, raw.faces,
                           process=False)


def transfer_faces(original: trimesh.Trimesh, flags: np.ndarray,
                   mesh: trimesh.Trimesh) -> np.ndarray:
    """(F,) bool on ``mesh``'s faces: the flag ((F0,) bool) of the ``original`` face whose
    centroid is nearest each face's centroid (both meshes in one frame)."""
    from scipy.spatial import cKDTree

    _, nearest = cKDTree(original.triangles_center).query(mesh.triangles_center)
    return np.asarray(flags, dtype=bool)[nearest]


def psb_seg_dir() -> Path:
    """``../shared/data/psb-seg`` beside the project root (``$HANDLEGRASP_PSB_SEG`` overrides)."""
    env = os.environ.get("HANDLEGRASP_PSB_SEG")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2].parent / "shared" / "data" / "psb-seg"


class PSBSegCorpus(FolderCorpus):
    """The Princeton Segmentation Benchmark subset (Cup, Plier, Vase) where present; the cups
    of genus 1 and the pliers have handles. The 13 cups of ``handles.json`` are labelled: a
    face of the bench's mesh is on the handle when the nearest OFF face (by centroid) is one
    of its ``handle_faces``."""

    name = "psb-seg"
    description = "Princeton Segmentation Benchmark subset in ../shared/data/psb-seg, upright"
    #: its meshes stand with +y up (the cups' outer bottoms face -y: 2-4 times the area facing
    #: +y, the thin rim; the vases' heights are along y); turned so they stand on the table
    up = (0.0, 1.0, 0.0)

    def __init__(self, root: str | os.PathLike[str] | None = None,
                 max_faces: int = MAX_FACES) -> None:
        self.root = Path(root) if root is not None else psb_seg_dir()
        self.name = "psb-seg"  # type: ignore[misc]
        self.size = None
        self.max_faces = int(max_faces)
        self._manifest: dict[str, tuple[str, int]] | None = None

    def available(self) -> bool:
        return (self.root / "off").is_dir()

    def _read_manifest(self) -> dict[str, tuple[str, int]]:
        if self._manifest is None:
            self._manifest = {}
            manifest = self.root / "MANIFEST.tsv"
            if manifest.is_file():
                with manifest.open(newline="") as fh:
                    for row in csv.DictReader(fh, delimiter="\t"):
                        genus = int(row["genus"]) if row.get("genus", "").isdigit() else -1
                        self._manifest[Path(row["file"]).name] = (row["category"], genus)
        return self._manifest

    def paths(self) -> list[tuple[Path, str]]:
        if not self.available():
            raise BenchError(f"the psb-seg corpus is not on this machine (looked in {self.root})")
        manifest = self._read_manifest()
        labelled = read_handles(self.root)
        groups: dict[str, list[Path]] = {}
        # the labelled cups first, so that a limit keeps the cups whose handles are scored
        for path in sorted((self.root / "off").glob("*.off"), key=lambda p: (
                p.stem not in labelled, int(p.stem) if p.stem.isdigit() else 0)):
            category = manifest.get(path.name, ("unknown", -1))[0]
            groups.setdefault(category, []).append(path)
        category = {p: c for c, ps in groups.items() for p in ps}
        return [(p, category[p]) for p in _interleave(groups)]

    def _handle_labels(self, path: Path, mesh: trimesh.Trimesh, centre: np.ndarray,
                       factor: float) -> np.ndarray | None:
        faces = read_handles(self.root).get(path.stem)
        if faces is None:
            return None
        original = off_in_frame(path, centre, factor)
        handle = np.zeros(len(original.faces), dtype=bool)
        handle[faces] = True
        return transfer_faces(original, handle, mesh).astype(np.int64)

    def _has_handle(self, path: Path, category: str) -> bool | None:
        kind, genus = self._read_manifest().get(path.name, (category, -1))
        if kind.lower() == "cup":
            return genus >= 1 if genus >= 0 else None
        return kind.lower() == "plier"
