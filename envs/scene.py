"""The trial scene: an object made of convex hulls, the fingertip hand, and the hand's target.

:func:`build_scene` turns a mesh, a grasp (contacts and outward normals, in the mesh's own
coordinates) and a :class:`~envs.config.TrialConfig` into a compiled :class:`Scene`:

- the mesh is scaled by ``config.scale`` and rotated so that ``config.up`` is world +z;
- the object is one free body whose geoms are the CoACD hulls (``envs.decompose``), with the
  mass and inertia of the mesh at ``config.density`` (at least ``config.min_mass``; or
  ``config.mass``, through the volume or, ``config.mass_distribution="shell"``, over the
  surface: ``envs.mass``);
- the hand's base sits at the contacts' centroid, welded softly to a mocap target there; each
  fingertip starts on the line of its contact normal, ``config.standoff`` clear of every hull.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
import trimesh

from envs.config import TrialConfig
from envs.decompose import Decomposition, decompose
from envs.hand import FingertipHand, HandSpec, clearances, finger_drive
from envs.reach import fingertip_radius
from handlegrasp.errors import TrialError
from handlegrasp.fingertip import fallback_tries

__all__ = ["Scene", "build_scene", "load_object", "check_grasp", "up_rotation"]

OBJECT_CONTYPE = 1
OBJECT_CONAFFINITY = 3


def load_object(mesh_or_path: Any) -> trimesh.Trimesh:
    """Load a mesh through ``handlegrasp.load_mesh`` (validated and repaired)."""
    from handlegrasp.mesh import load_mesh

    return load_mesh(mesh_or_path)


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


def check_grasp(
    contacts: Any, normals: Any, mesh: trimesh.Trimesh | None = None, tolerance: float = 0.01
) -> tuple[np.ndarray, np.ndarray]:
    """Validate a grasp: (n, 3) finite contacts, (n, 3) finite non-zero normals, on the surface.

    Returns the contacts as floats and the normals made unit. With ``mesh``, every contact must
    lie within ``tolerance`` (mesh units) of its surface.

    Raises
    ------
    TrialError
        Wrong shapes, NaN/inf, zero normals, or a contact off the surface (the message says which).
    """
    try:
        c = np.asarray(contacts, dtype=float)
        n = np.asarray(normals, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TrialError(f"contacts and normals must be numeric arrays: {exc}") from exc
    if c.ndim != 2 or c.shape[1] != 3 or len(c) == 0:
        raise TrialError(f"contacts must be an (n, 3) array with n >= 1, got shape {c.shape}")
    if n.shape != c.shape:
        raise TrialError(
            f"normals must have the contacts' shape {c.shape}, got {n.shape} (one outward normal "
            "per contact)"
        )
    if not (np.isfinite(c).all() and np.isfinite(n).all()):
        bad = np.flatnonzero(~(np.isfinite(c).all(axis=1) & np.isfinite(n).all(axis=1)))
        raise TrialError(f"contacts/normals contain NaN or inf at rows {bad.tolist()}")
    length = np.linalg.norm(n, axis=1)
    if (length < 1e-9).any():
        raise TrialError(f"normals must be non-zero, rows {np.flatnonzero(length < 1e-9).tolist()}")
    n = n / length[:, None]
    if mesh is not None:
        from handlegrasp.geometry import closest_point

        _, dist, _ = closest_point(mesh, c)
        far = np.flatnonzero(dist > tolerance)
        if len(far):
            raise TrialError(
                f"contacts {far.tolist()} lie {np.round(dist[far], 4).tolist()} from the surface; "
                f"they must be within {tolerance} of it"
            )
    return c, n


@dataclass(frozen=True)
class Scene:
    """A compiled trial scene and the indices a trial needs (world frame, metres)."""

    model: mujoco.MjModel
    hand: HandSpec
    decomposition: Decomposition
    hull_vertices: tuple[np.ndarray, ...]  # world frame, each (k, 3)
    hull_faces: tuple[np.ndarray, ...]
    contacts: np.ndarray  # (n, 3) world
    normals: np.ndarray  # (n, 3) world
    mass: float
    mu: float
    extent: float  # largest extent of the object, m
    object_body: int
    hand_body: int
    mocap: int  # index into data.mocap_pos
    tip_geoms: np.ndarray  # (n,) int
    object_geoms: np.ndarray  # (h,) int
    joint_qpos: np.ndarray  # (n,) int, qpos address of each finger's slide
    joint_dof: np.ndarray  # (n,) int
    object_qpos: int  # qpos address of the object's free joint
    hold: int  # index of the equality that holds the object until gravity is on (-1: none)
    hand_start: np.ndarray  # (3,) base position at the start
    finger_targets: np.ndarray  # (n,) joint targets that squeeze: contact gap + squeeze_depth
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def n_fingers(self) -> int:
        return self.hand.n_fingers

    @property
    def n_hulls(self) -> int:
        return len(self.hull_vertices)


def build_scene(
    mesh: trimesh.Trimesh,
    contacts: np.ndarray,
    normals: np.ndarray,
    *,
    mu: float,
    config: TrialConfig,
    decomposition: Decomposition | None = None,
) -> Scene:
    """Build and compile the scene (see the module docstring).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The object in its own units and coordinates.
    contacts, normals : (n, 3) float
        The grasp in the mesh's coordinates; normals point out of the object.
    mu : float
        Sliding friction of object and fingertips.
    """
    from dm_control import mjcf

    if not (np.isfinite(mu) and mu > 0):
        raise TrialError(f"mu must be a finite number > 0, got {mu!r}")
    contacts, normals = check_grasp(contacts, normals)
    dec = decomposition if decomposition is not None else decompose(mesh, config)
    rot = up_rotation(np.asarray(config.up))
    s = config.scale
    to_world = lambda p: (np.asarray(p, float) * s) @ rot.T  # noqa: E731
    hulls = tuple(to_world(v) for v in dec.vertices)
    c_w = to_world(contacts)
    n_w = normals @ rot.T
    world = mesh.copy()
    world.apply_transform(_homogeneous(rot * s))
    mass, com, inertia = _mass_properties(world, hulls, config)
    extent = float(np.max(world.extents))
    radius = fingertip_radius(extent, config)

    centre = c_w.mean(axis=0)
    radii = np.full(len(c_w), radius)
    gap, clear = clearances(hulls, c_w, n_w, radii, config.standoff)
    if config.adapt_radius and not clear.all():
        # a thinner finger, then a closer start, where the standard one cannot start clear (one
        # finger slid through a mug's handle); never below radius_range[0] and 1 mm of standoff
        tries = fallback_tries(radius, config.standoff, config.penetration_tolerance,
                               config.radius_range[0])
        for r, standoff in tries:
            todo = np.flatnonzero(~clear)
            g, k = clearances(hulls, c_w[todo], n_w[todo], np.full(len(todo), r), standoff)
            gap[todo[k]], radii[todo[k]], clear[todo[k]] = g[k], r, True
            if clear.all():
                break
    starts = c_w + (radii + gap)[:, None] * n_w - centre
    force_limit = config.force_limit(mass)
    armature, kv = finger_drive(force_limit, config)
    spec = HandSpec(
        starts=starts, directions=-n_w, travel=gap + config.overtravel, radius=radius, radii=radii,
        force_limit=force_limit, stiffness_gap=config.finger_stiffness_gap, armature=armature,
        kv=kv, damping=config.finger_damping, tip_mass=config.fingertip_mass,
        base_mass=config.base_mass,
        friction=(float(mu), config.torsional_friction, config.rolling_friction),
        solref=tuple(config.contact_solref),
    )

    root = mjcf.RootElement(model="handlegrasp_trial")
    root.compiler.inertiafromgeom = "false"
    opt = root.option
    opt.timestep = config.timestep
    opt.cone = "elliptic"
    opt.integrator = "implicitfast"  # the fingers' and the weld's damping, integrated implicitly
    opt.impratio = config.impratio
    opt.iterations = config.iterations
    opt.gravity = [0.0, 0.0, 0.0]  # the trial switches it on after closing
    root.visual.headlight.ambient = [0.4, 0.4, 0.4]
    root.worldbody.add("light", pos=[0, 0, 2], dir=[0, 0, -1], directional=True)
    target = root.worldbody.add("body", name="target", mocap=True, pos=centre)
    target.add("site", name="target", size=[radius * 0.3], rgba=[0.2, 0.8, 0.2, 0.5])

    obj = _object_model(hulls, dec.faces, mass, com, inertia, mu, config)
    obj_frame = root.attach(obj)
    obj_frame.add("freejoint", name="object_free")
    hand = FingertipHand(spec)
    hand_frame = root.attach(hand.mjcf_model)
    hand_frame.pos = centre
    hand_frame.add("freejoint", name="hand_free")
    root.equality.add(
        "weld", name="hand_weld", body1=hand_frame, body2=target,
        solref=list(config.weld_solref),
    )
    if config.hold_object:  # the fixture: the object stays put while the fingers close
        root.equality.add(
            "weld", name="object_hold", body1=obj_frame, solref=list(config.hold_solref)
        )
    xml = root.to_xml_string()
    try:
        model = mujoco.MjModel.from_xml_string(xml, root.get_assets())
    except ValueError as exc:
        raise TrialError(f"MuJoCo could not compile the trial scene: {exc}") from exc

    def name(kind: mujoco.mjtObj, n: str) -> int:
        i = mujoco.mj_name2id(model, kind, n)
        if i < 0:
            raise TrialError(f"internal: the compiled scene has no {kind.name} named {n!r}")
        return int(i)

    geom, body = mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_BODY
    obj_geoms = np.array([name(geom, f"object/hull_{i}") for i in range(len(hulls))])
    tips = np.array([name(geom, f"hand/tip_{i}") for i in range(spec.n_fingers)])
    joints = [name(mujoco.mjtObj.mjOBJ_JOINT, f"hand/slide_{i}") for i in range(spec.n_fingers)]
    obj_body = name(body, "object/")
    hand_body = name(body, "hand/")
    target_body = name(body, "target")
    return Scene(
        model=model,
        hand=spec,
        decomposition=dec,
        hull_vertices=hulls,
        hull_faces=dec.faces,
        contacts=c_w,
        normals=n_w,
        mass=mass,
        mu=float(mu),
        extent=extent,
        object_body=obj_body,
        hand_body=hand_body,
        mocap=int(model.body_mocapid[target_body]),
        tip_geoms=tips,
        object_geoms=obj_geoms,
        joint_qpos=np.array([model.jnt_qposadr[j] for j in joints]),
        joint_dof=np.array([model.jnt_dofadr[j] for j in joints]),
        object_qpos=int(model.jnt_qposadr[model.body_jntadr[obj_body]]),
        hold=int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, "object_hold")),
        hand_start=centre,
        finger_targets=gap + config.squeeze_depth,
        meta={"coacd_threshold": config.coacd_threshold, "radius": radius, "radii": radii,
              "force_limit": spec.force_limit, "gap": gap,
              "clear": clear},
    )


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


def _object_model(hulls, faces, mass, com, inertia, mu, config):  # noqa: ANN001, ANN202
    from dm_control import mjcf

    obj = mjcf.RootElement(model="object")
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


def _mass_properties(
    world: trimesh.Trimesh, hulls: tuple[np.ndarray, ...], config: TrialConfig
) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass (kg), centre of mass (3,) and inertia about it (3, 3) of the object: of the mesh
    when it is watertight, else of its hulls (overlaps counted twice)."""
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
