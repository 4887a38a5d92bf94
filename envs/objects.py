"""The object entity: a mesh's convex hulls as one free MuJoCo body, in world units.

:class:`ObjectEntity` follows PyMJCF's composition pattern (dm_control's ``mjcf`` README, the
``Arm`` of its ``UpperBody``; composer's ``Entity``): it owns an ``mjcf_model`` that the scene
attaches, and it looks its own elements up in the compiled model. It also puts the object in
world units (``config.scale``, ``config.up`` turned to +z) and gives it its mass through
:func:`mass_properties`, the one mass model (swap that function to change how objects weigh).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh

from envs.config import TrialConfig
from envs.errors import TrialError
from envs.lookup import element_id
from handlegrasp.decomposition import Decomposition

__all__ = ["ObjectEntity", "ObjectIds", "mass_properties", "up_rotation", "OBJECT_CONTYPE",
           "OBJECT_CONAFFINITY"]

OBJECT_CONTYPE = 1
OBJECT_CONAFFINITY = 3


def up_rotation(up: np.ndarray) -> np.ndarray:
    """(3, 3) rotation taking the unit vector ``up`` to +z (identity when already +z)."""
    u = np.asarray(up, dtype=float)
    u = u / np.linalg.norm(u)
    z = np.array([0.0, 0.0, 1.0])
    c = float(u @ z)
    if c > 1 - 1e-12:
        return np.eye(3)
    if c < -1 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])
    v = np.cross(u, z)
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1 + c)


@dataclass(frozen=True)
class ObjectIds:
    """Indices of the object's elements in a compiled scene."""

    body: int
    geoms: np.ndarray  # (h,) int, one per hull
    qpos: int  # qpos address of its free joint


class ObjectEntity:
    """The object: its hulls as mesh geoms of one body, with the mass of :func:`mass_properties`.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The object in its own units and coordinates.
    decomposition : Decomposition
        Its convex hulls, in the same coordinates.
    config : TrialConfig
        ``scale``, ``up``, the mass settings, friction, contact and hull settings.
    mu : float
        Sliding friction.

    Attributes
    ----------
    hulls : tuple of (k_i, 3) float
        The hulls' vertices in world units and orientation.
    faces : tuple of (m_i, 3) int
    mass : float
        kg.
    com : (3,) float
    inertia : (3, 3) float
        About the centre of mass.
    extent : float
        The largest extent of the object in world units.

    Element names (after attaching as ``object``): body ``object/``, geoms ``object/hull_i``.
    """

    def __init__(self, mesh: trimesh.Trimesh, decomposition: Decomposition, config: TrialConfig,
                 mu: float, name: str = "object") -> None:
        self.rotation = up_rotation(np.asarray(config.up))
        self.scale = config.scale
        self.hulls = tuple(self.to_world(v) for v in decomposition.vertices)
        self.faces = decomposition.faces
        world = mesh.copy()
        world.apply_transform(_homogeneous(self.rotation * self.scale))
        self.mass, self.com, self.inertia = mass_properties(world, self.hulls, config)
        self.extent = float(np.max(world.extents))
        self.name = name
        self._model = _object_model(self.hulls, self.faces, self.mass, self.com, self.inertia,
                                    mu, config, name)

    @property
    def mjcf_model(self):  # noqa: ANN201 (dm_control's RootElement)
        return self._model

    def to_world(self, points: Any) -> np.ndarray:
        """(k, 3) points in the mesh's units and coordinates -> world (scaled and turned)."""
        return (np.asarray(points, float) * self.scale) @ self.rotation.T

    def turn(self, directions: np.ndarray) -> np.ndarray:
        """(k, 3) directions in the mesh's coordinates -> world (turned, not scaled)."""
        return directions @ self.rotation.T

    def ids(self, model: Any) -> ObjectIds:
        """The object's elements in the compiled scene ``model`` (a ``mujoco.MjModel``)."""
        import mujoco

        geom, body = mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_BODY
        geoms = np.array([element_id(model, geom, f"{self.name}/hull_{i}")
                          for i in range(len(self.hulls))])
        obj_body = element_id(model, body, f"{self.name}/")
        return ObjectIds(body=obj_body, geoms=geoms,
                         qpos=int(model.jnt_qposadr[model.body_jntadr[obj_body]]))


