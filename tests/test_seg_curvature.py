"""Curvature and concaveness at a fixed surface scale, the sparse graph, watershed and merging."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp.errors import InputError
from handlegrasp.segmentation import (
    HeatSmoother,
    MeshGraph,
    angle_deficit,
    boundary_height,
    curvature,
    k_ring,
    merge_regions,
    watershed,
)
from handlegrasp.segmentation.adjacency import face_adjacency

# Gauss-Bonnet: the angle deficits of a closed genus-0 mesh sum to 4 pi (up to float rounding).
GAUSS_BONNET_ATOL = 1e-9
# A sphere of radius R: K = 1/R^2 and H = 1/R. The heat kernel of radius 0.1 diag shrinks the
# sphere a little (mean-curvature flow), so H reads a few percent high; K is exact on average.
SPHERE_RTOL = 0.05
# A long cylinder's side is flat in one direction: |K| R^2 stays well below 1 away from its caps.
CYLINDER_K_MAX = 0.05
# Boundary height of a flat-and-convex surface: zero up to float rounding of K ~ 0.
FLAT_HEIGHT = 1e-9
# The principal-axes diagonal does not change when the object turns (float rounding only).
ROTATION_RTOL = 1e-9


def test_angle_deficit_sums_to_four_pi_on_a_closed_surface() -> None:
    graph = MeshGraph.from_mesh(trimesh.creation.capsule(height=1.0, radius=0.3, count=[16, 16]))
    assert angle_deficit(graph).sum() == pytest.approx(4 * np.pi, abs=GAUSS_BONNET_ATOL)


@pytest.mark.parametrize("subdivisions", [3, 4])
def test_sphere_curvature_is_one_over_r_at_any_resolution(subdivisions: int) -> None:
    r = 2.0
    graph = MeshGraph.from_mesh(trimesh.creation.icosphere(subdivisions, radius=r))
    c = curvature(graph, HeatSmoother(graph, 0.1 * graph.diagonal))
    assert np.median(c.gaussian) == pytest.approx(1 / r**2, rel=SPHERE_RTOL)
    assert np.median(c.mean) == pytest.approx(1 / r, rel=SPHERE_RTOL)
    assert (boundary_height(c) == 0).all()  # convex everywhere: no boundary vertex
    assert (c.concaveness < 0).all()


def _tube(r: float, height: float, around: int, along: int) -> trimesh.Trimesh:
    """An open tube of well-shaped triangles (a grid in angle and height)."""
    t = np.linspace(0, 2 * np.pi, around, endpoint=False)
    z = np.linspace(-height / 2, height / 2, along)
    tt, zz = np.meshgrid(t, z)
    v = np.column_stack([r * np.cos(tt.ravel()), r * np.sin(tt.ravel()), zz.ravel()])
    i, j = np.meshgrid(np.arange(along - 1), np.arange(around), indexing="ij")
    a, b = i * around + j, i * around + (j + 1) % around
    c, d = a + around, b + around
    f = np.concatenate(
        [np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)]
    )
    return trimesh.Trimesh(v, f, process=False)


def test_open_tube_side_is_flat_in_gauss_and_convex_in_mean() -> None:
    r = 0.2
    graph = MeshGraph.from_mesh(_tube(r, 3.0, 48, 120))
    c = curvature(graph, HeatSmoother(graph, 0.02 * graph.diagonal))
    middle = np.abs(graph.vertices[:, 2]) < 1.0
    assert np.abs(c.gaussian[middle]).max() * r**2 < CYLINDER_K_MAX
    assert np.median(c.mean[middle]) == pytest.approx(1 / (2 * r), rel=SPHERE_RTOL)
    assert boundary_height(c)[middle].max() < FLAT_HEIGHT


def test_a_dent_is_concave_and_a_boundary() -> None:
    # A torus's inner rim is saddle-shaped (K < 0): it must read as boundary; the outer rim not.
    mesh = trimesh.creation.torus(
        major_radius=1.0, minor_radius=0.3, major_sections=64, minor_sections=32
    )
    graph = MeshGraph.from_mesh(mesh)
    c = curvature(graph, HeatSmoother(graph, 0.03 * graph.diagonal))
    rho = np.linalg.norm(graph.vertices[:, :2], axis=1)
    height = boundary_height(c)
    assert (c.gaussian[rho < 0.75] < 0).all() and (height[rho < 0.75] > 0).all()
    assert (c.gaussian[rho > 1.25] > 0).all() and (height[rho > 1.25] == 0).all()


def test_diagonal_is_rotation_invariant_and_welding_keeps_faces() -> None:
    mesh = trimesh.creation.box((3.0, 1.0, 0.5))
    turned = mesh.copy()
    turned.apply_transform(
        trimesh.transformations.random_rotation_matrix(np.random.default_rng(1).random(3))
    )
    a, b = MeshGraph.from_mesh(mesh), MeshGraph.from_mesh(turned)
    assert b.diagonal == pytest.approx(a.diagonal, rel=ROTATION_RTOL)
    assert a.diagonal == pytest.approx(np.linalg.norm([3.0, 1.0, 0.5]), rel=ROTATION_RTOL)
    soup = trimesh.Trimesh(
        mesh.triangles.reshape(-1, 3), np.arange(36).reshape(-1, 3), process=False
    )
    welded = MeshGraph.from_mesh(soup)
    assert len(welded.vertices) == 8 and len(welded.faces) == 12
    assert np.allclose(welded.vertices[welded.faces], mesh.triangles)


def test_k_ring_grows_by_one_edge_per_ring() -> None:
    graph = MeshGraph.from_mesh(trimesh.creation.icosphere(2))
    one = k_ring(graph.adjacency, 1)
    assert (one.diagonal() == 1).all()
    assert ((one - graph.adjacency).diagonal() == 1).all()
    assert (one.sum(axis=1).A1 == graph.adjacency.sum(axis=1).A1 + 1).all()
    assert (k_ring(graph.adjacency, 2).sum(axis=1).A1 > one.sum(axis=1).A1).all()
    with pytest.raises(InputError):
        k_ring(graph.adjacency, -1)


def test_watershed_gives_one_label_per_basin() -> None:
    # Height is a ridge around the equator of a sphere: two basins, the two hemispheres.
    graph = MeshGraph.from_mesh(trimesh.creation.icosphere(3))
    z = graph.vertices[:, 2]
    labels = watershed(graph, np.exp(-((z / 0.15) ** 2)), threshold=0.5)
    assert labels.max() == 1
    assert len(np.unique(labels[z > 0.3])) == 1 and len(np.unique(labels[z < -0.3])) == 1
    assert labels[z > 0.3][0] != labels[z < -0.3][0]
    with pytest.raises(InputError):
        watershed(graph, np.full(3, 0.0))


def test_merge_joins_weak_boundaries_and_small_parts() -> None:
    graph = MeshGraph.from_mesh(trimesh.creation.icosphere(3))
    pairs, edges = face_adjacency(graph.faces)
    centre = graph.vertices[graph.faces].mean(axis=1)
    labels = (centre[:, 2] > 0).astype(int) + 2 * (centre[:, 2] > 0.95)  # a tiny cap on top
    length = np.linalg.norm(graph.vertices[edges[:, 0]] - graph.vertices[edges[:, 1]], axis=1)
    z_edge = graph.vertices[edges].mean(axis=1)[:, 2]
    strength = np.where(np.abs(z_edge) < 0.1, 1.0, 0.0)  # only the equator is a real cut
    out = merge_regions(labels, graph.face_areas, pairs, length, strength, min_strength=0.5)
    assert out.max() == 1  # the cap's weak boundary went, the equator stayed
    assert len(np.unique(out[centre[:, 2] > 0])) == 1
    # The size criterion alone, with every boundary strong, also removes the cap.
    out = merge_regions(labels, graph.face_areas, pairs, length, np.ones(len(pairs)), min_area=0.05)
    assert out.max() == 1
    assert merge_regions(labels, graph.face_areas, pairs, length, strength, max_parts=1).max() == 0
