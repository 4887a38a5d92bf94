"""Load, validate and repair triangle meshes.

:func:`load_mesh` is the one door through which every mesh enters handlegrasp. It reads OFF, OBJ,
STL, PLY and GLB/GLTF files (or takes a :class:`trimesh.Trimesh` or :class:`trimesh.Scene`),
turns a scene into one mesh, rejects what cannot be used with a
:class:`~handlegrasp.errors.MeshError` that says what is wrong, and repairs only what is safe
to repair:

- duplicate vertices are merged (face order and count unchanged);
- degenerate (zero-area) and duplicate faces are dropped;
- winding is made consistent and, for a closed mesh, normals point outward.

"Degenerate" is judged relative to the mesh's size (:data:`DEGENERATE_RTOL`), never in absolute
units, so the same shape keeps the same faces at any scale and pose.

Before a file is parsed, its size is checked against ``max_bytes`` and, where the header states
counts (binary STL, OFF, PLY), the face count against ``max_faces``; a binary STL's size must be
84 + 50 * its triangle count. STL coordinates are checked for NaN/inf before trimesh computes
anything from them.

A mesh that needed none of this keeps its faces exactly, in order: segmentation results are
compared face by face. What was changed is listed in ``mesh.metadata["repairs"]`` (a list of
strings) and logged at INFO level on the ``handlegrasp.mesh`` logger.
"""

from __future__ import annotations

import logging
from os import PathLike
from pathlib import Path

import numpy as np
import trimesh

from handlegrasp.errors import MeshError, choices
from handlegrasp.winding import fix_winding

__all__ = ["load_mesh", "ply_face_count", "SUPPORTED_FORMATS", "MAX_FACES", "MAX_BYTES",
           "MIN_EXTENT", "MAX_EXTENT", "DEGENERATE_RTOL"]

log = logging.getLogger(__name__)

SUPPORTED_FORMATS: tuple[str, ...] = ("off", "obj", "stl", "ply", "glb", "gltf")
MAX_FACES = 2_000_000
MAX_BYTES = 1 << 30  # 1 GiB: files larger than this are refused before they are read
# Bytes of a file's start searched for an OFF or PLY header's counts.
HEADER_BYTES = 65_536
# Longest bounding-box extent outside this range is taken for a unit error (metres vs microns).
MIN_EXTENT = 1e-6
MAX_EXTENT = 1e6
# A face is degenerate when it has fewer than three distinct vertices or its height (twice its
# area over its longest edge) is below this share of the longest extent. 1e-10 lies ~450x above
# the rounding of coordinates 1000 extents from the origin (1000 * 2.2e-16: a collinear face is
# dropped in any pose) and ~350x below real slivers, which a closed mesh needs to stay closed (the
# boolean unions of the synthetic objects leave faces down to 3.5e-8 of the extent high).
# trimesh's nondegenerate_faces compares heights with an absolute 1e-8 instead: it dropped such
# slivers once an object was scaled below ~0.1 units, which opened the mesh and made its frame,
# parts and handle depend on the scale.
DEGENERATE_RTOL = 1e-10

MeshSource = str | PathLike[str] | trimesh.Trimesh | trimesh.Scene


