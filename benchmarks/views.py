"""Single depth views of a benchmark object: the camera, an exact rendering, a sensor's noise.

- **Camera** (:func:`sample_camera`): on a sphere about the object's centre, azimuth uniform,
  elevation 20-60 degrees above the table, 0.4-0.8 m away, looking at the centre; a 640x480
  image with a Kinect-like 43-degree vertical field of view (fy = 608 px), drawn from the
  trial's seed.
- **Rendering** (:func:`rasterise`): a z-buffer in numpy, the perspective-correct depth at each
  pixel centre of the object alone (the table is never drawn, so no table pixel has to be
  removed), as :class:`handlegrasp.depth.DepthView` with OpenCV camera axes.
- **Noise** (:func:`add_noise`, :class:`NoiseModel`): a structured-light / stereo camera's
  axial noise, sigma(z) = a + b (z - 0.4)^2 metres (Kinect/RealSense-like defaults a = 1.2 mm,
  b = 1.9 mm/m^2); pixels seen at a grazing angle (over ``grazing_deg`` from the line of sight)
  drop out, and pixels on a depth edge (a 4-neighbour more than ``edge_jump`` metres deeper or
  shallower, or missing) drop out with probability ``edge_dropout``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from handlegrasp.depth import DepthView

__all__ = ["look_at", "intrinsics", "rasterise", "render_view", "sample_camera", "NoiseModel",
           "add_noise", "IMAGE_SHAPE", "FOV_Y_DEG", "ELEVATION_DEG", "DISTANCE_M"]

IMAGE_SHAPE = (480, 640)
FOV_Y_DEG = 43.0
ELEVATION_DEG = (20.0, 60.0)
DISTANCE_M = (0.4, 0.8)


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(4, 4) OpenCV camera_to_world at ``eye`` (3,) looking at ``target`` (3,), world +z up
    in the image (the line of sight must not be vertical)."""
    z = np.asarray(target, float) - np.asarray(eye, float)
    z = z / np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    pose[:3, 3] = eye
    return pose


def intrinsics(shape: tuple[int, int] = IMAGE_SHAPE, fov_y_deg: float = FOV_Y_DEG) -> np.ndarray:
    """(3, 3) K of square pixels with the principal point at the image centre."""
    h, w = shape
    f = (h / 2) / np.tan(np.radians(fov_y_deg) / 2)
    return np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1.0]])


def rasterise(vertices: np.ndarray, faces: np.ndarray, pose: np.ndarray, K: np.ndarray,
              shape: tuple[int, int]) -> np.ndarray:
    """(H, W) depth along the optical axis of the nearest surface at each pixel centre (0:
    nothing), of the mesh ``vertices`` (V, 3), ``faces`` (F, 3) seen by the camera."""
    h, w = shape
    tri = ((np.asarray(vertices, float) - pose[:3, 3]) @ pose[:3, :3])[np.asarray(faces)]
    tri = tri[(tri[:, :, 2] > 1e-6).all(axis=1)]
    z = tri[:, :, 2]
    u, v = K[0, 0] * tri[:, :, 0] / z + K[0, 2], K[1, 1] * tri[:, :, 1] / z + K[1, 2]
    u0 = np.clip(np.ceil(u.min(1)), 0, w).astype(int)
    u1 = np.clip(np.floor(u.max(1)), -1, w - 1).astype(int)
    v0 = np.clip(np.ceil(v.min(1)), 0, h).astype(int)
    v1 = np.clip(np.floor(v.max(1)), -1, h - 1).astype(int)
    nu, nv = np.maximum(u1 - u0 + 1, 0), np.maximum(v1 - v0 + 1, 0)
    count = nu * nv
    t = np.repeat(np.arange(len(tri)), count)
    k = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    pu, pv = u0[t] + k % nu[t], v0[t] + k // nu[t]
    (ax, bx, cx), (ay, by, cy) = u[t].T, v[t].T
    den = (by - cy) * (ax - cx) + (cx - bx) * (ay - cy)
    ok = np.abs(den) > 1e-12
    den = np.where(ok, den, 1.0)
    w0 = ((by - cy) * (pu - cx) + (cx - bx) * (pv - cy)) / den
    w1 = ((cy - ay) * (pu - cx) + (ax - cx) * (pv - cy)) / den
    inside = ok & (w0 >= 0) & (w1 >= 0) & (1 - w0 - w1 >= 0)
    inv_z = w0 / z[t, 0] + w1 / z[t, 1] + (1 - w0 - w1) / z[t, 2]
    depth = np.full(h * w, np.inf)
    np.minimum.at(depth, (pv * w + pu)[inside], 1.0 / inv_z[inside])
    depth[~np.isfinite(depth)] = 0.0
    return depth.reshape(h, w)


