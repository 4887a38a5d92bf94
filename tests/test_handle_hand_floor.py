"""Parts as big as a grip count on objects much bigger than the hand (issue 10: everyday kinds).

A suitcase's handle is under 1% of its surface, so the scale-free area shares (the segmenter's
``min_area``, ``MIN_CHOICE_AREA``, 2% each) merge it into the case. The shares follow the
fingertip instead (``handlegrasp.fingertip.hand_area_scale``): on hand-sized objects nothing
changes, on a 60 cm case they are 1/16 as big.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp import find_handle, plan_grasp
from handlegrasp.errors import InputError
from handlegrasp.fingertip import RADIUS_FRACTION, hand_area_scale
from handlegrasp.parts import take_apart

# hand_area_scale is arithmetic on a few floats: equal to float rounding
SCALE_RTOL = 1e-12
# a face is on the handle when its centre lies this close to the handle's own surface
# (the union keeps the handle's faces where they are; its junction faces are a few mm off)
ON_HANDLE = 1e-4  # m


@pytest.mark.parametrize("extent, radius, expected", [
    (0.1, 0.008, 1.0),                  # a mug: the rule's radius, shares unchanged
    (0.02, 0.004, 1.0),                 # a radius clipped up never raises the shares
    (0.6, 0.012, (0.012 / 0.048) ** 2),  # a 60 cm case with 12 mm fingertips: 1/16
])
def test_hand_area_scale(extent: float, radius: float, expected: float) -> None:
    assert RADIUS_FRACTION == 0.08
    assert hand_area_scale(extent, radius) == pytest.approx(expected, rel=SCALE_RTOL)


@pytest.mark.parametrize("extent, radius", [(0.0, 0.01), (0.5, -1.0), (float("nan"), 0.01)])
def test_hand_area_scale_rejects_bad_lengths(extent: float, radius: float) -> None:
    with pytest.raises(InputError, match="must be a finite number > 0"):
        hand_area_scale(extent, radius)


def _suitcase() -> tuple[trimesh.Trimesh, np.ndarray]:
    """A 45 x 15 x 60 cm case with an arched handle (a half torus, 6 cm radius, 12 mm thick) on
    top, welded into one watertight surface, and which faces are the handle's (m,) bool."""
    case = trimesh.creation.box([0.45, 0.15, 0.6])
    case.apply_translation([0.0, 0.0, 0.3])
    ring = trimesh.creation.torus(0.06, 0.012, major_sections=40, minor_sections=12)
    half = trimesh.creation.box([0.24, 0.12, 0.24])
    half.apply_translation([0.0, 0.06, 0.0])
    handle = trimesh.boolean.intersection([ring, half], engine="manifold")
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    handle.apply_translation([0.0, 0.0, 0.59])
    mesh = trimesh.boolean.union([case, handle], engine="manifold")
    _, distance, _ = trimesh.proximity.closest_point_naive(handle, mesh.triangles_center)
    top = mesh.triangles_center[:, 2] > 0.6 + ON_HANDLE
    return mesh, top | (distance < ON_HANDLE) & (mesh.triangles_center[:, 2] > 0.6 - ON_HANDLE)


@pytest.fixture(scope="module")
def suitcase() -> tuple[trimesh.Trimesh, np.ndarray]:
    pytest.importorskip("manifold3d")
    return _suitcase()


def _share(mesh: trimesh.Trimesh, faces: np.ndarray, labels: np.ndarray) -> float:
    """The share of the area of ``faces`` (k,) that is the handle's."""
    area = mesh.area_faces[faces]
    return float(area[labels[faces]].sum() / area.sum())


def _no_handle_part(mesh: trimesh.Trimesh, part_faces: list[np.ndarray],
                    labels: np.ndarray) -> bool:
    return all(_share(mesh, f, labels) < 0.5 for f in part_faces)


def test_a_suitcase_handle_under_the_scale_free_share_is_lost(suitcase) -> None:
    mesh, labels = suitcase
    assert labels.sum() > 0 and mesh.area_faces[labels].sum() / mesh.area < 0.02
    parts = take_apart(mesh, 0)  # the scale-free shares: the handle joins the case
    assert _no_handle_part(mesh, parts.part_faces, labels)


def test_a_suitcase_is_grasped_by_its_handle(suitcase) -> None:
    mesh, labels = suitcase
    found = find_handle(mesh, 0)
    assert _share(mesh, found.part_faces[found.handle], labels) > 0.95
    plan = plan_grasp(mesh, seed=0)
    _, _, faces = trimesh.proximity.closest_point_naive(mesh, plan.contacts)
    assert labels[faces].all()


def test_the_floor_follows_the_mesh_units(suitcase) -> None:
    mesh, labels = suitcase
    mm = mesh.copy()
    mm.apply_scale(1000.0)
    # in millimetres the rule's metres do not apply: the scale-free shares, the handle lost
    assert _no_handle_part(mm, find_handle(mm, 0).part_faces, labels)
    # a fingertip given in the mesh's units finds it again
    found = find_handle(mm, 0, fingertip_radius=12.0)
    assert _share(mm, found.part_faces[found.handle], labels) > 0.95


def test_a_min_area_the_caller_sets_is_kept(suitcase) -> None:
    mesh, labels = suitcase
    found = find_handle(mesh, 0, segment={"min_area": 0.02})
    assert _no_handle_part(mesh, found.part_faces, labels)


def test_a_bad_fingertip_radius_is_named() -> None:
    with pytest.raises(InputError, match="'rule' or None"):
        take_apart(trimesh.creation.box([0.1, 0.1, 0.1]), 0, fingertip_radius="big")