def _homogeneous(linear: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = linear
    return t


def _stl(vertices: np.ndarray, faces: np.ndarray) -> bytes:
    """Binary STL of one hull (its faces, or its convex hull's when it has none)."""
    if len(faces) == 0:
        from scipy.spatial import ConvexHull

        faces = ConvexHull(vertices).simplices
    rec = np.zeros(len(faces), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["v"] = vertices[np.asarray(faces)]
    return bytes(80) + np.uint32(len(faces)).tobytes() + rec.tobytes()


def _object_model(hulls, faces, mass, com, inertia, mu, config, name):  # noqa: ANN001, ANN202
    from dm_control import mjcf

    obj = mjcf.RootElement(model=name)
    body = obj.worldbody.add("body", name="body")
    body.add(
        "inertial", pos=com, mass=mass,
        fullinertia=[inertia[0, 0], inertia[1, 1], inertia[2, 2],
                     inertia[0, 1], inertia[0, 2], inertia[1, 2]],
    )
    condim = 4 if config.rolling_friction == 0 else 6
    for i, (v, f) in enumerate(zip(hulls, faces, strict=True)):
        # binary STL: MuJoCo reads it directly (PyMJCF would print every vertex as text)
        obj.asset.add(
            "mesh", name=f"hull_{i}", file=mjcf.Asset(_stl(v, f), ".stl"),
            maxhullvert=config.max_hull_vertices,
        )
        body.add(
            "geom", name=f"hull_{i}", type="mesh", mesh=f"hull_{i}",
            friction=[mu, config.torsional_friction, config.rolling_friction], condim=condim,
            solref=list(config.contact_solref), contype=OBJECT_CONTYPE,
            conaffinity=OBJECT_CONAFFINITY, rgba=[0.55, 0.65, 0.85, 1.0],
        )
    return obj


def mass_properties(
    world: trimesh.Trimesh, hulls: tuple[np.ndarray, ...], config: TrialConfig
) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass (kg), centre of mass (3,) and inertia about it (3, 3) of the object: of the mesh
    when it is watertight, else of its hulls (overlaps counted twice).

    ``world`` is the mesh in world units, ``hulls`` the (k_i, 3) hull vertices in world units.
    The density is ``config.density`` (at least ``config.min_mass`` in all), or what gives
    ``config.mass``; with ``config.mass_distribution="shell"``, ``config.mass`` is spread over
    the surface instead (an empty container: :func:`envs.mass.shell_properties`).
    """
    if world.is_watertight and abs(world.volume) > 1e-12:
        sign = 1.0 if world.volume > 0 else -1.0  # trimesh's integrals follow the winding
        volume = abs(float(world.volume))
        com = np.asarray(world.center_mass, float)
        unit = sign * np.asarray(world.moment_inertia, float)  # density 1, about the COM
    else:
        volume, com, unit = _hull_integrals(hulls)
    if volume <= 1e-15:
        raise TrialError("the object has no volume; cannot give it a mass")
    if config.mass is not None and config.mass_distribution == "shell":
        from envs.mass import shell_properties  # the mass over the surface: an empty container

        return shell_properties(world, config.mass)
    if config.mass is not None:
        density = config.mass / volume
    else:
        density = max(config.density, config.min_mass / volume)
    mass = density * volume
    inertia = unit * density
    # keep it a valid inertia for MuJoCo (tiny isotropic floor)
    inertia = inertia + np.eye(3) * 1e-9 * mass
    return mass, com, inertia


def _hull_integrals(hulls: tuple[np.ndarray, ...]) -> tuple[float, np.ndarray, np.ndarray]:
    """Volume, centroid (3,) and inertia about it at density 1 (3, 3) of a union of convex hulls,
    from the tetrahedra joining each hull's facets to its centroid (no orientation needed)."""
    from scipy.spatial import ConvexHull

    tets = []
    for v in hulls:
        tri = v[ConvexHull(v).simplices]  # (m, 3, 3)
        apex = np.broadcast_to(v.mean(axis=0), (len(tri), 1, 3))
        tets.append(np.concatenate([tri, apex], axis=1))  # (m, 4, 3)
    t = np.concatenate(tets)
    vol = np.abs(np.linalg.det(t[:, 1:] - t[:, :1])) / 6.0  # (T,)
    volume = float(vol.sum())
    com = (vol[:, None] * t.mean(axis=1)).sum(axis=0) / volume
    t = t - com
    s = t.sum(axis=1)  # (T, 3)
    second = (vol[:, None, None] / 20.0) * (
        np.einsum("tki,tkj->tij", t, t) + np.einsum("ti,tj->tij", s, s)
    )
    moment = second.sum(axis=0)  # integral of x x^T about the centroid
    return volume, com, np.trace(moment) * np.eye(3) - moment
