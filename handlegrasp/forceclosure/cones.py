"""Friction cones: validation of contact input and the edges of an inscribed polyhedral cone.

Conventions (docs/ARCHITECTURE.md, "Units and frames"): normals point OUT of the object, a
contact force pushes along ``-normal`` and lies inside the Coulomb cone of half-angle
``atan(mu)``. The cone is replaced by an inscribed pyramid of ``edges`` sides whose edges lie ON
the Coulomb cone, so every force the pyramid allows is also allowed by the true cone: a grasp
that is force-closure with the pyramid is force-closure with the true cone (the linearisation is
conservative).
"""

from __future__ import annotations

import functools

import numpy as np

from handlegrasp.errors import InputError
from handlegrasp.grasp import check_contacts as _check_contacts

__all__ = ["MIN_EDGES", "check_contacts", "check_mu", "check_edges", "tangent_frames", "cross",
           "friction_cone"]

#: fewest pyramid sides accepted: three would be a very poor inscribed cone, and the sufficient
#: test's search over the n-th cone assumes a closed fan of at least this many edges.
MIN_EDGES = 3


def check_mu(mu: float) -> float:
    """Return ``mu`` as a float; raise :class:`InputError` unless it is finite and > 0."""
    try:
        value = float(mu)
    except (TypeError, ValueError) as exc:
        raise InputError(f"mu must be a positive number, got {mu!r}") from exc
    if not np.isfinite(value) or value <= 0.0:
        raise InputError(f"mu must be finite and > 0 (a friction coefficient), got {mu!r}")
    return value


def check_edges(edges: int) -> int:
    """Return ``edges`` as an int; raise :class:`InputError` unless it is an integer >= 3."""
    if isinstance(edges, bool) or not isinstance(edges, (int, np.integer)):
        raise InputError(f"edges must be an integer >= {MIN_EDGES}, got {edges!r}")
    if edges < MIN_EDGES:
        raise InputError(f"edges must be an integer >= {MIN_EDGES}, got {edges}")
    return int(edges)


def check_contacts(points: object, normals: object, *, name: str = "points",
                   min_count: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Validate contact points and normals (:func:`handlegrasp.grasp.check_contacts`).

    Parameters
    ----------
    points : (n, 3) float
        Contact positions.
    normals : (n, 3) float
        Outward surface normals at the contacts; any non-zero length, normalised here.
    name : str
        How the points are called in error messages ("points", "cand_points"...).
    min_count : int
        Fewest contacts accepted.

    Returns
    -------
    points : (n, 3) float
    normals : (n, 3) float, unit length

    Raises
    ------
    InputError
        Wrong shapes, mismatched counts, non-finite values, zero normals, too few contacts.
    """
    return _check_contacts(points, normals, name=name, min_count=min_count)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (..., 3) arrays (broadcasting); faster than ``np.cross``."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents per unit normal, forming a right-handed frame ``(t1, t2, n)``.

    Branch-free and continuous except across ``n_z = 0``'s sign change (Duff et al., "Building
    an orthonormal basis, revisited", JCGT 2017).

    Parameters
    ----------
    normals : (n, 3) float, unit length

    Returns
    -------
    t1, t2 : (n, 3) float
    """
    n = np.asarray(normals, dtype=float)
    x, y, z = n[..., 0], n[..., 1], n[..., 2]
    sign = np.where(z >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + z)
    b = x * y * a
    t1 = np.stack([1.0 + sign * x * x * a, sign * b, -sign * x], axis=-1)
    t2 = np.stack([b, sign + y * y * a, -y], axis=-1)
    return t1, t2


def friction_cone(normals: object, mu: float, edges: int = 8) -> np.ndarray:
    """Unit edge forces of the inscribed friction pyramid at each contact.

    Edge ``j`` of contact ``i`` is ``(-n_i + mu (cos a_j t1_i + sin a_j t2_i)) / sqrt(1 + mu^2)``
    with ``a_j = 2 pi j / edges``: it pushes into the object and makes the angle ``atan(mu)``
    with ``-n_i``, so it lies on the Coulomb cone.

    Parameters
    ----------
    normals : (n, 3) float
        Outward normals (normalised here).
    mu : float
        Friction coefficient, > 0.
    edges : int
        Sides of the pyramid, >= 3.

    Returns
    -------
    (n, edges, 3) float
        Unit forces.
    """
    mu = check_mu(mu)
    edges = check_edges(edges)
    nrm = np.asarray(normals, dtype=float)
    if nrm.ndim == 1:
        nrm = nrm[None, :]
    _, nrm = check_contacts(np.zeros_like(nrm), nrm, name="normals")
    return _cone_edges(nrm, mu, edges)


def _cone_edges(nrm: np.ndarray, mu: float, edges: int) -> np.ndarray:
    """:func:`friction_cone` without validation: (n, 3) unit normals -> (n, edges, 3)."""
    t1, t2 = tangent_frames(nrm)
    cs = _circle(edges) * (mu / np.sqrt(1.0 + mu * mu))  # (e, 2)
    f = cs[:, 0, None] * t1[:, None, :] + cs[:, 1, None] * t2[:, None, :]
    f -= nrm[:, None, :] * (1.0 / np.sqrt(1.0 + mu * mu))
    return f


@functools.lru_cache(maxsize=32)
def _circle(edges: int) -> np.ndarray:
    """(edges, 2) float: ``(cos a_j, sin a_j)``, ``a_j = 2 pi j / edges`` (read-only)."""
    angle = 2.0 * np.pi * np.arange(edges) / edges
    out = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    out.flags.writeable = False
    return out
