"""Hollow containers: thin walls, open tops, handle labels, determinism, the defect variants."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp.errors import InputError
from handlegrasp.synth.containers import KINDS, WALL_SHARE
from handlegrasp.synth.defects import LOW_FACES, NOISE
from handlegrasp.synth.hollow import HANDLE_LABEL, INNER, hollow_spec, make_hollow
from handlegrasp.synth.sweep import SECTIONS, revolve

VARIATIONS = (0, 1)
# The shell is at most 8% of the diameter thick with a base of up to 2 walls, so with the
# handle it holds well under half the outer solid's volume (the thickest draws reach ~0.4);
# a solid or lidded body would hold all of it.
MAX_VOLUME_SHARE = 0.5
# The handle's share of the surface: a bucket's wire bail is the least (~2%), a saucepan's bar
# the most (~8%); outside this range a handle went missing or swallowed the wall.
HANDLE_AREA_SHARE = (0.01, 0.15)
# Positions are exact up to float rounding (the mesh is in metres, about 0.1 m across).
INSIDE_TOL = 1e-7
# A ray measures the wall between facets of two rings of the same angles: exact to rounding,
# but the wall is cut at an angle where the body tapers (cos of at most ~15 degrees).
WALL_RTOL = 0.05
HEIGHT_RATIO = (0.6, 2.0)  # issue 13: body height 0.6-2 x the diameter
LOW_FACE_RANGE = (300, LOW_FACES)  # clustering lands under the target, not far under it
NOISE_RTOL = 0.2  # the noise's measured std against NOISE * diagonal (thousands of samples)


def _hits(mesh: trimesh.Trimesh, origin, direction) -> tuple[np.ndarray, np.ndarray]:
    """Distances along the ray (t > 0) and faces of all its crossings, nearest first
    (Moller-Trumbore against every triangle)."""
    o, d = np.asarray(origin, dtype=float), np.asarray(direction, dtype=float)
    tri = np.asarray(mesh.triangles)
    a, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    safe = np.where(np.abs(det) > 1e-18, det, np.inf)
    s = o - a
    u = np.einsum("ij,ij->i", s, p) / safe
    q = np.cross(s, e1)
    v = (q @ d) / safe
    t = np.einsum("ij,ij->i", e2, q) / safe
    hit = np.flatnonzero((u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0))
    order = hit[np.argsort(t[hit])]
    return t[order], order


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("variation", VARIATIONS)
def test_body_is_a_thin_open_shell(kind: str, variation: int) -> None:
    obj = make_hollow(kind, variation)
    d = obj.design
    assert obj.mesh.is_watertight
    outer = revolve(d.radii, d.heights)
    assert obj.mesh.volume < MAX_VOLUME_SHARE * outer.volume
    # open top: from above, off the axis (a bucket's bail crosses the axis), the first
    # surface met is the inside base, not a lid at the rim
    inner_r = d.radius_at(d.height) - d.wall
    origin = (0.0, 0.25 * inner_r, d.height + d.diameter)
    dist, faces = _hits(obj.mesh, origin, (0.0, 0.0, -1.0))
    assert obj.surface[faces[0]] == INNER
    assert origin[2] - dist[0] == pytest.approx(d.base, abs=1e-6)
    # the wall, crossed horizontally where no handle is (azimuth 90 degrees, mid-height)
    z = 0.5 * (d.base + d.height)
    dist, _ = _hits(obj.mesh, (0.0, 2.0 * d.diameter, z), (0.0, -1.0, 0.0))
    thickness = dist[1] - dist[0]
    assert thickness == pytest.approx(d.wall, rel=WALL_RTOL)
    assert WALL_SHARE[0] <= d.wall / d.diameter <= WALL_SHARE[1]
    assert HEIGHT_RATIO[0] <= d.height / d.diameter <= HEIGHT_RATIO[1]


@pytest.mark.parametrize("kind", KINDS)
def test_handle_label_is_what_lies_outside_the_body(kind: str) -> None:
    obj = make_hollow(kind, 0)
    area = obj.mesh.area_faces
    handle = obj.face_labels == HANDLE_LABEL
    share = area[handle].sum() / area.sum()
    assert HANDLE_AREA_SHARE[0] <= share <= HANDLE_AREA_SHARE[1]
    # outside / inside the outer solid of revolution, measured on its faceted surface: between
    # the inscribed radius of its facets and the circle through its vertices
    d, centre = obj.design, obj.mesh.triangles_center
    rho = np.hypot(centre[:, 0], centre[:, 1])
    r = np.interp(centre[:, 2], d.heights, d.radii)
    within = (centre[:, 2] > -INSIDE_TOL) & (centre[:, 2] < d.height + INSIDE_TOL)
    inscribed = r * np.cos(np.pi / SECTIONS) - INSIDE_TOL
    assert not np.any(handle & within & (rho < inscribed)), "a handle face lies inside the body"
    assert np.all(rho[~handle] <= r[~handle] + INSIDE_TOL), "a body face lies outside the body"
    assert np.all(within[~handle])


def test_deterministic_under_a_seed() -> None:
    a, b = make_hollow("pitcher", 3, seed=5), make_hollow("pitcher", 3, seed=5)
    assert np.array_equal(a.mesh.vertices, b.mesh.vertices)
    assert np.array_equal(a.mesh.faces, b.mesh.faces)
    assert np.array_equal(a.face_labels, b.face_labels)
    c = make_hollow("pitcher", 3, seed=6)
    assert not np.array_equal(a.design.radii, c.design.radii)
    noisy = make_hollow("pitcher", 3, seed=5, defect="noisy")
    assert np.array_equal(noisy.mesh.vertices,
                          make_hollow("pitcher", 3, seed=5, defect="noisy").mesh.vertices)


@pytest.mark.parametrize("kind", KINDS)
def test_single_surface_body_is_open(kind: str) -> None:
    clean, thin = make_hollow(kind, 0), make_hollow(kind, 0, defect="single-surface")
    assert not thin.mesh.is_watertight
    assert not np.any(thin.surface == INNER)
    assert thin.face_labels.sum() == clean.face_labels.sum()  # every handle face kept
    assert len(thin.mesh.faces) < len(clean.mesh.faces)


@pytest.mark.parametrize("kind", KINDS)
def test_low_poly_and_noisy_variants(kind: str) -> None:
    clean = make_hollow(kind, 0)
    low = make_hollow(kind, 0, defect="low-poly")
    assert LOW_FACE_RANGE[0] <= len(low.mesh.faces) <= LOW_FACE_RANGE[1]
    assert len(low.face_labels) == len(low.mesh.faces)
    noisy = make_hollow(kind, 0, defect="noisy")
    assert np.array_equal(noisy.mesh.faces, clean.mesh.faces)
    moved = noisy.mesh.vertices - clean.mesh.vertices
    sigma = NOISE * np.linalg.norm(clean.mesh.extents)
    assert np.std(moved) == pytest.approx(sigma, rel=NOISE_RTOL)


def test_bad_arguments_raise_input_errors() -> None:
    with pytest.raises(InputError, match="kind"):
        hollow_spec("teapot", 0)
    with pytest.raises(InputError, match="variation"):
        hollow_spec("mug", -1)
    with pytest.raises(InputError, match="defect"):
        hollow_spec("mug", 0, defect="melted")