def sample_camera(centre: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """(4, 4) camera_to_world at a random azimuth, elevation and distance about ``centre``."""
    azimuth = rng.uniform(0, 2 * np.pi)
    elevation = np.radians(rng.uniform(*ELEVATION_DEG))
    distance = rng.uniform(*DISTANCE_M)
    offset = distance * np.array([np.cos(elevation) * np.cos(azimuth),
                                  np.cos(elevation) * np.sin(azimuth), np.sin(elevation)])
    return look_at(np.asarray(centre) + offset, centre)


@dataclass(frozen=True)
class NoiseModel:
    """Depth noise of a structured-light camera (see the module docstring); lengths in metres."""

    a: float = 0.0012
    b: float = 0.0019
    grazing_deg: float = 75.0
    edge_jump: float = 0.01
    edge_dropout: float = 0.5


def add_noise(view: DepthView, model: NoiseModel, rng: np.random.Generator) -> DepthView:
    """The view with the model's axial noise and dropped pixels."""
    depth = np.array(view.depth)
    valid = depth > 0
    pts = view.camera_points()
    du, dv = np.gradient(pts, axis=1), np.gradient(pts, axis=0)
    normal = np.cross(du, dv)
    ray = pts / np.maximum(np.linalg.norm(pts, axis=-1, keepdims=True), 1e-12)
    cos = np.abs((normal * ray).sum(-1)) / np.maximum(np.linalg.norm(normal, axis=-1), 1e-12)
    grazing = cos < np.cos(np.radians(model.grazing_deg))
    pad = np.pad(np.where(valid, depth, np.inf), 1, constant_values=np.inf)
    jump = np.zeros_like(valid)
    for nb in (pad[:-2, 1:-1], pad[2:, 1:-1], pad[1:-1, :-2], pad[1:-1, 2:]):
        jump |= ~(np.abs(nb - depth) <= model.edge_jump)
    edge = valid & jump & (rng.random(depth.shape) < model.edge_dropout)
    sigma = model.a + model.b * (depth - 0.4) ** 2
    depth = np.where(valid, depth + sigma * rng.normal(size=depth.shape), 0.0)
    depth[grazing | edge | (depth < 0)] = 0.0
    return DepthView(depth, view.K, view.camera_to_world, view.support)


def render_view(mesh: trimesh.Trimesh, rng: np.random.Generator,
                noise: NoiseModel | None = NoiseModel(),
                shape: tuple[int, int] = IMAGE_SHAPE) -> DepthView:
    """One random view (camera drawn from ``rng``) of ``mesh`` resting on the table (z = its
    lowest point; +z up), with ``noise`` (None: exact). The view carries the table's plane as
    its ``support``, as a robot that sees its table knows it."""
    centre = np.asarray(mesh.bounds).mean(axis=0)
    K = intrinsics(shape)
    pose = sample_camera(centre, rng)
    table = np.array([0.0, 0.0, 1.0, -float(mesh.bounds[0, 2])])
    view = DepthView(rasterise(mesh.vertices, mesh.faces, pose, K, shape), K, pose, table)
    return view if noise is None else add_noise(view, noise, rng)
