"""Small example objects and grasps for tests, benchmarks and demos (metres, +z up).

Grasps are returned as ``(contacts (n, 3), normals (n, 3))`` with outward normals; the mug's are
computed from the mesh (closest surface points and their face normals), not written by hand.
"""

from __future__ import annotations

import numpy as np
import trimesh

__all__ = [
    "box",
    "box_pinch",
    "box_one_face",
    "mug",
    "mug_handle_grasp",
    "MUG_RADIUS",
    "MUG_HEIGHT",
    "HANDLE_RADIUS",
    "HANDLE_TUBE",
]

BOX_SIZE = (0.06, 0.06, 0.12)
MUG_RADIUS = 0.04
MUG_HEIGHT = 0.10
HANDLE_RADIUS = 0.03  # centre line of the handle's ring, around a point on the mug's wall
HANDLE_TUBE = 0.008  # radius of the handle's tube


def box(size: tuple[float, float, float] = BOX_SIZE) -> trimesh.Trimesh:
    """A box centred at the origin (default 6 x 6 x 12 cm)."""
    return trimesh.creation.box(extents=size)


def box_pinch(size: tuple[float, float, float] = BOX_SIZE) -> tuple[np.ndarray, np.ndarray]:
    """Two fingers on each of the two opposite +-x faces, a quarter of the height apart."""
    x, z = size[0] / 2, size[2] / 4
    contacts = np.array([[x, 0, z], [x, 0, -z], [-x, 0, z], [-x, 0, -z]], dtype=float)
    normals = np.array([[1, 0, 0], [1, 0, 0], [-1, 0, 0], [-1, 0, 0]], dtype=float)
    return contacts, normals


def box_one_face(size: tuple[float, float, float] = BOX_SIZE) -> tuple[np.ndarray, np.ndarray]:
    """Four fingers all on the +x face (no force closure: it pushes the box away)."""
    x, y, z = size[0] / 2, size[1] / 4, size[2] / 4
    contacts = np.array([[x, y, z], [x, -y, z], [x, y, -z], [x, -y, -z]], dtype=float)
    return contacts, np.tile([1.0, 0.0, 0.0], (4, 1))


def mug(sections: int = 32) -> trimesh.Trimesh:
    """A solid mug: a cylinder (radius 4 cm, height 10 cm) unioned with a torus-ring handle.

    The handle's ring lies in the xz-plane around the point (MUG_RADIUS, 0, 0) on the wall, so its
    free half sticks out along +x.
    """
    body = trimesh.creation.cylinder(radius=MUG_RADIUS, height=MUG_HEIGHT, sections=sections)
    ring = trimesh.creation.torus(
        major_radius=HANDLE_RADIUS, minor_radius=HANDLE_TUBE, major_sections=sections,
        minor_sections=12,
    )
    ring.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    ring.apply_translation([MUG_RADIUS, 0, 0])
    try:
        out = trimesh.boolean.union([body, ring])
    except (ValueError, ImportError):  # no boolean engine: overlapping parts still decompose
        out = trimesh.util.concatenate([body, ring])
    return out


def mug_handle_grasp(
    mesh: trimesh.Trimesh | None = None, angle: float = np.radians(35.0)
) -> tuple[np.ndarray, np.ndarray]:
    """Four contacts pinching the handle from both sides (+-y), at ring angles +-``angle``.

    Computed on ``mesh`` (default :func:`mug`): the surface points closest to the targets on the
    handle's sides, with the normals of the faces they lie on.
    """
    mesh = mesh if mesh is not None else mug()
    targets = np.array([
        [MUG_RADIUS + HANDLE_RADIUS * np.cos(a), side * HANDLE_TUBE, HANDLE_RADIUS * np.sin(a)]
        for side in (1.0, -1.0)
        for a in (angle, -angle)
    ])
    from envs.geometry import closest_point

    points, _, faces = closest_point(mesh, targets)
    return np.asarray(points, float), np.asarray(mesh.face_normals[faces], float)