def load_mesh(
    source: MeshSource,
    *,
    max_faces: int = MAX_FACES,
    max_bytes: int = MAX_BYTES,
    repair: bool = True,
) -> trimesh.Trimesh:
    """Load, validate and (safely) repair a triangle mesh.

    Parameters
    ----------
    source
        A path to an OFF, OBJ, STL, PLY, GLB or GLTF file, or a ``trimesh.Trimesh`` /
        ``trimesh.Scene`` (which is copied, never modified).
    max_faces
        Refuse meshes with more faces than this (default 2,000,000); for binary STL, OFF and PLY
        files the count in the header is checked before the file is parsed.
    max_bytes
        Refuse files larger than this many bytes before reading them (default 1 GiB).
    repair
        Apply the safe repairs listed in the module docstring. With ``False`` the mesh is only
        validated.

    Returns
    -------
    trimesh.Trimesh
        The mesh; ``mesh.metadata["repairs"]`` lists what was changed (empty when nothing was)
        and ``mesh.metadata["face_index"]`` (n_faces,) int gives, for each face, its index in the
        input (the identity unless faces were dropped).

    Raises
    ------
    MeshError
        Missing path, a directory, an unknown or unreadable format, an empty file, points without
        faces, NaN or infinite coordinates, face indices out of range, zero area, an absurd scale,
        too many faces, a file larger than ``max_bytes``, or a binary STL whose size does not match
        its header's triangle count.
    """
    if isinstance(source, trimesh.Trimesh):
        mesh = trimesh.Trimesh(
            vertices=np.array(source.vertices, dtype=float),
            faces=np.array(source.faces, dtype=np.int64),
            process=False,
        )
        name = "the given mesh"
    elif isinstance(source, trimesh.Scene):
        mesh = _scene_to_mesh(source, "the given scene")
        name = "the given scene"
    elif isinstance(source, str | PathLike):
        path = Path(source)
        name = str(path)
        mesh = _read(path, max_faces=max_faces, max_bytes=max_bytes)
    else:
        raise MeshError(
            f"cannot load a mesh from {type(source).__name__}; "
            "pass a file path or a trimesh.Trimesh / trimesh.Scene"
        )
    _validate(mesh, name, max_faces)
    mesh.metadata["face_index"] = np.arange(len(mesh.faces))
    repairs = _repair(mesh) if repair else []
    if len(mesh.faces) == 0:
        raise MeshError(f"{name}: no faces are left after dropping degenerate ones")
    mesh.metadata["repairs"] = repairs
    mesh.metadata["source"] = name
    for what in repairs:
        log.info("%s: %s", name, what)
    return mesh


def _read(path: Path, *, max_faces: int, max_bytes: int) -> trimesh.Trimesh:
    if not path.exists():
        raise MeshError(f"{path}: no such file")
    if path.is_dir():
        raise MeshError(f"{path}: is a directory, not a mesh file")
    ext = path.suffix.lower().lstrip(".")
    if ext not in SUPPORTED_FORMATS:
        raise MeshError(
            f"{path}: unknown mesh format {path.suffix or '(no extension)'!r}; "
            f"valid formats are {choices(SUPPORTED_FORMATS)}"
        )
    size = path.stat().st_size
    if size == 0:
        raise MeshError(f"{path}: the file is empty")
    if size > max_bytes:
        raise MeshError(
            f"{path}: the file has {size:,} bytes, more than the limit of {max_bytes:,} bytes; "
            "raise it with load_mesh(..., max_bytes=N) or the command's --max-file-size N"
        )
    _check_header(path, ext, size, max_faces)
    try:
        if ext == "stl":
            return _read_stl(path)
        loaded = trimesh.load(path, file_type=ext, process=False, force=None)
    except MeshError:
        raise
    except Exception as exc:  # trimesh raises many types for corrupt files
        text = str(exc)
        if "out of bounds" in text or "outside the range" in text:
            raise MeshError(f"{path}: face indices out of range of the vertices ({text})") from exc
        raise MeshError(f"{path}: cannot read it as {ext.upper()}: {text}") from exc
    if isinstance(loaded, trimesh.Scene):
        return _scene_to_mesh(loaded, str(path))
    if isinstance(loaded, trimesh.Trimesh):
        return trimesh.Trimesh(
            vertices=np.array(loaded.vertices, dtype=float),
            faces=np.array(loaded.faces, dtype=np.int64),
            process=False,
        )
    if isinstance(loaded, trimesh.PointCloud) or hasattr(loaded, "vertices"):
        raise MeshError(f"{path}: has points but no faces; a triangle mesh is needed (plan_grasp "
                        "and 'handlegrasp grasp' take it as a point cloud)")
    raise MeshError(f"{path}: holds a {type(loaded).__name__}, not a triangle mesh")


def _too_many_faces(name: str, count: int, max_faces: int, where: str = "has") -> MeshError:
    return MeshError(
        f"{name}: {where} {count:,} faces, more than the limit of {max_faces:,}; simplify it, or "
        "raise the limit with load_mesh(..., max_faces=N) or the command's --max-faces N"
    )


