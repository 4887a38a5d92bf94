"""handlegrasp.winding.fix_winding flips exactly the faces trimesh's repair.fix_winding flips."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp.winding import fix_winding, same_direction

FLIPPED_SHARE = 0.1  # faces turned over at random before the repair


def _scrambled(mesh: trimesh.Trimesh, seed: int) -> trimesh.Trimesh:
    faces = mesh.faces.copy()
    turn = np.random.default_rng(seed).random(len(faces)) < FLIPPED_SHARE
    faces[turn] = faces[turn][:, ::-1]
    return trimesh.Trimesh(mesh.vertices.copy(), faces, process=False)


def _open_torus_and_sphere() -> trimesh.Trimesh:
    """Two bodies, one open (a torus with a strip of faces removed): several components, a
    boundary, and a closed part."""
    torus = trimesh.creation.torus(major_radius=1.0, minor_radius=0.3)
    keep = torus.triangles_center[:, 0] > -0.9
    torus = trimesh.Trimesh(torus.vertices, torus.faces[keep], process=True)
    sphere = trimesh.creation.icosphere(subdivisions=3)
    sphere.apply_translation([4.0, 0.0, 0.0])
    return trimesh.util.concatenate([torus, sphere])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_same_faces_as_trimesh(seed: int) -> None:
    mesh = _scrambled(_open_torus_and_sphere(), seed)
    assert not mesh.is_winding_consistent
    ours, theirs = mesh.copy(), mesh.copy()
    fix_winding(ours)
    trimesh.repair.fix_winding(theirs)
    np.testing.assert_array_equal(ours.faces, theirs.faces)
    assert ours.is_winding_consistent


def test_a_consistent_mesh_is_left_alone() -> None:
    mesh = trimesh.creation.icosphere(subdivisions=2)
    before = mesh.faces.copy()
    fix_winding(mesh)
    np.testing.assert_array_equal(mesh.faces, before)


def test_a_duplicated_face_goes_to_trimesh_and_still_agrees() -> None:
    base = _scrambled(trimesh.creation.icosphere(subdivisions=2), 3)
    faces = np.concatenate([base.faces, base.faces[:1], [[0, 0, 1]]])  # a copy, a degenerate
    mesh = trimesh.Trimesh(base.vertices, faces, process=False)
    ours, theirs = mesh.copy(), mesh.copy()
    fix_winding(ours)
    trimesh.repair.fix_winding(theirs)
    np.testing.assert_array_equal(ours.faces, theirs.faces)


def test_same_direction_of_two_triangles() -> None:
    faces = np.array([[0, 1, 2], [2, 1, 3], [1, 2, 3]])
    pairs = np.array([[0, 1], [0, 2]])
    shared = np.array([[1, 2], [1, 2]])
    # face 1 runs 2 -> 1 (opposite to face 0's 1 -> 2: consistent), face 2 runs 1 -> 2 (same)
    assert same_direction(faces, pairs, shared).tolist() == [False, True]
