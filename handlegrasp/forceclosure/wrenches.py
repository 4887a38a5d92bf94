"""Primitive contact wrenches as Plücker lines, unit-free.

A force ``f`` applied at ``p`` is the line ``(f, (p - c) x f)`` (Plücker coordinates: direction
and moment about the reference point ``c``). The moment is divided by a characteristic length
``L`` so that both halves of the wrench are forces and nothing depends on the mesh's units:

* ``c`` (``center``): the object's centroid when known; by default the mean of the contacts.
* ``L`` (``scale``): by default the largest distance of a contact from ``c`` (the grasp's
  radius), so that moments are at most as large as the unit forces that make them.

Force-closure itself does not depend on ``c`` or ``L``: changing either maps every wrench by the
same invertible linear map ``(f, m) -> (f, (m - d x f) * L / L')``, and an invertible linear map
preserves "positively spans R^6". The Ferrari-Canny epsilon and the task-wrench quality do
depend on them, which is why they are explicit arguments.
"""

from __future__ import annotations

import numpy as np

from handlegrasp.errors import InputError

from .batched import small_matmul
from .cones import _circle, check_contacts, check_edges, check_mu, cross, tangent_frames

__all__ = ["reference", "contact_wrenches", "edge_wrenches", "edge_wrench_columns",
           "edge_coefficients", "contact_maps", "wrench_maps"]

#: a characteristic length below this (all contacts at the centre) falls back to 1.
_SCALE_EPS = 1e-12


def reference(points: np.ndarray, center: object = None,
              scale: float | None = None) -> tuple[np.ndarray, float]:
    """The reference point ``c`` and characteristic length ``L`` of a set of contacts.

    Parameters
    ----------
    points : (n, 3) float
    center : (3,) float or None
        Reference point for moments; None means ``points.mean(axis=0)``.
    scale : float or None
        Characteristic length; None means ``max |p_i - c|`` (1 if that is zero).

    Returns
    -------
    center : (3,) float
    scale : float
    """
    pts = np.asarray(points, dtype=float)
    if center is None:
        c = pts.mean(axis=0)
    else:
        c = np.asarray(center, dtype=float)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise InputError(f"center must be a finite (3,) point, got {np.asarray(center)!r}")
    if scale is None:
        radius = float(np.max(np.linalg.norm(pts - c, axis=1))) if len(pts) else 0.0
        length = radius if radius > _SCALE_EPS else 1.0
    else:
        length = float(scale)
        if not np.isfinite(length) or length <= 0.0:
            raise InputError(f"scale must be a finite length > 0, got {scale!r}")
    return c, length


def wrench_maps(points: np.ndarray, center: np.ndarray, scale: float) -> np.ndarray:
    """The linear maps from a contact force to its wrench, ``G_i = [I; [p_i - c]_x / L]``.

    Parameters
    ----------
    points : (n, 3) float
    center : (3,) float
    scale : float

    Returns
    -------
    (n, 6, 3) float
        ``G[i] @ f`` is the wrench of force ``f`` at ``points[i]``.
    """
    r = (np.asarray(points, dtype=float) - center) / scale
    g = np.zeros((len(r), 6, 3))
    g[:, 0, 0] = g[:, 1, 1] = g[:, 2, 2] = 1.0
    # [r]_x f = r x f
    g[:, 3, 1], g[:, 3, 2] = -r[:, 2], r[:, 1]
    g[:, 4, 0], g[:, 4, 2] = r[:, 2], -r[:, 0]
    g[:, 5, 0], g[:, 5, 1] = -r[:, 1], r[:, 0]
    return g


def contact_wrenches(points: object, normals: object, mu: float, *, edges: int = 8,
                     center: object = None, scale: float | None = None) -> np.ndarray:
    """Primitive wrenches of the friction-pyramid edges at each contact.

    Parameters
    ----------
    points : (n, 3) float
        Contact positions.
    normals : (n, 3) float
        Outward normals.
    mu : float
        Friction coefficient, > 0.
    edges : int
        Pyramid sides per contact.
    center, scale
        Reference point and characteristic length, see :func:`reference`.

    Returns
    -------
    (n, edges, 6) float
        ``(f, (p - c) x f / L)`` for every unit edge force ``f``.
    """
    p, nrm = check_contacts(points, normals)
    c, length = reference(p, center, scale)
    return edge_wrenches(p, nrm, check_mu(mu), check_edges(edges), c, length)


def edge_wrenches(points: np.ndarray, normals: np.ndarray, mu: float, edges: int,
                  center: np.ndarray, scale: float) -> np.ndarray:
    """:func:`contact_wrenches` without validation (unit normals, checked mu and edges).

    Returns
    -------
    (n, edges, 6) float
    """
    return edge_wrench_columns(points, normals, mu, edges, center, scale).transpose(0, 2, 1)


def edge_wrench_columns(points: np.ndarray, normals: np.ndarray, mu: float, edges: int,
                        center: np.ndarray, scale: float) -> np.ndarray:
    """Edge wrenches as columns, ``(n, 6, edges)`` float, in one matrix product.

    Edge ``j`` is ``f_j = a_j t1 + b_j t2 - c n`` (see :func:`~.cones.friction_cone`), so its
    wrench is ``M_i q_j`` with ``M_i`` of :func:`contact_maps` and ``q_j = (a_j, b_j, -c)``
    (:func:`edge_coefficients`): a (6n, 3) @ (3, edges) product.
    """
    m = contact_maps(points, normals, center, scale)
    coeff = edge_coefficients(mu, edges)  # blocked: one tall product would start BLAS threads
    return small_matmul(m.reshape(-1, 3), coeff).reshape(len(points), 6, edges)


def contact_maps(points: np.ndarray, normals: np.ndarray, center: np.ndarray,
                 scale: float) -> np.ndarray:
    """``M_i = [t1, t2, n; r x t1, r x t2, r x n]`` (n, 6, 3) float, ``r = (p_i - c) / L``.

    The wrench of a force ``a t1 + b t2 + c n`` at contact ``i`` is ``M_i (a, b, c)``: the map
    from forces in the contact frame (:func:`~.cones.tangent_frames`) to wrenches.
    """
    t1, t2 = tangent_frames(normals)
    r = (points - center) / scale
    m = np.empty((len(points), 6, 3))
    m[:, :3, 0], m[:, :3, 1], m[:, :3, 2] = t1, t2, normals
    m[:, 3:, 0], m[:, 3:, 1], m[:, 3:, 2] = cross(r, t1), cross(r, t2), cross(r, normals)
    return m


def edge_coefficients(mu: float, edges: int) -> np.ndarray:
    """(3, edges) float: edge forces in the contact frame ``(t1, t2, n)``."""
    scale = 1.0 / np.sqrt(1.0 + mu * mu)
    q = np.empty((3, edges))
    q[:2] = _circle(edges).T * (mu * scale)
    q[2] = -scale
    return q
