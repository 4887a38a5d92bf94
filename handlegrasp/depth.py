"""Depth images: the :class:`DepthView` value type, its ``.npz`` file and back-projection.

A depth view is one image of a pinhole depth camera:

- ``depth`` (H, W): metres along the camera's optical axis (the z of the camera frame, not the
  range along the ray); 0, NaN or inf mark pixels without a return;
- ``K`` (3, 3): intrinsics ``[[fx, s, cx], [0, fy, cy], [0, 0, 1]]`` in pixels, pixel ``(u, v)``
  = (column, row) with the centre of pixel (0, 0) at (0, 0);
- ``camera_to_world`` (4, 4): the rigid pose of the camera frame in world coordinates, the
  camera frame in the OpenCV convention (x right, y down, z forward along the optical axis).

A camera point is ``z * K^-1 @ (u, v, 1)``; world points are ``camera_to_world`` applied to it.
:func:`handlegrasp.plan_grasp` takes a :class:`DepthView` (``handlegrasp grasp --depth
VIEW.npz``) and plans on its pixel grid triangulated (:mod:`handlegrasp.view_surface`).
"""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from handlegrasp.errors import InputError, MeshError
from handlegrasp.pointcloud import MIN_POINTS, PointCloud
from handlegrasp.support import check_support, moved_support

__all__ = ["DepthView", "load_depth", "PRINCIPAL_POINT_TOLERANCE", "RIGID_TOLERANCE",
           "EXACT_ROTATION_ATOL"]

#: The principal point must lie within this share of the image's width and height of its
#: centre: real cameras keep it within a few per cent, and a depth image stored transposed, or
#: cropped or scaled without its intrinsics, breaks this.
PRINCIPAL_POINT_TOLERANCE = 0.1
#: ``camera_to_world``'s rotation must be orthonormal with determinant +1 within this.
RIGID_TOLERANCE = 1e-6
EXACT_ROTATION_ATOL = 1e-12  # a pose's rotation this close to orthonormal is used as it is


@dataclass(frozen=True)
class DepthView:
    """One depth image with its intrinsics and camera pose (see the module docstring).

    Attributes
    ----------
    depth : (H, W) float
        Metres along the optical axis; 0, NaN or inf: no return. Never negative.
    K : (3, 3) float
        Pinhole intrinsics in pixels.
    camera_to_world : (4, 4) float
        Rigid pose of the (OpenCV) camera frame in the world.
    support : (4,) float or None
        The plane the object rests on in the world, ``(a, b, c, d)``
        (:mod:`handlegrasp.support`); None: unknown.
    """

    depth: np.ndarray
    K: np.ndarray
    camera_to_world: np.ndarray
    support: np.ndarray | None = None

    def __post_init__(self) -> None:
        depth = np.array(self.depth, dtype=float)
        if depth.ndim != 2 or min(depth.shape) < 2:
            raise InputError(f"depth must be an (H, W) image with H, W >= 2, got shape "
                             f"{depth.shape}")
        depth[~np.isfinite(depth)] = 0.0
        if (depth < 0).any():
            raise InputError(f"depth must be >= 0 metres (0: no return); "
                             f"{int((depth < 0).sum()):,} pixels are negative")
        K = _check_intrinsics(self.K, depth.shape)
        pose = _check_pose(self.camera_to_world)
        valid = int((depth > 0).sum())
        if valid < MIN_POINTS:
            raise InputError(f"the depth image has {valid} valid pixels, fewer than the "
                             f"{MIN_POINTS} a grasp is planned from")
        for arr in (depth, K, pose):
            arr.setflags(write=False)
        object.__setattr__(self, "depth", depth)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "camera_to_world", pose)
        object.__setattr__(self, "support", check_support(self.support))

    @property
    def camera(self) -> np.ndarray:
        """(3,) float: the camera's centre in world coordinates."""
        return np.array(self.camera_to_world[:3, 3])

    @property
    def valid(self) -> np.ndarray:
        """(H, W) bool: pixels with a depth return."""
        return self.depth > 0

    def camera_points(self) -> np.ndarray:
        """(H, W, 3) float: every pixel back-projected into the camera frame (zeros where
        invalid)."""
        h, w = self.depth.shape
        v, u = np.mgrid[0:h, 0:w].astype(float)
        pix = np.stack([u, v, np.ones_like(u)], axis=-1)  # (H, W, 3)
        rays = pix @ np.linalg.inv(self.K).T              # z = 1 in the camera frame
        return rays * self.depth[..., None]

    def world_points(self) -> np.ndarray:
        """(H, W, 3) float: every pixel back-projected into world coordinates (the camera's
        centre where invalid)."""
        rot, shift = self.camera_to_world[:3, :3], self.camera_to_world[:3, 3]
        return self.camera_points() @ rot.T + shift

    @property
    def rigid_pose(self) -> np.ndarray:
        """(4, 4) float: ``camera_to_world`` with its rotation made exactly orthonormal (the
        nearest rotation, where it is off by more than :data:`EXACT_ROTATION_ATOL`; the pose
        accepts up to :data:`RIGID_TOLERANCE`), so the frames it moves stay rotations."""
        pose = np.array(self.camera_to_world)
        rot = pose[:3, :3]
        if np.abs(rot.T @ rot - np.eye(3)).max() > EXACT_ROTATION_ATOL:
            u, _, vt = np.linalg.svd(rot)
            pose[:3, :3] = u @ vt
        return pose

    def in_camera_frame(self) -> DepthView:
        """The same image with its camera's frame as the world: the identity pose, and the
        support plane moved into that frame (by :attr:`rigid_pose`). ``plan_grasp`` plans a
        view there, so the same image gives the same plan wherever the camera stands."""
        pose = self.rigid_pose
        rot, shift = pose[:3, :3], pose[:3, 3]
        to_camera = np.eye(4)
        to_camera[:3, :3], to_camera[:3, 3] = rot.T, -rot.T @ shift
        return DepthView(self.depth, self.K, np.eye(4), moved_support(self.support, to_camera))

    def point_cloud(self) -> PointCloud:
        """The valid pixels as a world-frame :class:`PointCloud` carrying the camera position."""
        return PointCloud(self.world_points()[self.valid], camera=self.camera,
                          support=self.support)

    def to_npz(self, path: str | PathLike[str]) -> None:
        """Write the view as an ``.npz`` that :func:`load_depth` reads."""
        extra = {} if self.support is None else {"support": self.support}
        np.savez(path, depth=self.depth, K=self.K, camera_to_world=self.camera_to_world, **extra)


