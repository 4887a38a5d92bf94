"""The object-centred frame of paper III.A, from exact central moments.

The origin is the centroid and the rotation's columns are the eigenvectors of the central
second-moment matrix ``M = E[(X - t)(X - t)^T]`` (paper eq. 1), largest eigenvalue first. The
moments are exact integrals over the shape, not a plain vertex average (which would depend on
how the mesh is tessellated):

- **volume** moments for a closed (watertight, positive-volume) mesh, integrated over the
  tetrahedra the faces make with the centroid;
- **surface** (area-weighted) moments otherwise, integrated over the triangles.

Each axis's sign is fixed so the third moment along it is positive, and the frame is made
right-handed (the least significant axis gives way), so a given shape always gets the same frame
wherever it is placed. Where two or three eigenvalues tie (a cylinder, a cube, a sphere), the
axes inside the tied subspace are chosen where the cubic moment is largest; when that vanishes
too the shape is symmetric there and any choice is equivalent (``ties`` says which axes tied).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from handlegrasp.errors import InputError
from handlegrasp.tolerances import DIVISION_FLOOR, ROTATION_ATOL

__all__ = ["ObjectFrame", "normalised", "EIGEN_TIE_RTOL", "SKEW_RTOL"]

# Relative gap between eigenvalues below which they count as tied.
EIGEN_TIE_RTOL = 1e-3
# Third moment (relative to variance**1.5) below which a direction counts as unskewed.
SKEW_RTOL = 1e-6


@dataclass(frozen=True)
class ObjectFrame:
    """A rigid object-centred frame.

    Attributes
    ----------
    origin : (3,) float
        The centroid, in world coordinates.
    rotation : (3, 3) float
        Columns are the frame's axes in world coordinates (a proper rotation).
    eigenvalues : (3,) float
        Variances along the axes, descending.
    method : str
        ``"volume"`` or ``"surface"``: which moments were integrated.
    ties : tuple of tuple of int
        Groups of axes whose eigenvalues tied.
    """

    origin: np.ndarray
    rotation: np.ndarray
    eigenvalues: np.ndarray = field(default_factory=lambda: np.ones(3))
    method: str = "surface"
    ties: tuple[tuple[int, ...], ...] = ()

    def __post_init__(self) -> None:
        origin = np.asarray(self.origin, dtype=float)
        rotation = np.asarray(self.rotation, dtype=float)
        if origin.shape != (3,) or not np.isfinite(origin).all():
            raise InputError(f"origin must be a finite (3,) array, got shape {origin.shape}")
        if rotation.shape != (3, 3) or not np.isfinite(rotation).all():
            raise InputError(f"rotation must be a finite (3, 3) array, got shape {rotation.shape}")
        orthonormal = np.allclose(rotation.T @ rotation, np.eye(3), atol=ROTATION_ATOL)
        if not orthonormal or np.linalg.det(rotation) < 0:
            raise InputError("rotation must be a proper rotation matrix (orthonormal, det +1)")
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "rotation", rotation)
        object.__setattr__(self, "eigenvalues", np.asarray(self.eigenvalues, dtype=float))

    @classmethod
    def from_mesh(cls, mesh: trimesh.Trimesh) -> ObjectFrame:
        """The frame of a triangle mesh (volume moments when it is closed, else surface)."""
        vertices = np.asarray(mesh.vertices, dtype=float)
        tri = vertices[np.asarray(mesh.faces)]
        closed = bool(mesh.is_watertight) and float(mesh.volume) > 0
        return cls._from_simplices(tri, "volume" if closed else "surface")

    @classmethod
    def from_points(cls, points: np.ndarray, weights: np.ndarray | None = None) -> ObjectFrame:
        """The frame of a (weighted) point set, (n, 3) float with optional (n,) weights."""
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 4 or not np.isfinite(pts).all():
            raise InputError(f"points must be a finite (n, 3) array with n >= 4, got {pts.shape}")
        w = np.ones(len(pts)) if weights is None else np.asarray(weights, dtype=float)
        if w.shape != (len(pts),) or (w < 0).any() or w.sum() <= 0:
            raise InputError("weights must be (n,) non-negative with a positive sum")
        w = w / w.sum()
        origin = w @ pts
        c = pts - origin
        second = (c * w[:, None]).T @ c

        def cubic(d: np.ndarray) -> np.ndarray:
            return ((c @ d.T) ** 3 * w[:, None]).sum(axis=0)

        return cls._from_moments(origin, second, cubic, "points")

    @classmethod
    def _from_simplices(cls, tri: np.ndarray, method: str) -> ObjectFrame:
        if method == "volume":
            apex = tri.reshape(-1, 3).mean(axis=0)
            w = np.einsum("ij,ij->i", tri[:, 0] - apex,
                          np.cross(tri[:, 1] - apex, tri[:, 2] - apex))
            origin = (w @ (tri.sum(axis=1) + apex)) / (4 * w.sum())
            c = tri - origin  # tetrahedra (0, a, b, c) after centring
            denom_second, denom_third = 20.0, 20.0
        else:
            w = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
            origin = (w @ tri.sum(axis=1)) / (3 * w.sum())
            c = tri - origin
            denom_second, denom_third = 12.0, 10.0
        total = w.sum()
        if not total > 0:
            raise InputError("the shape has zero area or volume; no frame can be computed")
        w = w / total
        s = c.sum(axis=1)
        second = (np.einsum("f,fvi,fvj->ij", w, c, c)
                  + np.einsum("f,fi,fj->ij", w, s, s)) / denom_second

        # The cubic moment along d is a cubic form in d: T[i,j,k] d_i d_j d_k. With u_v = c_v . d,
        # h3 = (p1^3 + 3 p1 p2 + 2 p3) / 6 (complete homogeneous polynomial of the u_v), so T is
        # summed once over the faces and any number of directions cost 27 products each.
        t = (np.einsum("f,fi,fj,fk->ijk", w, s, s, s)
             + 3 * np.einsum("f,fi,fvj,fvk->ijk", w, s, c, c)
             + 2 * np.einsum("f,fvi,fvj,fvk->ijk", w, c, c, c)) / (6.0 * denom_third)

        def cubic(d: np.ndarray) -> np.ndarray:
            return np.einsum("ijk,ni,nj,nk->n", t, d, d, d)

        return cls._from_moments(origin, second, cubic, method)

    @classmethod
    def _from_moments(cls, origin, second, cubic, method: str) -> ObjectFrame:  # type: ignore[no-untyped-def]
        values, vectors = np.linalg.eigh(second)
        order = np.argsort(values)[::-1]
        values, vectors = values[order], vectors[:, order]
        scale = max(values[0], DIVISION_FLOOR)
        groups = _tie_groups(values / scale)
        axes = vectors.copy()
        for group in groups:
            if len(group) > 1:
                sub = vectors[:, list(group)]
                axes[:, list(group)] = _resolve_tie(sub, cubic, SKEW_RTOL * scale**1.5)
        skew_tol = SKEW_RTOL * scale**1.5
        third = cubic(axes.T)
        signed = np.where(third < -skew_tol, -1.0, 1.0)
        axes = axes * signed
        if np.linalg.det(axes) < 0:
            # flip the axis with the least decisive skew so the frame is right-handed
            weakest = int(np.argmin(np.abs(third)))
            axes[:, weakest] *= -1
        ties = tuple(tuple(g) for g in groups if len(g) > 1)
        return cls(origin=origin, rotation=axes, eigenvalues=values, method=method, ties=ties)

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """World (n, 3) points to frame coordinates (n, 3)."""
        return (_points(points) - self.origin) @ self.rotation

    def to_world(self, points: np.ndarray) -> np.ndarray:
        """Frame (n, 3) points to world coordinates (n, 3)."""
        return _points(points) @ self.rotation.T + self.origin

    def directions_to_local(self, vectors: np.ndarray) -> np.ndarray:
        """World (n, 3) directions (normals) to frame coordinates: rotation only."""
        return _points(vectors) @ self.rotation

    def directions_to_world(self, vectors: np.ndarray) -> np.ndarray:
        """Frame (n, 3) directions to world coordinates: rotation only."""
        return _points(vectors) @ self.rotation.T

    def transformed(self, matrix: np.ndarray) -> ObjectFrame:
        """The same frame after the rigid (4, 4) motion ``x -> R x + t`` of the world."""
        m = np.asarray(matrix, dtype=float)
        return ObjectFrame(m[:3, :3] @ self.origin + m[:3, 3], m[:3, :3] @ self.rotation,
                           self.eigenvalues, self.method, self.ties)

    @property
    def matrix(self) -> np.ndarray:
        """(4, 4) homogeneous transform T taking frame coordinates to world coordinates."""
        T = np.eye(4)
        T[:3, :3] = self.rotation
        T[:3, 3] = self.origin
        return T

    def to_dict(self) -> dict[str, object]:
        return {
            "origin": self.origin.tolist(),
            "rotation": self.rotation.tolist(),
            "eigenvalues": self.eigenvalues.tolist(),
            "method": self.method,
            "ties": [list(g) for g in self.ties],
        }


def normalised(mesh: trimesh.Trimesh) -> tuple[ObjectFrame, float, trimesh.Trimesh]:
    """The mesh in its object frame, scaled to a unit bounding-box diagonal.

    Everything of the analysis runs on this copy, so where the object lies, how it is turned
    and how large it is never reach the segmentation, the fit or the network.

    Returns
    -------
    frame : ObjectFrame
    size : float
        The bounding-box diagonal in the frame, in the mesh's units.
    unit : trimesh.Trimesh
        Same faces; vertices ``frame.to_local(v) / size``.
    """
    frame = ObjectFrame.from_mesh(mesh)
    local = frame.to_local(mesh.vertices)
    size = float(np.linalg.norm(np.ptp(local, axis=0)))
    return frame, size, trimesh.Trimesh(local / size, mesh.faces, process=False)


def _points(points: np.ndarray) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise InputError(f"expected an (n, 3) array, got shape {pts.shape}")
    return pts


def _tie_groups(values: np.ndarray) -> list[list[int]]:
    groups = [[0]]
    for i in range(1, 3):
        if values[i - 1] - values[i] <= EIGEN_TIE_RTOL * max(values[0], DIVISION_FLOOR):
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


def _resolve_tie(sub: np.ndarray, cubic, tol: float) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Axes spanning the tied subspace ``sub`` (3, m).

    They are led by the direction of largest cubic moment.
    """
    m = sub.shape[1]
    if m == 3:
        dirs = _fibonacci_sphere(2000)
    else:
        t = np.linspace(0, 2 * np.pi, 720, endpoint=False)
        dirs = np.stack([np.cos(t), np.sin(t)], axis=1)
    world = dirs @ sub.T
    values = cubic(world)
    if values.max() <= tol:
        return sub  # symmetric within the subspace: every choice is equivalent
    first = world[int(np.argmax(values))]
    first /= np.linalg.norm(first)
    if m == 2:
        second = np.cross(np.cross(sub[:, 0], sub[:, 1]), first)
        return np.stack([first, second / np.linalg.norm(second)], axis=1)
    rest = sub - np.outer(first, first @ sub)
    u, _, _ = np.linalg.svd(rest)
    return np.concatenate([first[:, None], _resolve_tie(u[:, :2], cubic, tol)], axis=1)


def _fibonacci_sphere(n: int) -> np.ndarray:
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = np.pi * (1 + 5**0.5) * i
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], axis=1)
