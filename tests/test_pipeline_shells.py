"""Closed shells pushed into each other are fused into one surface before segmentation; anything
else (one shell, separate shells, an open or inward-facing piece) is planned on as loaded."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp import load_mesh, plan_grasp
from handlegrasp.geometry import closest_point
from handlegrasp.shells import fuse_shells

# A fused face lies on the input face it maps to: its centroid is on that face up to the
# union's float32 rounding (~6e-8 of the diagonal), far under this share of the diagonal.
ON_FACE_RTOL = 1e-5
# The mug's handle ring of 0.03 m radius is pushed 0.012 m into the body of radius 0.04 m.
BODY_RADIUS, HANDLE_RADIUS, TUBE, SINK = 0.04, 0.03, 0.007, 0.012


def _mug_assembly() -> tuple[trimesh.Trimesh, int]:
    """A closed cylinder body and a closed torus handle whose inner side sinks into it,
    concatenated, not unioned; and the body's face count (the handle's faces follow)."""
    body = trimesh.creation.cylinder(BODY_RADIUS, 0.1, sections=32)
    handle = trimesh.creation.torus(HANDLE_RADIUS, TUBE, major_sections=32, minor_sections=12)
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    handle.apply_translation([BODY_RADIUS + HANDLE_RADIUS - SINK, 0.0, 0.0])
    return trimesh.util.concatenate([body, handle]), len(body.faces)


@pytest.fixture(scope="module")
def assembly() -> tuple[trimesh.Trimesh, int]:
    return _mug_assembly()


def test_an_assembly_is_fused_into_one_closed_surface(assembly) -> None:
    mesh, _ = assembly
    loaded = load_mesh(mesh)
    fused, fusion = fuse_shells(loaded)
    assert fusion is not None and fusion.shells == 2 and fusion.pieces == 1
    assert fused.is_watertight and len(fused.split(only_watertight=False)) == 1
    assert fused.volume < loaded.volume  # the handle's sunk part counted once, not twice
    # every fused face maps to an input face it lies on
    index = fused.metadata["face_index"]
    assert index.shape == (len(fused.faces),) and index.min() >= 0
    on = closest_point(trimesh.Trimesh(loaded.vertices, loaded.faces[index], process=False),
                       fused.triangles_center)[1]
    own = np.array([closest_point(trimesh.Trimesh(loaded.vertices, loaded.faces[[f]],
                                                  process=False), c[None])[1][0]
                    for f, c in zip(index, fused.triangles_center, strict=True)])
    size = float(np.linalg.norm(loaded.extents))
    assert on.max() <= ON_FACE_RTOL * size and own.max() <= ON_FACE_RTOL * size
    # faces away from the seam are the input's own triangles, at the input's coordinates
    kept = np.isin(fused.faces, np.flatnonzero(
        (np.abs(fused.vertices[:, None, :] - loaded.vertices[None]) == 0).all(axis=2).any(1)))
    assert kept.all(axis=1).sum() > 0.5 * len(fused.faces)


def test_shells_that_share_an_edge_are_still_two_and_fused() -> None:
    # a cube and a copy turned 30 degrees about one of its vertical edges: loading merges that
    # edge's two vertices, so four faces meet on it, and it joins no two pieces
    cube = trimesh.creation.box((0.1, 0.1, 0.1))
    cube.apply_translation([0.05, 0.05, 0.05])
    turned = cube.copy()
    turned.apply_transform(trimesh.transformations.rotation_matrix(np.radians(30), [0, 0, 1]))
    loaded = load_mesh(trimesh.util.concatenate([cube, turned]))
    assert not loaded.is_watertight  # the shared edge has four faces
    fused, fusion = fuse_shells(loaded)
    assert fusion is not None and fusion.shells == 2 and fusion.pieces == 1
    assert fused.is_watertight and cube.volume < fused.volume < 2 * cube.volume


def test_a_shell_wholly_inside_another_is_dropped_and_said() -> None:
    # an outward-wound shell inside another (a liner, a mis-wound cavity): the union keeps none
    # of it, and the fusion says so
    outer = trimesh.creation.box((0.1, 0.1, 0.1))
    inner = trimesh.creation.box((0.05, 0.05, 0.05))
    fused, fusion = fuse_shells(load_mesh(trimesh.util.concatenate([outer, inner])))
    assert fusion is not None and fusion.hidden == 1 and "wholly inside" in fusion.note
    assert len(fused.faces) == len(outer.faces)
    assert np.all(fused.metadata["face_index"] < len(outer.faces))


def test_views_are_not_fused(assembly) -> None:
    from handlegrasp.parts import take_apart

    mesh, _ = assembly
    assert take_apart(mesh, 0).shells is not None
    assert take_apart(mesh, 0, partial=True).shells is None


def test_separate_open_or_single_meshes_are_left_as_they_are(assembly) -> None:
    box = trimesh.creation.box((0.1, 0.1, 0.1))
    apart = box.copy()
    apart.apply_translation([0.3, 0.0, 0.0])
    open_box = trimesh.Trimesh(box.vertices, box.faces[2:], process=False)
    inward = box.copy()
    inward.invert()
    inward.apply_scale(0.5)
    cases = {"one shell": box, "two apart": trimesh.util.concatenate([box, apart]),
             "an open piece": trimesh.util.concatenate([open_box, assembly[0]]),
             "an inward-facing shell inside": trimesh.util.concatenate([box, inward])}
    for name, mesh in cases.items():
        loaded = load_mesh(mesh, repair=False)
        out, fusion = fuse_shells(loaded)
        assert fusion is None and out is loaded, name


def test_plan_on_an_assembly_grasps_the_handle_and_says_so(assembly) -> None:
    mesh, body_faces = assembly
    plan = plan_grasp(mesh, seed=0)
    assert any("2 closed shells" in note for note in plan.notes)
    for part in plan.parts:  # input faces, each once
        assert np.array_equal(part.faces, np.unique(part.faces))
        assert part.faces.min() >= 0 and part.faces.max() < len(mesh.faces)
    handle = plan.parts[plan.grasp_part].faces
    assert plan.handle_found and np.mean(handle >= body_faces) > 0.9
    on_handle = closest_point(mesh, plan.contacts)[2] >= body_faces
    assert on_handle.all()


def test_an_assembly_plans_as_its_union_does(assembly) -> None:
    # the same object given already fused by the caller: the same mesh, so the same plan
    mesh, _ = assembly
    fused, _ = fuse_shells(load_mesh(mesh))
    a, b = plan_grasp(mesh, seed=0), plan_grasp(fused, seed=0)
    size = float(np.linalg.norm(fused.extents))
    np.testing.assert_allclose(a.contacts, b.contacts, atol=ON_FACE_RTOL * size)
    assert a.handle == b.handle and a.strategy == b.strategy
