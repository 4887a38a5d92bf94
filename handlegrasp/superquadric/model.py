"""The superquadric value type: 15 parameters, tapering and bending, pose.

Parameter order (docs/ARCHITECTURE.md, "Superquadric parameters"; Solina & Bajcsy 1990):
``a1, a2, a3, e1, e2, kx, ky, k, alpha, phi, theta, psi, px, py, pz``.

A canonical point ``q`` (on paper eq. 2's superellipsoid) is tapered along z, then bent along
z (:mod:`deform`), then rotated by ``Rz(phi) @ Ry(theta) @ Rz(psi)`` and translated by ``p``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.errors import InputError
from handlegrasp.superquadric.deform import bend, taper, unbend, untaper
from handlegrasp.superquadric.rotation import euler_zyz_to_matrix, matrix_to_euler_zyz
from handlegrasp.tolerances import ROTATION_ATOL

if TYPE_CHECKING:
    import trimesh

__all__ = [
    "Superquadric",
    "PARAM_NAMES",
    "E_MIN",
    "E_MAX",
    "TAPER_MAX",
    "MAX_BEND_ANGLE",
    "max_curvature",
]

PARAM_NAMES = (
    "a1", "a2", "a3", "e1", "e2", "kx", "ky", "k", "alpha",
    "phi", "theta", "psi", "px", "py", "pz",
)  # fmt: skip
E_MIN, E_MAX = 0.1, 1.9  # shape exponents: below 0.1 powers overflow, above 2 the solid pinches
TAPER_MAX = 1.0  # |kx|, |ky|: beyond 1 the cross-section turns inside out before z = +-a3
MAX_BEND_ANGLE = 2.5  # |k|*a3 (radians, half the total bend): the two ends stay apart
_RANGE_TOL = 1e-9  # slack on the range checks for values produced by clipping in float


def max_curvature(a1: float, a2: float, a3: float, kx: float, ky: float, alpha: float) -> float:
    """Largest |k| for which a part of these sizes and tapering does not fold over itself.

    Two limits: the bending centre stays outside the widest cross-section in the bending
    plane (``|k| * r_max <= 1``) and the bend half-angle ``|k|*a3`` stays <= MAX_BEND_ANGLE.
    """
    r_max = abs(a1 * (1.0 + abs(kx)) * np.cos(alpha)) + abs(a2 * (1.0 + abs(ky)) * np.sin(alpha))
    return float(min(1.0 / r_max, MAX_BEND_ANGLE / a3))


def _vec(value: object, n: int, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise InputError(f"{name} must have {n} numbers, got shape {arr.shape}")
    return arr


@dataclass(frozen=True, eq=False)
class Superquadric:
    """A deformable superquadric of 15 parameters (frozen; the array is read-only).

    Parameters
    ----------
    params : (15,) float
        ``a1, a2, a3, e1, e2, kx, ky, k, alpha, phi, theta, psi, px, py, pz``, with
        ``a > 0``, ``E_MIN <= e1, e2 <= E_MAX``, ``|kx|, |ky| <= TAPER_MAX`` and
        ``|k| <= max_curvature(...)`` (no fold-over).
    """

    params: np.ndarray

    def __post_init__(self) -> None:
        try:
            p = np.array(self.params, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InputError(f"superquadric params must be 15 numbers: {exc}") from None
        if p.shape != (15,):
            raise InputError(f"superquadric params must have shape (15,), got {p.shape}")
        if not np.all(np.isfinite(p)):
            bad = [PARAM_NAMES[i] for i in np.flatnonzero(~np.isfinite(p))]
            raise InputError(f"superquadric params must be finite; not finite: {bad}")
        a1, a2, a3, e1, e2, kx, ky, k, alpha = p[:9]
        if min(a1, a2, a3) <= 0.0:
            raise InputError(f"sizes a1, a2, a3 must be > 0, got {p[:3].tolist()}")
        for name, e in (("e1", e1), ("e2", e2)):
            if not E_MIN - _RANGE_TOL <= e <= E_MAX + _RANGE_TOL:
                raise InputError(f"{name} must be in [{E_MIN}, {E_MAX}], got {e}")
        for name, t in (("kx", kx), ("ky", ky)):
            if abs(t) > TAPER_MAX + _RANGE_TOL:
                raise InputError(f"{name} must be in [-{TAPER_MAX}, {TAPER_MAX}], got {t}")
        k_max = max_curvature(a1, a2, a3, kx, ky, alpha)
        if abs(k) > k_max * (1.0 + 1e-6):
            raise InputError(
                f"bending k={k:g} folds the part over itself; |k| must be <= {k_max:g} for "
                f"these sizes and tapering (bending centre outside the part, |k|*a3 <= "
                f"{MAX_BEND_ANGLE})"
            )
        p.setflags(write=False)
        object.__setattr__(self, "params", p)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_parts(
        cls,
        size: Sequence[float] = (1.0, 1.0, 1.0),
        shape: Sequence[float] = (1.0, 1.0),
        taper: Sequence[float] = (0.0, 0.0),
        bend: Sequence[float] = (0.0, 0.0),
        rotation: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0),
        position: Sequence[float] = (0.0, 0.0, 0.0),
    ) -> Superquadric:
        """Build from named groups.

        Parameters
        ----------
        size : (a1, a2, a3)
        shape : (e1, e2)
        taper : (kx, ky)
        bend : (k, alpha)
        rotation : (phi, theta, psi) ZYZ Euler angles, or a (3, 3) rotation matrix
        position : (px, py, pz)
        """
        rot = np.asarray(rotation, dtype=float)
        if rot.shape == (3, 3):
            if (not np.allclose(rot.T @ rot, np.eye(3), atol=ROTATION_ATOL)
                    or np.linalg.det(rot) < 0):
                raise InputError("rotation matrix must be orthonormal with determinant +1")
            rot = np.array(matrix_to_euler_zyz(rot))
        params = np.concatenate(
            [
                _vec(size, 3, "size"),
                _vec(shape, 2, "shape"),
                _vec(taper, 2, "taper"),
                _vec(bend, 2, "bend"),
                _vec(rot, 3, "rotation"),
                _vec(position, 3, "position"),
            ]
        )
        return cls(params)

    def replace(self, **groups: object) -> Superquadric:
        """Copy with some groups changed (keywords of :meth:`from_parts`)."""
        current = {
            "size": self.size,
            "shape": self.shape,
            "taper": self.taper,
            "bend": self.bend,
            "rotation": self.euler,
            "position": self.position,
        }
        unknown = set(groups) - set(current)
        if unknown:
            raise InputError(f"unknown groups {sorted(unknown)}; valid: {sorted(current)}")
        current.update(groups)
        return Superquadric.from_parts(**current)  # type: ignore[arg-type]

    # ------------------------------------------------------------------ named views
    @property
    def size(self) -> np.ndarray:
        """(3,) float: a1, a2, a3."""
        return self.params[0:3]

    @property
    def shape(self) -> np.ndarray:
        """(2,) float: e1 (profile along z), e2 (cross-section)."""
        return self.params[3:5]

    @property
    def taper(self) -> np.ndarray:
        """(2,) float: kx, ky."""
        return self.params[5:7]

    @property
    def bend(self) -> np.ndarray:
        """(2,) float: curvature k and bending-plane angle alpha."""
        return self.params[7:9]

    @property
    def euler(self) -> np.ndarray:
        """(3,) float: phi, theta, psi (ZYZ)."""
        return self.params[9:12]

    @property
    def position(self) -> np.ndarray:
        """(3,) float: px, py, pz."""
        return self.params[12:15]

    @cached_property
    def rotation_matrix(self) -> np.ndarray:
        """(3, 3) float: ``Rz(phi) @ Ry(theta) @ Rz(psi)``; columns are the local axes."""
        r = euler_zyz_to_matrix(*self.euler)
        r.setflags(write=False)
        return r

    @property
    def transform(self) -> np.ndarray:
        """(4, 4) float: homogeneous pose, local (deformed) frame -> world."""
        t = np.eye(4)
        t[:3, :3] = self.rotation_matrix
        t[:3, 3] = self.position
        return t

    # ------------------------------------------------------------------ geometry
    def deform(self, canonical: np.ndarray) -> np.ndarray:
        """Taper then bend canonical points, (n, 3) -> (n, 3), still in the local frame."""
        _, _, a3 = self.size
        k, alpha = self.bend
        return bend(taper(_points(canonical), a3, *self.taper), k, alpha)

    def undeform(self, local: np.ndarray) -> np.ndarray:
        """Unbend then untaper local points (closed form), (n, 3) -> (n, 3)."""
        _, _, a3 = self.size
        k, alpha = self.bend
        return untaper(unbend(_points(local), k, alpha), a3, *self.taper)

    def to_world(self, canonical: np.ndarray) -> np.ndarray:
        """Canonical points -> deformed -> world, (n, 3) -> (n, 3)."""
        return self.deform(canonical) @ self.rotation_matrix.T + self.position

    def to_canonical(self, world: np.ndarray) -> np.ndarray:
        """World points -> local -> undeformed canonical frame, (n, 3) -> (n, 3)."""
        local = (_points(world) - self.position) @ self.rotation_matrix
        return self.undeform(local)

    def inside_outside(self, points: np.ndarray) -> np.ndarray:
        """Paper eq. (2) at world points, deformations undone: 1 on the surface, < 1 inside.

        Parameters
        ----------
        points : (n, 3) float

        Returns
        -------
        (n,) float (may be ``inf`` very far out)
        """
        q = np.abs(self.to_canonical(points))
        a1, a2, a3 = self.size
        e1, e2 = self.shape
        with np.errstate(over="ignore"):
            xy = (q[:, 0] / a1) ** (2.0 / e2) + (q[:, 1] / a2) ** (2.0 / e2)
            return xy ** (e2 / e1) + (q[:, 2] / a3) ** (2.0 / e1)

    def sample_surface(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """``n`` points spread evenly over the surface area, (n, 3) float, world frame."""
        from handlegrasp.superquadric.sampling import sample_surface

        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise InputError(f"n must be a non-negative int, got {n!r}")
        return sample_surface(self, int(n), np.random.default_rng(rng))

    def to_mesh(self, resolution: int = 32) -> trimesh.Trimesh:
        """Watertight triangle mesh; vertices on the surface (see :mod:`mesh`)."""
        from handlegrasp.superquadric.mesh import to_mesh

        return to_mesh(self, resolution)

    @property
    def shape_class(self) -> str:
        """Name of the nearest of the paper's 7 representative shapes (see :mod:`shapes`)."""
        from handlegrasp.superquadric.shapes import shape_class

        return shape_class(self)

    # ------------------------------------------------------------------ rigid motions
    def transformed(self, matrix: np.ndarray) -> Superquadric:
        """The same solid moved by a rigid (4, 4) homogeneous transform (world -> world')."""
        m = np.asarray(matrix, dtype=float)
        if m.shape != (4, 4):
            raise InputError(f"transform must be (4, 4), got {m.shape}")
        rot = m[:3, :3]
        if not np.allclose(rot.T @ rot, np.eye(3), atol=ROTATION_ATOL) or np.linalg.det(rot) < 0:
            raise InputError("transform must be rigid: orthonormal rotation with det +1")
        return self.replace(
            rotation=rot @ self.rotation_matrix, position=rot @ self.position + m[:3, 3]
        )

    def scaled(self, factor: float) -> Superquadric:
        """The solid scaled uniformly about the world origin by ``factor`` > 0."""
        if not np.isfinite(factor) or factor <= 0:
            raise InputError(f"scale factor must be finite and > 0, got {factor}")
        k, alpha = self.bend
        return self.replace(
            size=self.size * factor, bend=(k / factor, alpha), position=self.position * factor
        )

    def __repr__(self) -> str:
        body = ", ".join(f"{n}={v:.4g}" for n, v in zip(PARAM_NAMES, self.params, strict=True))
        return f"Superquadric({body})"


def _points(points: np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"points must have shape (n, 3), got {p.shape}")
    return p
