"""envs.mass: a mass spread over the surface (a thin shell) against closed forms, and the
scene's use of it (``TrialConfig.mass_distribution``)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from envs import TrialConfig
from envs.errors import TrialError
from envs.mass import closed_volume, shell_properties, surface_integrals
from envs.objects import mass_properties

#: a box's surface is exactly its triangles: the integrals are exact to rounding
EXACT = 1e-9
#: an icosphere of 4 subdivisions (5120 faces) against a true sphere: its radius and area
#: differ by about 0.1-0.2%, so its inertia by about that (measured 0.13%)
SPHERE = 5e-3
MASS = 0.25  # kg


def test_hollow_cube_inertia_is_five_eighteenths_m_a2() -> None:
    a = 0.1
    box = trimesh.creation.box(extents=(a, a, a))
    box.apply_translation((0.3, -0.2, 0.1))
    mass, com, inertia = shell_properties(box, MASS)
    assert mass == MASS
    assert np.allclose(com, (0.3, -0.2, 0.1), atol=EXACT)
    expected = 5.0 / 18.0 * MASS * a * a  # thin-walled cube, about any axis through the centre
    assert np.allclose(inertia, np.eye(3) * expected, rtol=1e-6, atol=1e-8)
    area, _, _ = surface_integrals(box)
    assert abs(area - 6 * a * a) <= EXACT


def test_thin_spherical_shell_is_two_thirds_m_r2() -> None:
    r = 0.05
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=r)
    _, com, inertia = shell_properties(sphere, MASS)
    assert np.linalg.norm(com) <= EXACT
    expected = 2.0 / 3.0 * MASS * r * r
    assert np.allclose(np.diag(inertia), expected, rtol=SPHERE)
    assert np.abs(inertia - np.diag(np.diag(inertia))).max() <= SPHERE * expected


def test_shell_is_heavier_in_inertia_than_the_same_mass_solid() -> None:
    # a mass on the walls resists turning more than the same mass filling the box
    box = trimesh.creation.box(extents=(0.1, 0.06, 0.04))
    _, _, shell = mass_properties(box, (), TrialConfig(mass=MASS, mass_distribution="shell"))
    mass, _, solid = mass_properties(box, (), TrialConfig(mass=MASS))
    assert mass == pytest.approx(MASS, rel=EXACT)
    assert (np.diag(shell) > np.diag(solid)).all()
    b, c = 0.06, 0.04  # the box sides across the x axis
    # the scene adds an isotropic 1e-9 * m floor (2e-6 of this moment)
    assert solid[0, 0] == pytest.approx(MASS * (b * b + c * c) / 12.0, rel=1e-5)


def test_closed_volume_of_a_watertight_mesh_and_of_hulls() -> None:
    box = trimesh.creation.box(extents=(0.1, 0.2, 0.3))
    assert closed_volume(box, ()) == pytest.approx(0.006, rel=EXACT)
    open_box = box.copy()
    open_box.update_faces(np.arange(len(box.faces)) > 1)  # one side removed: not watertight
    assert not open_box.is_watertight
    assert closed_volume(open_box, (np.asarray(box.vertices),)) == pytest.approx(0.006,
                                                                                  rel=EXACT)


def test_bad_mass_settings_are_refused() -> None:
    with pytest.raises(TrialError, match="needs a mass"):
        TrialConfig(mass_distribution="shell")
    with pytest.raises(TrialError, match="'solid' or 'shell'"):
        TrialConfig(mass=1.0, mass_distribution="hollow")
    with pytest.raises(TrialError, match="mass > 0"):
        shell_properties(trimesh.creation.box(), 0.0)
