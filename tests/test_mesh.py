"""load_mesh: every format round-trips, safe repairs are reported, every bad input is refused."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

from handlegrasp import MeshError, load_mesh
from handlegrasp.mesh import DEGENERATE_RTOL, SUPPORTED_FORMATS

# Coordinates survive a text format round trip to this (OFF/OBJ/PLY write ~8 significant digits).
ROUND_TRIP_ATOL = 1e-6
# A sliver as thin as the thinnest that boolean unions leave (a share of the extent): a real face.
SLIVER_HEIGHT = 1e-7


def _shape() -> trimesh.Trimesh:
    return trimesh.creation.annulus(r_min=0.2, r_max=0.5, height=0.3, sections=24)


@pytest.mark.parametrize("ext", SUPPORTED_FORMATS)
def test_every_format_round_trips(tmp_path: Path, ext: str) -> None:
    original = _shape()
    path = tmp_path / f"shape.{ext}"
    original.export(path)
    mesh = load_mesh(path)
    assert len(mesh.faces) == len(original.faces)
    assert mesh.is_watertight
    assert mesh.volume == pytest.approx(original.volume, rel=1e-5)
    assert np.allclose(np.sort(mesh.vertices, axis=0), np.sort(original.vertices, axis=0),
                       atol=ROUND_TRIP_ATOL)


def test_clean_mesh_keeps_faces_exactly() -> None:
    original = _shape()
    mesh = load_mesh(original)
    assert mesh.metadata["repairs"] == []
    assert np.array_equal(mesh.faces, original.faces)
    assert mesh is not original


def test_stl_duplicate_vertices_are_merged_without_touching_faces(tmp_path: Path) -> None:
    original = _shape()
    path = tmp_path / "shape.stl"
    original.export(path)  # STL stores three vertices per face
    mesh = load_mesh(path)
    assert len(mesh.vertices) == len(original.vertices)
    assert any("merged" in r for r in mesh.metadata["repairs"])
    assert np.allclose(mesh.triangles, original.triangles, atol=ROUND_TRIP_ATOL)


def test_repairs_degenerate_duplicate_and_inverted_faces() -> None:
    box = trimesh.creation.box()
    faces = np.vstack([box.faces[:, ::-1], box.faces[:1, ::-1], [[0, 0, 1]]])
    mesh = load_mesh(trimesh.Trimesh(box.vertices, faces, process=False))
    repairs = " ".join(mesh.metadata["repairs"])
    assert "degenerate" in repairs and "duplicate faces" in repairs and "flipped" in repairs
    assert len(mesh.faces) == 12
    assert np.array_equal(mesh.metadata["face_index"], np.arange(12))
    assert mesh.is_watertight and mesh.volume == pytest.approx(1.0)


def _box_with_sliver(height: float) -> trimesh.Trimesh:
    """A closed unit cube whose top face is a fan around a point ``height`` inside one edge.

    The fan's face on that edge, face 10, is a sliver of that height (collinear for 0); the mesh
    is closed only with it.
    """
    box = trimesh.creation.box()
    top = np.flatnonzero(np.isclose(box.triangles_center[:, 2], 0.5))
    corner = {tuple(np.round(v[:2] * 2).astype(int)): i for i, v in enumerate(box.vertices)
              if v[2] > 0}
    a, b, c, d = corner[(-1, -1)], corner[(1, -1)], corner[(1, 1)], corner[(-1, 1)]
    p = len(box.vertices)
    vertices = np.vstack([box.vertices, [0.0, -0.5 + height, 0.5]])
    fan = [[a, b, p], [b, c, p], [c, d, p], [d, a, p]]  # counter-clockwise seen from +z: outward
    faces = np.vstack([np.delete(box.faces, top, axis=0), fan])
    return trimesh.Trimesh(vertices, faces, process=False)


POSES = [(1e-3, 0), (1.0, 1), (1e3, 2)]  # (scale, seed of the rotation and translation)


@pytest.mark.parametrize(("scale", "seed"), POSES)
def test_slivers_are_kept_and_collinear_faces_dropped_at_any_scale(scale: float,
                                                                   seed: int) -> None:
    rotation = trimesh.transformations.random_rotation_matrix(
        np.random.default_rng(seed).random(3))[:3, :3]
    translation = np.random.default_rng(seed).uniform(-100.0, 100.0, 3) * scale

    def posed(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
        return trimesh.Trimesh(scale * mesh.vertices @ rotation.T + translation, mesh.faces,
                               process=False)

    sliver = load_mesh(posed(_box_with_sliver(SLIVER_HEIGHT)))
    assert sliver.metadata["repairs"] == [] and len(sliver.faces) == 14 and sliver.is_watertight
    collinear = load_mesh(posed(_box_with_sliver(0.0)))
    assert collinear.metadata["repairs"] == ["dropped 1 degenerate faces"]
    assert np.array_equal(collinear.metadata["face_index"], np.delete(np.arange(14), 10))
    assert SLIVER_HEIGHT > 100 * DEGENERATE_RTOL  # the sliver is well clear of the cut-off


def test_scene_becomes_one_mesh_with_transforms(tmp_path: Path) -> None:
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(),
                       transform=trimesh.transformations.translation_matrix((5, 0, 0)))
    scene.add_geometry(trimesh.creation.icosphere(1))
    path = tmp_path / "scene.glb"
    scene.export(path)
    mesh = load_mesh(path)
    assert len(mesh.faces) == 12 + 80
    assert mesh.bounds[1][0] == pytest.approx(5.5)


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


BAD_INPUTS = {
    "missing": (lambda d: d / "nope.off", "no such file"),
    "directory": (lambda d: d, "is a directory"),
    "unknown format": (lambda d: _write(d, "x.xyz", "1 2 3\n"), "valid formats are"),
    "empty file": (lambda d: _write(d, "x.off", ""), "empty"),
    "unreadable": (lambda d: _write(d, "x.ply", "garbage\x00garbage"), "cannot read"),
    "points only": (lambda d: _write(d, "x.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"), "no faces"),
    "nan": (lambda d: _write(d, "x.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"), "NaN"),
    "index out of range (obj)": (
        lambda d: _write(d, "x.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), "out of range"),
    "index out of range": (
        lambda d: _write(d, "x.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"), "out of range"),
    "zero area": (
        lambda d: _write(d, "x.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n"), "zero area"),
    "absurd scale": (
        lambda d: _write(d, "x.off", "OFF\n3 1 0\n0 0 0\n1e9 0 0\n0 1e9 0\n3 0 1 2\n"),
        "absurd scale"),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_raises_mesh_error_with_reason(tmp_path: Path, case: str) -> None:
    make, reason = BAD_INPUTS[case]
    with pytest.raises(MeshError, match=reason):
        load_mesh(make(tmp_path))


def test_too_many_faces_says_how_to_raise_the_limit() -> None:
    with pytest.raises(MeshError, match="max_faces"):
        load_mesh(trimesh.creation.icosphere(3), max_faces=100)
    assert len(load_mesh(trimesh.creation.icosphere(3), max_faces=2000).faces) == 1280


def test_in_memory_mesh_with_bad_indices_is_refused() -> None:
    bad = trimesh.Trimesh(np.eye(3), [[0, 1, 5]], process=False, validate=False)
    with pytest.raises(MeshError, match="valid is 0..2"):
        load_mesh(bad)


def test_wrong_type_is_refused() -> None:
    with pytest.raises(MeshError, match="file path or a trimesh"):
        load_mesh(42)  # type: ignore[arg-type]


def test_mesh_error_is_a_value_error_of_the_family() -> None:
    from handlegrasp import HandleGraspError

    assert issubclass(MeshError, HandleGraspError) and issubclass(MeshError, ValueError)


def _box_with_inf(tmp_path: Path, name: str, file_type: str) -> Path:
    box = trimesh.creation.box()
    path = tmp_path / name
    path.write_bytes(trimesh.exchange.stl.export_stl(box) if file_type == "stl"
                     else trimesh.exchange.stl.export_stl_ascii(box).encode())
    if file_type == "stl":  # first vertex of the first triangle: bytes 84 + 12 .. 84 + 16
        raw = bytearray(path.read_bytes())
        raw[96:100] = np.float32(np.inf).tobytes()
        path.write_bytes(bytes(raw))
    else:
        text = path.read_text()
        first = text.index("vertex") + len("vertex ")
        path.write_text(text[:first] + "inf" + text[text.index(" ", first):])
    return path


@pytest.mark.parametrize("file_type", ["stl", "stl_ascii"])
def test_stl_with_inf_is_refused_without_a_numpy_warning(tmp_path: Path, file_type: str) -> None:
    path = _box_with_inf(tmp_path, "inf.stl", file_type)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning from trimesh's normals would raise
        with pytest.raises(MeshError, match=r"non-finite \(NaN/inf\) vertex coordinates in 1 of "
                                            r"36 vertices; the first is corner 0 of triangle 0"):
            load_mesh(path)


def test_obj_with_nan_text_says_which_vertex(tmp_path: Path) -> None:
    path = _write(tmp_path, "x.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
    with pytest.raises(MeshError, match=r"non-finite \(NaN/inf\) vertex coordinates in 1 of 3 "
                                        r"vertices; the first is vertex 2: \(nan, 1, 0\)"):
        load_mesh(path)


def test_file_larger_than_max_bytes_is_refused_before_reading(tmp_path: Path) -> None:
    path = tmp_path / "shape.off"
    _shape().export(path)
    size = path.stat().st_size
    with pytest.raises(MeshError, match=f"{size:,} bytes, more than the limit of 100 bytes.*"
                                        "max_bytes=N.*--max-file-size"):
        load_mesh(path, max_bytes=100)
    assert len(load_mesh(path, max_bytes=size).faces) == len(_shape().faces)


def test_binary_stl_whose_count_disagrees_with_its_size_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "box.stl"
    raw = bytearray(trimesh.exchange.stl.export_stl(trimesh.creation.box()))
    assert len(raw) == 84 + 50 * 12
    raw[80:84] = (13).to_bytes(4, "little")
    path.write_bytes(bytes(raw))
    with pytest.raises(MeshError, match="header says 13 triangles, which take 84 \\+ 50 \\* 13 = "
                                        "734 bytes, but the file has 684 bytes"):
        load_mesh(path)


def test_zero_filled_file_is_refused_from_its_header(tmp_path: Path) -> None:
    path = tmp_path / "zeros.stl"
    with path.open("wb") as fh:
        fh.truncate(10_000_000)  # sparse: nothing is written
    with pytest.raises(MeshError, match="header says 0 triangles.*10,000,000 bytes"):
        load_mesh(path)


@pytest.mark.parametrize("ext", ["stl", "off", "ply"])
def test_header_face_count_is_checked_against_max_faces(tmp_path: Path, ext: str) -> None:
    path = tmp_path / f"shape.{ext}"
    _shape().export(path)
    n = len(_shape().faces)
    with pytest.raises(MeshError, match=f"header says {n} faces, more than the limit of 10; "
                                        ".*max_faces=N.*--max-faces"):
        load_mesh(path, max_faces=10)
    assert len(load_mesh(path, max_faces=n).faces) == n
