"""Point clouds: the :class:`PointCloud` value type, normal estimation and point-cloud files.

A point cloud is what a depth camera sees of an object: points on the side facing the camera,
optionally with normals and the camera's position, in the same coordinates as the points.
:func:`handlegrasp.plan_grasp` accepts one and plans on the surface reconstructed from it
(:mod:`handlegrasp.view_surface`).

Files (:func:`load_point_cloud`): a PLY with vertices and no faces, ``.xyz`` (whitespace
separated, ``x y z`` or ``x y z nx ny nz`` per line, ``#`` comments) and ``.npy`` ((N, 3) or
(N, 6) float arrays: points, or points and normals).
"""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from handlegrasp.errors import InputError, MeshError, choices
from handlegrasp.support import check_support, moved_support

__all__ = ["PointCloud", "estimate_normals", "load_point_cloud", "is_point_cloud_file",
           "MIN_POINTS", "NORMAL_NEIGHBOURS", "POINT_CLOUD_FORMATS"]

#: Fewest points a grasp is planned from: the reconstructed surface must still hold several
#: parts of a few triangles each, and the normal estimate needs NORMAL_NEIGHBOURS of them.
MIN_POINTS = 64
#: Neighbours of each point whose covariance gives its normal (PCA of the k nearest).
NORMAL_NEIGHBOURS = 16
#: Normals given with a cloud must be unit vectors within this tolerance.
UNIT_TOLERANCE = 1e-3
POINT_CLOUD_FORMATS: tuple[str, ...] = ("ply", "xyz", "npy")


def _finite_array(value: object, shape: tuple[int | None, ...], name: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of numbers: {exc}") from None
    if arr.ndim != len(shape) or any(s is not None and s != a
                                     for s, a in zip(shape, arr.shape, strict=True)):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) \
            + ("," if len(shape) == 1 else "") + ")"
        raise InputError(f"{name} must have shape {want}, got {arr.shape}")
    finite = np.isfinite(arr).all(axis=tuple(range(1, arr.ndim)))
    if not finite.all():
        first = int(np.flatnonzero(~finite)[0])
        raise InputError(f"{name} must be finite: {int((~finite).sum()):,} of {len(arr):,} rows "
                         f"hold NaN or inf, the first is row {first}")
    return arr


@dataclass(frozen=True)
class PointCloud:
    """Points seen by one depth camera, with optional normals and camera position.

    Attributes
    ----------
    points : (N, 3) float
        The points, N >= :data:`MIN_POINTS`, all finite.
    normals : (N, 3) float or None
        Unit normals pointing out of the object (towards the camera where it is known); None:
        estimate them with :meth:`with_normals`.
    camera : (3,) float or None
        The camera's position in the points' coordinates; None: unknown (the surface
        reconstruction then takes it at the origin, as depth sensors give clouds in their own
        frame).
    support : (4,) float or None
        The plane the object rests on, ``(a, b, c, d)`` in the points' coordinates
        (:mod:`handlegrasp.support`: the object where ``(a, b, c) . x + d > 0``); the parts'
        fits keep from under it. None: unknown.
    """

    points: np.ndarray
    normals: np.ndarray | None = None
    camera: np.ndarray | None = None
    support: np.ndarray | None = None

    def __post_init__(self) -> None:
        points = _finite_array(self.points, (None, 3), "points")
        if len(points) == 0:
            raise InputError("the point cloud is empty; at least "
                             f"{MIN_POINTS} points are needed to plan a grasp")
        if len(points) < MIN_POINTS:
            raise InputError(f"the point cloud has {len(points)} points, fewer than the "
                             f"{MIN_POINTS} a grasp is planned from")
        if not np.ptp(points, axis=0).max() > 0:
            raise InputError(f"all {len(points)} points of the cloud are the same point")
        points.setflags(write=False)
        object.__setattr__(self, "points", points)
        if self.normals is not None:
            normals = _finite_array(self.normals, (len(points), 3), "normals")
            length = np.linalg.norm(normals, axis=1)
            if np.abs(length - 1.0).max() > UNIT_TOLERANCE:
                raise InputError(f"normals must be unit vectors (length 1 +- {UNIT_TOLERANCE:g}); "
                                 f"their lengths span {length.min():.3g}..{length.max():.3g}")
            normals = normals / length[:, None]
            normals.setflags(write=False)
            object.__setattr__(self, "normals", normals)
        if self.camera is not None:
            camera = _finite_array(self.camera, (3,), "camera")
            camera.setflags(write=False)
            object.__setattr__(self, "camera", camera)
        object.__setattr__(self, "support", check_support(self.support))

    def __len__(self) -> int:
        return len(self.points)

    @property
    def viewpoint(self) -> np.ndarray:
        """(3,) float: the camera's position, the origin when it is not known."""
        return np.zeros(3) if self.camera is None else np.array(self.camera)

    def with_normals(self, k: int = NORMAL_NEIGHBOURS) -> PointCloud:
        """This cloud with normals: its own, else :func:`estimate_normals` towards the camera."""
        if self.normals is not None:
            return self
        return PointCloud(self.points, estimate_normals(self.points, self.viewpoint, k),
                          self.camera, self.support)

    def transformed(self, matrix: np.ndarray) -> PointCloud:
        """The cloud (points, normals, camera and support) moved by a rigid (4, 4)
        transform."""
        m = np.asarray(matrix, dtype=float)
        rot, shift = m[:3, :3], m[:3, 3]
        support = moved_support(self.support, m)
        return PointCloud(self.points @ rot.T + shift,
                          None if self.normals is None else self.normals @ rot.T,
                          None if self.camera is None else rot @ self.camera + shift, support)


