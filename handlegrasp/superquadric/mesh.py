"""Watertight triangle mesh of a deformed superquadric, vertices exactly on the surface."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.errors import InputError
from handlegrasp.superquadric.sampling import canonical_surface

if TYPE_CHECKING:
    import trimesh

    from handlegrasp.superquadric.model import Superquadric

__all__ = ["to_mesh", "mesh_arrays", "MIN_RESOLUTION"]

MIN_RESOLUTION = 4


def mesh_arrays(sq: Superquadric, resolution: int = 32) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of a closed mesh of ``sq``.

    The grid is equal-distance in both profiles (see :mod:`sampling`): ``resolution`` intervals
    from pole to pole and ``2*resolution`` around; rings join the two pole vertices by fans.
    Faces are wound so that normals point out of the solid.

    Returns
    -------
    vertices : (2*resolution*(resolution - 1) + 2, 3) float
        World coordinates.
    faces : (4*resolution*(resolution - 1), 3) int
    """
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)):
        raise InputError(f"resolution must be an int >= {MIN_RESOLUTION}, got {resolution!r}")
    if resolution < MIN_RESOLUTION:
        raise InputError(f"resolution must be >= {MIN_RESOLUTION}, got {resolution}")
    n_rings, n_around = int(resolution) - 1, 2 * int(resolution)
    fe = np.linspace(-1.0, 1.0, n_rings + 2)[1:-1]
    fw = np.arange(n_around) * (4.0 / n_around)
    ge, gw = np.meshgrid(fe, fw, indexing="ij")
    ring_pts = canonical_surface(sq, ge.ravel(), gw.ravel())
    poles = canonical_surface(sq, np.array([-1.0, 1.0]), np.zeros(2))
    vertices = sq.to_world(np.concatenate([ring_pts, poles], axis=0))
    south, north = n_rings * n_around, n_rings * n_around + 1

    idx = np.arange(n_rings * n_around).reshape(n_rings, n_around)
    nxt = np.roll(idx, -1, axis=1)
    # quads between ring i (lower) and ring i+1 (upper), counter-clockwise seen from outside
    a, b = idx[:-1], nxt[:-1]
    c, d = nxt[1:], idx[1:]
    quads = np.concatenate(
        [np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)]
    )
    bottom = np.stack([np.full(n_around, south), nxt[0], idx[0]], -1)
    top = np.stack([idx[-1], nxt[-1], np.full(n_around, north)], -1)
    faces = np.concatenate([quads, bottom, top]).astype(np.int64)
    return vertices, faces


def to_mesh(sq: Superquadric, resolution: int = 32) -> trimesh.Trimesh:
    """Watertight :class:`trimesh.Trimesh` of the deformed, posed superquadric.

    Parameters
    ----------
    resolution : int
        Intervals from pole to pole (``2*resolution`` around); at least ``MIN_RESOLUTION``.
    """
    import trimesh

    vertices, faces = mesh_arrays(sq, resolution)
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    if mesh.volume < 0.0:  # defensive: the parameterisation is orientation preserving
        mesh.invert()
    return mesh
