"""Where on a handle the fingers go: its slim stretch (not where a tool widens into its head),
its pieces together (a handle the segmentation cut apart), and the stretch standing free of a
body (not its roots in the wall)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp.frame import normalised
from handlegrasp.handle.pieces import free_faces, handle_pieces
from handlegrasp.handle.standout import STANDOUT_MARGIN, part_shapes
from handlegrasp.region import MIN_INTERIOR_SHARE, WIDENING, slim_stretch
from handlegrasp.synth import make_object

EDGE = 0.004  # m: the subdivided boxes' longest edge, so every slab holds vertices
MARGIN = 0.012  # m: the fingertip radius a 20 cm tool gets (fingertip.py: 8%, clipped 12 mm)


def _tool() -> tuple[trimesh.Trimesh, np.ndarray, np.ndarray]:
    """A flat 120 x 20 x 4 mm handle along +x and a 40 x 60 x 12 mm head past its end (x from
    0.12 to 0.16), welded into one mesh: (mesh, handle faces, head faces)."""
    handle = trimesh.creation.box(extents=(0.12, 0.02, 0.004))
    handle.apply_translation([0.06, 0.0, 0.0])
    head = trimesh.creation.box(extents=(0.04, 0.06, 0.012))
    head.apply_translation([0.14, 0.0, 0.0])
    parts = []
    for box in (handle, head):
        v, f = trimesh.remesh.subdivide_to_size(box.vertices, box.faces, EDGE)
        parts.append(trimesh.Trimesh(v, f, process=False))
    mesh = trimesh.util.concatenate(parts)
    n = len(parts[0].faces)
    return mesh, np.arange(n), np.arange(n, len(mesh.faces))


def test_a_part_running_into_the_head_keeps_its_slim_stretch() -> None:
    mesh, handle, head = _tool()
    # a segment that spans the handle and the head's near half (a wrench's handle segment)
    near = head[mesh.triangles_center[head, 0] < 0.14]
    part = np.concatenate([handle, near])
    kept = slim_stretch(mesh, part, MARGIN)
    assert kept is not None and set(kept) <= set(handle)
    # no point of a kept face within a fingertip radius of where the head starts (x = 0.12)
    far = mesh.vertices[mesh.faces[kept]][:, :, 0].max()
    assert far <= 0.12 - MARGIN + 1e-9
    # and the handle away from the head is all kept: only faces within reach of it are dropped
    reach = MARGIN + 0.16 / 32 * 2  # the margin, plus a slab either side of the flare's start
    away = handle[mesh.vertices[mesh.faces[handle]][:, :, 0].max(axis=1) < 0.12 - reach]
    assert set(away) <= set(kept)


def test_a_uniform_or_tapering_bar_and_a_mug_loop_are_kept_whole() -> None:
    mesh, handle, _ = _tool()
    assert slim_stretch(mesh.submesh([handle], append=True), np.arange(len(handle)),
                        MARGIN) is None  # the bar alone: it never widens
    taper = mesh.submesh([handle], append=True)
    taper.vertices[:, 1] *= 1.0 + (WIDENING - 1.0) * 0.9 * taper.vertices[:, 0] / 0.12
    assert slim_stretch(taper, np.arange(len(taper.faces)), MARGIN) is None
    # a mug's handle: every slab across it holds the body too, so none is wide for the part
    obj = make_object("mug", 0)
    assert slim_stretch(obj.mesh, obj.part_faces(obj.handle), 0.004) is None


def test_no_slim_stretch_when_the_head_is_most_of_the_part() -> None:
    mesh, handle, head = _tool()
    short = handle[mesh.triangles_center[handle, 0] > 0.1]  # 2 cm of handle, then the head
    part = np.concatenate([short, head])
    area = mesh.area_faces
    assert area[short].sum() < MIN_INTERIOR_SHARE * area[part].sum()
    assert slim_stretch(mesh, part, MARGIN) is None


def _mug_in_pieces() -> tuple[trimesh.Trimesh, list[np.ndarray], np.ndarray]:
    """The synthetic mug, normalised, its handle cut into an inner and an outer strip (the
    strip facing the body and the one facing away): (unit mesh, parts [body, inner, outer],
    the body's axis distance of every face centre)."""
    obj = make_object("mug", 0)
    unit = normalised(obj.mesh)[2]
    body, handle = obj.part_faces(1 - obj.handle), obj.part_faces(obj.handle)
    centres = unit.triangles_center
    # the body's axis: its longest-lived principal direction is not needed, only the handle's
    # side: the strip nearer the body's centre is the inner one
    middle = np.average(centres[body], axis=0, weights=unit.area_faces[body])
    handle_mid = np.average(centres[handle], axis=0, weights=unit.area_faces[handle])
    out = (handle_mid - middle) / np.linalg.norm(handle_mid - middle)
    reach = (centres[handle] - middle) @ out
    cut = np.median(reach)
    return unit, [body, handle[reach < cut], handle[reach >= cut]], (centres - middle) @ out


def _outside_rest(unit: trimesh.Trimesh, parts: list[np.ndarray], k: int) -> float:
    """The share of part k's area beyond the margin outside the hull of all the other parts."""
    from scipy.spatial import ConvexHull

    rest = np.concatenate([f for j, f in enumerate(parts) if j != k])
    eq = ConvexHull(unit.vertices[np.unique(unit.faces[rest])]).equations
    centres, area = unit.triangles_center[parts[k]], unit.area_faces[parts[k]]
    beyond = (centres @ eq[:, :3].T + eq[:, 3]).max(axis=1) > STANDOUT_MARGIN
    return float(area[beyond].sum() / area.sum())


def test_a_handle_cut_into_strips_stands_out_of_the_body_as_a_whole() -> None:
    unit, parts, _ = _mug_in_pieces()
    # the inner strip lies inside the hull of the body and the outer strip: measured against
    # the rest of the object alone it would not stand out
    assert _outside_rest(unit, parts, 1) < 0.5
    shapes = part_shapes(unit, parts)
    assert shapes.has_body
    assert shapes.stands_out().tolist() == [False, True, True]
    assert handle_pieces(unit, parts, 1, shapes.stands_out()) == [1, 2]
    assert handle_pieces(unit, parts, 2, shapes.stands_out()) == [2, 1]


def test_pieces_must_touch_and_the_handle_must_be_one() -> None:
    unit, parts, _ = _mug_in_pieces()
    # the outer strip cut again, at the far end, into a piece that no longer touches the inner
    # strip... the chain still reaches it through the outer strip
    far = parts[2][unit.triangles_center[parts[2], 2] > np.quantile(
        unit.triangles_center[parts[2], 2], 0.8)]
    rest = np.setdiff1d(parts[2], far)
    pieces = [parts[0], parts[1], rest, far]
    every = np.array([False, True, True, True])
    group = handle_pieces(unit, pieces, 1, every)
    assert group[0] == 1 and set(group) == {1, 2, 3}
    # without the middle piece the far one is not reached from the inner strip unless it
    # touches it
    shared = np.intersect1d(np.unique(unit.faces[parts[1]]), np.unique(unit.faces[far]))
    expected = [1, 3] if len(shared) else [1]
    assert handle_pieces(unit, pieces, 1, np.array([False, True, False, True])) == expected
    assert handle_pieces(unit, pieces, 0, every) == [0]  # a handle that is no piece: alone
    with pytest.raises(ValueError, match="pieces must be"):
        handle_pieces(unit, pieces, 1, np.ones(3, dtype=bool))


def test_the_free_stretch_leaves_out_the_roots_in_the_wall() -> None:
    unit, parts, distance = _mug_in_pieces()
    stands = np.array([False, True, True])
    free = free_faces(unit, parts, [1, 2], stands)
    handle = np.concatenate(parts[1:])
    assert set(free) < set(handle)
    area = unit.area_faces
    assert area[free].sum() >= 0.5 * area[handle].sum()
    # a point beyond the margin outside the body's hull is farther than that from the body
    from scipy.spatial import cKDTree

    gap = cKDTree(unit.vertices[np.unique(unit.faces[parts[0]])]).query(
        unit.triangles_center[free])[0]
    assert gap.min() > STANDOUT_MARGIN
    # and every handle face beyond the body's reach towards the handle is free
    reach = distance[parts[0]].max()
    clear = handle[distance[handle] > reach + STANDOUT_MARGIN]
    assert len(clear) > 0
    assert set(clear) <= set(free)
    assert len(free_faces(unit, parts, [1, 2], np.ones(3, dtype=bool))) == 0  # no body