def _check_header(path: Path, ext: str, size: int, max_faces: int) -> None:
    """Refuse, from the file's first bytes, a binary STL whose size disagrees with its triangle
    count, and a binary STL, OFF or PLY file whose header states more than ``max_faces`` faces.

    Headers this cannot parse are left for the format's reader to refuse.
    """
    if ext not in ("stl", "off", "ply"):
        return
    with path.open("rb") as fh:
        head = fh.read(HEADER_BYTES)
    if ext == "stl":
        _check_stl_header(path, head, size, max_faces)
        return
    count = _off_face_count(head) if ext == "off" else _ply_face_count(head)
    if count is not None and count > max_faces:
        raise _too_many_faces(str(path), count, max_faces, where="its header says")


def _check_stl_header(path: Path, head: bytes, size: int, max_faces: int) -> None:
    # Binary STL: an 80-byte header, a uint32 triangle count, then 50 bytes per triangle.
    if size >= 84:
        count = int.from_bytes(head[80:84], "little")
        expected = 84 + 50 * count
        if size == expected:
            if count > max_faces:
                raise _too_many_faces(str(path), count, max_faces, where="its header says")
            return
    if head.lstrip()[:5].lower() == b"solid":
        return  # ASCII STL: no counts in the header
    if size < 84:
        raise MeshError(
            f"{path}: not an STL file: {size} bytes is shorter than a binary STL's 84-byte "
            "header, and it does not start with 'solid' as ASCII STL does"
        )
    raise MeshError(
        f"{path}: not a valid STL file: as binary STL its header says {count:,} triangles, "
        f"which take 84 + 50 * {count:,} = {expected:,} bytes, but the file has {size:,} bytes; "
        "and it does not start with 'solid' as ASCII STL does"
    )


def _off_face_count(head: bytes) -> int | None:
    """The face count of an OFF header (``OFF`` then ``n_vertices n_faces n_edges``), if any."""
    lines = [line.split("#", 1)[0].split() for line in head.decode("ascii", "replace").splitlines()]
    tokens = [t for line in lines for t in line][:4]
    if not tokens or not tokens[0].upper().endswith("OFF"):
        return None
    try:
        return int(tokens[2])
    except (IndexError, ValueError):
        return None


def ply_face_count(path: Path | str) -> int | None:
    """The face count a PLY file's header states: 0 for a point cloud (vertices, no ``element
    face``), None when the header cannot be read."""
    with Path(path).open("rb") as fh:
        head = fh.read(HEADER_BYTES)
    if not head.startswith(b"ply") or b"end_header" not in head:
        return None
    count = _ply_face_count(head)
    return 0 if count is None else count


def _ply_face_count(head: bytes) -> int | None:
    """The count of a PLY header's ``element face N`` line, if the header is in ``head``."""
    end = head.find(b"end_header")
    if not head.startswith(b"ply") or end < 0:
        return None
    for line in head[:end].decode("ascii", "replace").splitlines():
        words = line.split()
        if len(words) == 3 and words[0] == "element" and words[1] == "face":
            try:
                return int(words[2])
            except ValueError:
                return None
    return None


def _read_stl(path: Path) -> trimesh.Trimesh:
    """Read a binary or ASCII STL, refusing NaN/inf coordinates before trimesh computes with
    them (its face normals would warn on ``inf``)."""
    import trimesh.exchange.stl

    with path.open("rb") as fh:
        loaded = trimesh.exchange.stl.load_stl(fh)
    solids = [loaded] if "vertices" in loaded else list(loaded.get("geometry", {}).values())
    corners = [np.asarray(s["vertices"], dtype=float).reshape(-1, 3) for s in solids]
    vertices = np.vstack(corners) if corners else np.zeros((0, 3))
    if len(vertices) == 0:
        raise MeshError(f"{path}: the STL file holds no triangles")
    _check_finite(vertices, str(path), stl=True)
    # STL stores three corners per triangle, in order, in every solid.
    faces = np.arange(len(vertices), dtype=np.int64).reshape(-1, 3)
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


def _check_finite(vertices: np.ndarray, name: str, *, stl: bool = False) -> None:
    """Refuse NaN or infinite coordinates, naming how many vertices and the first one."""
    finite = np.isfinite(vertices).all(axis=1)
    if finite.all():
        return
    bad = np.flatnonzero(~finite)
    first = int(bad[0])
    coords = ", ".join(f"{x:g}" for x in vertices[first])
    where = f"corner {first % 3} of triangle {first // 3}" if stl else f"vertex {first}"
    raise MeshError(
        f"{name}: non-finite (NaN/inf) vertex coordinates in {len(bad):,} of "
        f"{len(vertices):,} vertices; the first is {where}: ({coords})"
    )


