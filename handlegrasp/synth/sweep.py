"""Closed meshes swept from curves: solids of revolution (container bodies) and tubes along
planar paths (handles).

Both return watertight, outward-oriented ``trimesh.Trimesh`` values that manifold3d accepts as
solids (:func:`handlegrasp.manifold.mesh_solid`), so :mod:`handlegrasp.synth.hollow` can
subtract and unite them. Paths are planar polylines with rounded corners
(:func:`fillet_path`), so a tube's cross-sections never cut each other where the path turns.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh

from handlegrasp.errors import InputError

__all__ = ["SECTIONS", "TUBE_SIDES", "revolve", "fillet_path", "tube"]

SECTIONS = 48  # sides of a body of revolution: a 8 cm mug's facets are about 5 mm wide
TUBE_SIDES = 16  # sides of a handle's cross-section
ARC_STEP = np.radians(10.0)  # a fillet is drawn with one point per 10 degrees of turn
# A fillet may use at most this share of each of its two segments, so fillets of neighbouring
# corners never overlap.
FILLET_SHARE = 0.45


def _oriented(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    if mesh.volume < 0:
        mesh = trimesh.Trimesh(vertices=vertices, faces=faces[:, ::-1], process=False)
    if not mesh.is_watertight:
        raise InputError("the swept surface is not closed (a bad profile or path)")
    return mesh


def _rings_to_faces(n_rings: int, sides: int) -> np.ndarray:
    """(2 * (n_rings - 1) * sides, 3) int: quads between consecutive rings of ``sides`` points."""
    i, j = np.meshgrid(np.arange(n_rings - 1), np.arange(sides), indexing="ij")
    a, b = i * sides + j, i * sides + (j + 1) % sides
    c, d = a + sides, b + sides
    return np.concatenate([np.stack([a, b, d], -1), np.stack([a, d, c], -1)]).reshape(-1, 3)


def _capped(rings: np.ndarray, start: np.ndarray, end: np.ndarray) -> trimesh.Trimesh:
    """Rings (n, sides, 3) joined side by side, closed by fans to the points ``start``/``end``."""
    n, sides = rings.shape[:2]
    vertices = np.concatenate([rings.reshape(-1, 3), [start, end]])
    s, e, j = n * sides, n * sides + 1, np.arange(sides)
    caps = [np.stack([np.full(sides, s), (j + 1) % sides, j], -1),
            np.stack([np.full(sides, e), (n - 1) * sides + j, (n - 1) * sides + (j + 1) % sides],
                     -1)]
    return _oriented(vertices, np.concatenate([_rings_to_faces(n, sides), *caps]))


def revolve(radii: Sequence[float], heights: Sequence[float],
            sections: int = SECTIONS) -> trimesh.Trimesh:
    """The solid of revolution about z of the profile ``r(z)``, closed by flat discs.

    Parameters
    ----------
    radii, heights : (n,) float
        The profile, n >= 2 points, heights strictly increasing, radii positive.
    sections : int
        Points around each ring.
    """
    r, z = np.asarray(radii, dtype=float), np.asarray(heights, dtype=float)
    if r.shape != z.shape or r.ndim != 1 or len(r) < 2:
        raise InputError(f"a profile needs matching (n,) radii and heights, n >= 2; got "
                         f"{r.shape} and {z.shape}")
    if np.any(r <= 0) or np.any(np.diff(z) <= 0):
        raise InputError("profile radii must be positive and heights strictly increasing")
    t = np.linspace(0.0, 2.0 * np.pi, sections, endpoint=False)
    rings = np.stack([np.stack([ri * np.cos(t), ri * np.sin(t), np.full(sections, zi)], -1)
                      for ri, zi in zip(r, z, strict=True)])
    return _capped(rings, np.array([0.0, 0.0, z[0]]), np.array([0.0, 0.0, z[-1]]))


def fillet_path(corners: np.ndarray, radii: Sequence[float] | float) -> np.ndarray:
    """A polyline through ``corners`` with every interior corner rounded by a circular arc.

    Parameters
    ----------
    corners : (n, 3) float
        Control points, n >= 2; consecutive points distinct.
    radii : float or (n - 2,) float
        Fillet radius of each interior corner (clipped so a fillet uses at most
        :data:`FILLET_SHARE` of each neighbouring segment).

    Returns
    -------
    (m, 3) float
        The path's points, from ``corners[0]`` to ``corners[-1]``.
    """
    p = np.asarray(corners, dtype=float)
    seg = np.diff(p, axis=0)
    length = np.linalg.norm(seg, axis=1)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 2 or np.any(length <= 0):
        raise InputError("a path needs (n, 3) distinct consecutive points, n >= 2")
    rad = np.broadcast_to(np.asarray(radii, dtype=float), (len(p) - 2,))
    unit = seg / length[:, None]
    out = [p[0]]
    for k in range(1, len(p) - 1):
        u, v = unit[k - 1], unit[k]
        turn = float(np.arccos(np.clip(u @ v, -1.0, 1.0)))
        if turn < 1e-6:
            out.append(p[k])
            continue
        reach = FILLET_SHARE * min(length[k - 1], length[k])
        radius = min(float(rad[k - 1]), reach / np.tan(turn / 2.0))
        cut = radius * np.tan(turn / 2.0)  # distance from the corner to each tangent point
        bisect = (v - u) / np.linalg.norm(v - u)
        centre = p[k] + bisect * radius / np.cos(turn / 2.0)
        a, b = p[k] - u * cut - centre, p[k] + v * cut - centre
        steps = max(2, int(np.ceil(turn / ARC_STEP)) + 1)
        for s in np.linspace(0.0, 1.0, steps):  # slerp between the two radius vectors
            w = (np.sin((1 - s) * turn) * a + np.sin(s * turn) * b) / np.sin(turn)
            out.append(centre + w)
    out.append(p[-1])
    return np.asarray(out)


def tube(path: np.ndarray, cross: Sequence[float], normal: Sequence[float],
         sides: int = TUBE_SIDES) -> trimesh.Trimesh:
    """A closed tube of elliptical cross-section along a planar path, with flat end caps.

    Parameters
    ----------
    path : (m, 3) float
        Points of the axis, all in one plane (:func:`fillet_path`).
    cross : (2,) float
        Semi-axes of the cross-section: ``cross[0]`` in the path's plane, ``cross[1]`` along
        ``normal`` (across the plane). A flat grip has ``cross[0] < cross[1]``.
    normal : (3,) float
        Normal of the path's plane.
    """
    p = np.asarray(path, dtype=float)
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    a, b = float(cross[0]), float(cross[1])
    if p.ndim != 2 or len(p) < 2 or not (a > 0 and b > 0):
        raise InputError("a tube needs an (m, 3) path, m >= 2, and positive semi-axes")
    tangent = np.gradient(p, axis=0)
    tangent -= np.outer(tangent @ n, n)  # keep it in the plane
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    side = np.cross(n, tangent)  # in the plane, across the path
    t = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    rings = (p[:, None, :] + a * np.cos(t)[None, :, None] * side[:, None, :]
             + b * np.sin(t)[None, :, None] * n[None, None, :])
    return _capped(rings, p[0], p[-1])