def estimate_normals(points: np.ndarray, viewpoint: np.ndarray,
                     k: int = NORMAL_NEIGHBOURS) -> np.ndarray:
    """Unit normals by PCA over each point's ``k`` nearest neighbours, turned to the viewpoint.

    Parameters
    ----------
    points : (N, 3) float
    viewpoint : (3,) float
        Each normal is flipped to have a non-negative dot product with ``viewpoint - point``.
    k : int
        Neighbours per point (the point itself included), at most N.

    Returns
    -------
    (N, 3) float
        The eigenvector of the smallest eigenvalue of each neighbourhood's covariance.
    """
    from scipy.spatial import cKDTree

    pts = np.asarray(points, dtype=float)
    k = int(min(k, len(pts)))
    if k < 3:
        raise InputError(f"normal estimation needs at least 3 neighbours, got k={k}")
    _, idx = cKDTree(pts).query(pts, k=k)
    nbrs = pts[idx]                                   # (N, k, 3)
    centred = nbrs - nbrs.mean(axis=1, keepdims=True)
    cov = np.einsum("nki,nkj->nij", centred, centred)
    _, vecs = np.linalg.eigh(cov)                     # ascending eigenvalues
    normals = vecs[:, :, 0]
    towards = np.asarray(viewpoint, dtype=float) - pts
    flip = np.einsum("ij,ij->i", normals, towards) < 0
    normals[flip] *= -1.0
    return normals


def is_point_cloud_file(path: str | PathLike[str]) -> bool:
    """Whether ``path`` names a point-cloud file: ``.xyz``, ``.npy``, or a PLY declaring
    vertices and no faces (read from its header only)."""
    p = Path(path)
    ext = p.suffix.lower().lstrip(".")
    if ext in ("xyz", "npy"):
        return True
    if ext != "ply" or not p.is_file():
        return False
    from handlegrasp.mesh import ply_face_count

    return ply_face_count(p) == 0


def load_point_cloud(path: str | PathLike[str], camera: Any = None) -> PointCloud:
    """Read a point cloud from a PLY (vertices, no faces), ``.xyz`` or ``.npy`` file.

    Parameters
    ----------
    path
        The file; ``.xyz`` and ``.npy`` hold (N, 3) points or (N, 6) points and normals.
    camera
        Optional (3,) camera position in the file's coordinates.

    Raises
    ------
    MeshError
        A missing or unreadable file, an unknown format, or rows that are not 3 or 6 numbers.
    InputError
        The points themselves are unusable (empty, NaN/inf, too few; see :class:`PointCloud`).
    """
    p = Path(path)
    ext = p.suffix.lower().lstrip(".")
    if ext not in POINT_CLOUD_FORMATS:
        raise MeshError(f"{p}: unknown point-cloud format {p.suffix or '(no extension)'!r}; "
                        f"valid formats are {choices(POINT_CLOUD_FORMATS)}")
    if not p.is_file():
        raise MeshError(f"{p}: no such file")
    from handlegrasp.mesh import MAX_BYTES

    if p.stat().st_size > MAX_BYTES:
        raise MeshError(f"{p}: the file has {p.stat().st_size:,} bytes, more than the limit of "
                        f"{MAX_BYTES:,} bytes")
    try:
        if ext == "npy":
            data = np.load(p, allow_pickle=False)
        elif ext == "xyz":
            data = np.loadtxt(p, dtype=float, comments="#", ndmin=2)
        else:
            import trimesh

            loaded = trimesh.load(p, file_type="ply", process=False)
            data = np.asarray(loaded.vertices, dtype=float)
    except Exception as exc:  # numpy and trimesh raise many types for corrupt files
        raise MeshError(f"{p}: cannot read it as {ext.upper()}: {exc}") from exc
    data = np.asarray(data)
    if data.size == 0:
        raise MeshError(f"{p}: the file holds no points")
    if data.ndim != 2 or data.shape[1] not in (3, 6):
        raise MeshError(f"{p}: expected (N, 3) points or (N, 6) points and normals, "
                        f"got an array of shape {data.shape}")
    try:
        return PointCloud(data[:, :3], data[:, 3:] if data.shape[1] == 6 else None, camera)
    except InputError as exc:
        raise MeshError(f"{p}: {exc}") from None
