"""Rotations of the superquadric model: ZYZ Euler angles and small-rotation updates.

The pose convention is pinned in docs/ARCHITECTURE.md, "Superquadric parameters":
``R = Rz(phi) @ Ry(theta) @ Rz(psi)``, and a canonical point ``q`` goes to the world as
``R @ q + p``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["euler_zyz_to_matrix", "matrix_to_euler_zyz", "rotvec_to_matrix"]

_GIMBAL_EPS = 1e-9  # |sin(theta)| below this is treated as gimbal lock (theta = 0 or pi)


def euler_zyz_to_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """Rotation matrix ``Rz(phi) @ Ry(theta) @ Rz(psi)``.

    Returns
    -------
    (3, 3) float
    """
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    rz1 = np.array([[cf, -sf, 0.0], [sf, cf, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]])
    rz2 = np.array([[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]])
    return rz1 @ ry @ rz2


def matrix_to_euler_zyz(rotation: np.ndarray) -> tuple[float, float, float]:
    """ZYZ Euler angles ``(phi, theta, psi)`` of a rotation matrix, theta in [0, pi].

    At gimbal lock (theta = 0 or pi) psi is set to 0 and phi carries the whole turn.
    """
    r = np.asarray(rotation, dtype=float)
    theta = float(np.arccos(np.clip(r[2, 2], -1.0, 1.0)))
    st = np.hypot(r[0, 2], r[1, 2])
    if st > _GIMBAL_EPS:
        phi = float(np.arctan2(r[1, 2], r[0, 2]))
        psi = float(np.arctan2(r[2, 1], -r[2, 0]))
    else:
        phi = float(np.arctan2(-r[0, 1], r[1, 1]))
        psi = 0.0
    return phi, theta, psi


def rotvec_to_matrix(rotvec: np.ndarray) -> np.ndarray:
    """Rodrigues' formula for a batch of rotation vectors.

    Parameters
    ----------
    rotvec : (..., 3) float
        Axis times angle (radians).

    Returns
    -------
    (..., 3, 3) float
    """
    w = np.asarray(rotvec, dtype=float)
    angle = np.linalg.norm(w, axis=-1)[..., None, None]
    k = np.zeros(w.shape[:-1] + (3, 3))
    k[..., 0, 1], k[..., 0, 2] = -w[..., 2], w[..., 1]
    k[..., 1, 0], k[..., 1, 2] = w[..., 2], -w[..., 0]
    k[..., 2, 0], k[..., 2, 1] = -w[..., 1], w[..., 0]
    small = angle < 1e-8
    safe = np.where(small, 1.0, angle)
    s = np.where(small, 1.0 - angle**2 / 6.0, np.sin(safe) / safe)
    c = np.where(small, 0.5 - angle**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    return np.eye(3) + s * k + c * (k @ k)