def _check_intrinsics(value: object, shape: tuple[int, int]) -> np.ndarray:
    K = np.array(value, dtype=float)
    if K.shape != (3, 3) or not np.isfinite(K).all():
        raise InputError(f"K must be a finite (3, 3) intrinsics matrix, got "
                         f"{'one with NaN/inf' if K.shape == (3, 3) else K.shape}")
    if not (K[0, 0] > 0 and K[1, 1] > 0) or K[1, 0] != 0 or not np.allclose(K[2], [0, 0, 1]):
        raise InputError("K must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0 "
                         f"(pixels); got {np.round(K, 4).tolist()}")
    h, w = shape
    cx, cy = K[0, 2], K[1, 2]
    off_x, off_y = abs(cx - (w - 1) / 2) / w, abs(cy - (h - 1) / 2) / h
    if max(off_x, off_y) > PRINCIPAL_POINT_TOLERANCE:
        raise InputError(
            f"the depth image's shape (H, W) = {shape} does not match its intrinsics: the "
            f"principal point (cx, cy) = ({cx:g}, {cy:g}) is not within "
            f"{PRINCIPAL_POINT_TOLERANCE:.0%} of the image centre ({(w - 1) / 2:g}, "
            f"{(h - 1) / 2:g}); is the image transposed, cropped or scaled?")
    return K


def _check_pose(value: object) -> np.ndarray:
    pose = np.array(value, dtype=float)
    if pose.shape != (4, 4) or not np.isfinite(pose).all():
        raise InputError(f"camera_to_world must be a finite (4, 4) matrix, got "
                         f"{'one with NaN/inf' if pose.shape == (4, 4) else pose.shape}")
    rot = pose[:3, :3]
    ortho = float(np.abs(rot.T @ rot - np.eye(3)).max())
    if not np.allclose(pose[3], [0, 0, 0, 1]) or ortho > RIGID_TOLERANCE \
            or np.linalg.det(rot) < 0:
        raise InputError(
            "camera_to_world must be a rigid transform (orthonormal rotation with determinant +1 "
            f"within {RIGID_TOLERANCE:g}, last row 0 0 0 1); got rotation error {ortho:.3g}, "
            f"determinant {np.linalg.det(rot):.4g}, last row {pose[3].tolist()}")
    return pose


def load_depth(path: str | PathLike[str]) -> DepthView:
    """Read a :class:`DepthView` from an ``.npz`` with arrays ``depth``, ``K`` and
    ``camera_to_world``, and optionally ``support`` (4,).

    Raises
    ------
    MeshError
        A missing or unreadable file, or a missing array.
    InputError
        Arrays that do not make a valid view (see :class:`DepthView`).
    """
    p = Path(path)
    if not p.is_file():
        raise MeshError(f"{p}: no such file")
    try:
        with np.load(p, allow_pickle=False) as data:
            arrays = {k: np.array(data[k]) for k in data.files}
    except Exception as exc:  # zipfile and numpy raise many types for corrupt files
        raise MeshError(f"{p}: cannot read it as a depth .npz: {exc}") from exc
    missing = [k for k in ("depth", "K", "camera_to_world") if k not in arrays]
    if missing:
        raise MeshError(f"{p}: missing array(s) {missing}; a depth view .npz holds depth (H, W) "
                        "metres, K (3, 3) and camera_to_world (4, 4)")
    try:
        return DepthView(arrays["depth"], arrays["K"], arrays["camera_to_world"],
                         arrays.get("support"))
    except InputError as exc:
        raise InputError(f"{p}: {exc}") from None
