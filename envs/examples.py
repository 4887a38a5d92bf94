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
    "pinch_grasp",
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
    mesh: trimesh.Trimesh | None = None, angle: float = np.radians(50.0)
) -> tuple[np.ndarray, np.ndarray]:
    """Four contacts pinching the handle from both sides (+-y), at ring angles +-``angle``.

    Computed on ``mesh`` (default :func:`mug`; the bundled ``mug.off`` has the same layout): the
    centres of the facets nearest to the targets on the handle's sides, with their normals.
    """
    mesh = mesh if mesh is not None else mug()
    targets = np.array([
        [MUG_RADIUS + HANDLE_RADIUS * np.cos(a), side * HANDLE_TUBE, HANDLE_RADIUS * np.sin(a)]
        for side in (1.0, -1.0)
        for a in (angle, -angle)
    ])
    # the centre of the nearest facet, with that facet's normal: a point inside one facet has a
    # well-defined normal (on a facet's edge or corner, the normal is ambiguous by its width)
    centres = np.asarray(mesh.triangles_center)
    faces = np.argmin(np.linalg.norm(centres[None] - targets[:, None], axis=2), axis=1)
    return centres[faces].astype(float), np.asarray(mesh.face_normals[faces], float)


def pinch_grasp(
    mesh: trimesh.Trimesh,
    *,
    mu: float = 0.5,
    spread: float = 0.025,
    max_width: float = 0.08,
    samples: int = 1500,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Four contacts computed on any closed mesh: two antipodal pinches ``spread`` apart.

    Surface points are sampled (area-weighted, ``seed``); a pair (a, b) is antipodal when the
    segment a->b lies inside both friction cones (half-angle ``atan(mu) / 2``, a margin), is at
    most ``max_width`` long and its midpoint is inside the mesh. The pair whose midpoint is
    nearest the centre of mass is taken, then the parallel pair nearest it at ``spread`` from it.

    Returns
    -------
    contacts, normals : (4, 3) float
        Ordered a1, b1, a2, b2. Raises ValueError when the mesh has no such pairs.
    """
    from handlegrasp.geometry import winding_number

    rng = np.random.default_rng(seed)
    points, faces = trimesh.sample.sample_surface(mesh, samples, seed=rng)
    normals = np.asarray(mesh.face_normals[faces], float)
    d = points[None, :, :] - points[:, None, :]  # (k, k, 3): a -> b
    width = np.linalg.norm(d, axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = d / width[..., None]
    cos = np.cos(np.arctan(mu) / 2)
    ok = (width > 1e-3) & (width < max_width)
    ok &= (np.einsum("abk,ak->ab", u, -normals) > cos) & (np.einsum("abk,bk->ab", u, normals) > cos)
    a, b = np.nonzero(np.triu(ok))
    if len(a) == 0:
        raise ValueError("no antipodal pair on this mesh; try a larger max_width or mu")
    mid = (points[a] + points[b]) / 2
    com = mesh.center_mass if mesh.is_watertight else mesh.centroid

    def first_inside(order: np.ndarray) -> int:
        for chunk in np.array_split(order[:256], 4):  # nearest candidates first
            if len(chunk) and (hit := np.flatnonzero(winding_number(mesh, mid[chunk]) > 0.5)).size:
                return int(chunk[hit[0]])
        raise ValueError("no antipodal pair with its midpoint inside the mesh")

    first = first_inside(np.argsort(np.linalg.norm(mid - com, axis=1)))
    axis = u[a[first], b[first]]
    parallel = np.abs(np.einsum("ik,k->i", u[a, b], axis)) > cos
    apart = np.linalg.norm(mid - mid[first], axis=1)
    miss = np.where(parallel & (apart > 0.4 * spread), np.abs(apart - spread), np.inf)
    order = np.argsort(miss)
    second = first_inside(order[: int(np.isfinite(miss).sum())])
    idx = np.array([a[first], b[first], a[second], b[second]])
    return np.asarray(points[idx], float), normals[idx]