def _scene_to_mesh(scene: trimesh.Scene, name: str) -> trimesh.Trimesh:
    meshes = []
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        geom = scene.geometry[geom_name]
        if isinstance(geom, trimesh.Trimesh) and len(geom.faces):
            part = trimesh.Trimesh(np.array(geom.vertices, float), np.array(geom.faces),
                                   process=False)
            part.apply_transform(transform)
            meshes.append(part)
    if not meshes:
        raise MeshError(f"{name}: the scene holds no triangle mesh with faces")
    vertices, faces, offset = [], [], 0
    for part in meshes:
        vertices.append(part.vertices)
        faces.append(part.faces + offset)
        offset += len(part.vertices)
    return trimesh.Trimesh(np.vstack(vertices), np.vstack(faces), process=False)


def _validate(mesh: trimesh.Trimesh, name: str, max_faces: int) -> None:
    vertices = np.asarray(mesh.vertices)
    faces = np.asarray(mesh.faces)
    if len(faces) == 0:
        if len(vertices):
            raise MeshError(f"{name}: has {len(vertices)} points but no faces; "
                            "a triangle mesh is needed")
        raise MeshError(f"{name}: has no vertices and no faces")
    if len(faces) > max_faces:
        raise _too_many_faces(name, len(faces), max_faces)
    _check_finite(vertices.reshape(-1, 3), name)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise MeshError(f"{name}: faces must be triangles, shape (n, 3); got {faces.shape}")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise MeshError(
            f"{name}: face indices out of range: they span {faces.min()}..{faces.max()}, "
            f"valid is 0..{len(vertices) - 1}"
        )
    extent = float(np.ptp(vertices[np.unique(faces)], axis=0).max())
    if not MIN_EXTENT <= extent <= MAX_EXTENT:
        raise MeshError(
            f"{name}: absurd scale, the longest extent is {extent:.3g}; "
            f"valid is {MIN_EXTENT:g} to {MAX_EXTENT:g} (rescale the mesh)"
        )
    if float(mesh.area) <= (extent * 1e-9) ** 2:
        raise MeshError(f"{name}: the surface has zero area (all faces are degenerate)")


def _repair(mesh: trimesh.Trimesh) -> list[str]:
    repairs: list[str] = []
    n_vertices = len(mesh.vertices)
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    if len(mesh.vertices) != n_vertices:
        repairs.append(f"merged {n_vertices - len(mesh.vertices)} duplicate vertices")
    keep = _nondegenerate(mesh)
    unique = np.zeros(len(mesh.faces), dtype=bool)
    unique[mesh.unique_faces()] = True
    dropped = not (keep & unique).all()
    if not keep.all():
        repairs.append(f"dropped {int((~keep).sum())} degenerate faces")
    if not unique.all():
        repairs.append(f"dropped {int((~unique).sum())} duplicate faces")
    if dropped:
        mesh.metadata["face_index"] = mesh.metadata["face_index"][keep & unique]
        mesh.update_faces(keep & unique)
        mesh.remove_unreferenced_vertices()
    if len(mesh.faces) == 0:
        return repairs
    before = mesh.faces.copy()
    if not mesh.is_winding_consistent:
        fix_winding(mesh)
    if mesh.is_watertight and mesh.volume < 0:
        mesh.invert()
    changed = int((before != mesh.faces).any(axis=1).sum())
    if changed:
        repairs.append(f"flipped the winding of {changed} faces (now consistent and outward)")
    return repairs


def _nondegenerate(mesh: trimesh.Trimesh) -> np.ndarray:
    """(n_faces,) bool: three distinct vertices and a height over DEGENERATE_RTOL of the extent."""
    faces = np.asarray(mesh.faces)
    distinct = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) \
        & (faces[:, 2] != faces[:, 0])
    tri = np.asarray(mesh.vertices)[faces]
    longest = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).max(axis=1)
    extent = float(np.ptp(tri.reshape(-1, 3), axis=0).max())  # of the referenced vertices
    height = 2.0 * np.asarray(mesh.area_faces) / np.maximum(longest, np.finfo(float).tiny)
    return distinct & (height > DEGENERATE_RTOL * extent)
