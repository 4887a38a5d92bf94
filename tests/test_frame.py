"""ObjectFrame: exact moments, right-handed, invariant to where and how big the object is."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from handlegrasp import ObjectFrame

# Local coordinates of a moved copy match the original's (scaled) to this, relative to size.
INVARIANCE_RTOL = 1e-6
# A subdivided copy has the same moments exactly; only float rounding differs.
TESSELLATION_ATOL = 1e-9


def _asymmetric() -> trimesh.Trimesh:
    """A closed, chiral-free but fully asymmetric shape: a box with one corner pulled out."""
    box = trimesh.creation.box((1.0, 2.0, 3.0))
    box.vertices[0] += (0.3, -0.2, 0.4)
    return box


def _moved(mesh: trimesh.Trimesh, seed: int, scale: float) -> trimesh.Trimesh:
    rng = np.random.default_rng(seed)
    R = Rotation.random(random_state=seed).as_matrix()
    out = mesh.copy()
    out.vertices = scale * mesh.vertices @ R.T + rng.normal(size=3) * 10
    return out


def test_frame_is_a_proper_rotation_with_descending_variances() -> None:
    frame = ObjectFrame.from_mesh(_asymmetric())
    assert np.allclose(frame.rotation.T @ frame.rotation, np.eye(3))
    assert np.linalg.det(frame.rotation) == pytest.approx(1.0)
    assert np.all(np.diff(frame.eigenvalues) <= 0)
    assert frame.method == "volume" and frame.ties == ()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.01, 100.0))
def test_local_coordinates_invariant_to_rotation_translation_scale(seed: int, scale: float) -> None:
    mesh = _asymmetric()
    moved = _moved(mesh, seed, scale)
    a = ObjectFrame.from_mesh(mesh).to_local(mesh.vertices) * scale
    b = ObjectFrame.from_mesh(moved).to_local(moved.vertices)
    assert np.allclose(a, b, atol=INVARIANCE_RTOL * scale * 4)


def test_surface_moments_for_open_meshes_are_invariant_too() -> None:
    mesh = _asymmetric()
    mesh.update_faces(np.arange(len(mesh.faces)) != 3)  # punch a hole: not watertight
    moved = _moved(mesh, 7, 3.0)
    fa, fb = ObjectFrame.from_mesh(mesh), ObjectFrame.from_mesh(moved)
    assert fa.method == fb.method == "surface"
    assert np.allclose(fa.to_local(mesh.vertices) * 3.0, fb.to_local(moved.vertices), atol=1e-6)


def test_moments_do_not_depend_on_tessellation() -> None:
    mesh = _asymmetric()
    fine = mesh.subdivide().subdivide()
    a, b = ObjectFrame.from_mesh(mesh), ObjectFrame.from_mesh(fine)
    assert np.allclose(a.origin, b.origin, atol=TESSELLATION_ATOL)
    assert np.allclose(a.rotation, b.rotation, atol=1e-7)


def test_volume_moments_match_trimesh_mass_properties() -> None:
    mesh = _asymmetric()
    frame = ObjectFrame.from_mesh(mesh)
    assert np.allclose(frame.origin, mesh.center_mass, atol=1e-12)
    inertia = mesh.moment_inertia / mesh.volume  # about the centre of mass, unit density
    covariance = np.trace(inertia) / 2 * np.eye(3) - inertia
    assert np.allclose(np.sort(np.linalg.eigvalsh(covariance))[::-1], frame.eigenvalues, atol=1e-12)


def test_third_moment_fixes_axis_signs() -> None:
    cone = trimesh.creation.cone(radius=0.3, height=1.0, sections=32)
    frame = ObjectFrame.from_mesh(cone)
    local = frame.to_local(cone.vertices)
    # the cone mirrored along its axis is the same shape: the third moment must pick the same
    # sign for its long axis, so both get the same coordinates along it
    flipped = cone.copy()
    flipped.vertices = cone.vertices * [1, 1, -1]
    flipped.invert()
    local_flipped = ObjectFrame.from_mesh(flipped).to_local(flipped.vertices)
    assert np.allclose(np.sort(local[:, 0]), np.sort(local_flipped[:, 0]), atol=1e-9)


@pytest.mark.parametrize(
    "mesh",
    [trimesh.creation.icosphere(3), trimesh.creation.cylinder(0.2, 1.0, sections=64),
     trimesh.creation.box((1.0, 1.0, 1.0))],
    ids=["sphere", "cylinder", "cube"],
)
def test_ties_give_a_valid_frame_and_invariant_radial_coordinates(mesh: trimesh.Trimesh) -> None:
    frame = ObjectFrame.from_mesh(mesh)
    assert frame.ties, "a symmetric shape must report its tied axes"
    assert np.allclose(frame.rotation.T @ frame.rotation, np.eye(3), atol=1e-9)
    assert np.linalg.det(frame.rotation) == pytest.approx(1.0)
    moved = _moved(mesh, 3, 2.0)
    other = ObjectFrame.from_mesh(moved)
    a, b = frame.to_local(mesh.vertices) * 2.0, other.to_local(moved.vertices)
    # within a tied subspace only norms are defined; outside it coordinates must agree
    for group in frame.ties:
        g = list(group)
        assert np.allclose(np.linalg.norm(a[:, g], axis=1), np.linalg.norm(b[:, g], axis=1),
                           atol=1e-6)
    free = [i for i in range(3) if not any(i in g for g in frame.ties)]
    assert np.allclose(np.abs(a[:, free]), np.abs(b[:, free]), atol=1e-6)


def test_points_round_trip_and_shapes_are_checked() -> None:
    frame = ObjectFrame.from_mesh(_asymmetric())
    pts = np.random.default_rng(0).normal(size=(10, 3))
    assert np.allclose(frame.to_world(frame.to_local(pts)), pts)
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        frame.to_local(np.zeros(3))


def test_from_points_matches_weighted_moments() -> None:
    pts = np.random.default_rng(1).normal(size=(500, 3)) * [3.0, 2.0, 1.0]
    frame = ObjectFrame.from_points(pts)
    assert np.allclose(frame.origin, pts.mean(axis=0))
    expected = np.sort(np.linalg.eigvalsh(np.cov(pts.T, bias=True)))[::-1]
    assert np.allclose(frame.eigenvalues, expected)
