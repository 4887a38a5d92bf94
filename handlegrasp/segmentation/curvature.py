"""Gaussian curvature and concaveness per vertex over a neighbourhood of fixed surface size.

The neighbourhood is a heat kernel on the surface: ``radius`` is a fraction of the bounding
diagonal, so a remeshed or subdivided copy of an object sees the same neighbourhood (the paper's
extended multi-ring neighbourhood, its ref. [5], with rings chosen by size rather than count).
Diffusion runs along the surface, so the two sides of a thin wall never mix, as they would in a
Euclidean ball. Implicit heat steps with the cotangent Laplacian are solved with one sparse LU.

- Gaussian curvature: angle deficit (integrated curvature, Gauss-Bonnet) smoothed as a density
  over the neighbourhood, i.e. the total curvature of the neighbourhood over its area.
- Concaveness: where the neighbourhood lies relative to the tangent plane. Heat flow moves a
  point along -2 H n, so ``n . (S(p) - p) / (2 t)`` is minus the mean curvature at that scale:
  positive where the neighbours lie on the outer side of the tangent plane (concave).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from handlegrasp.errors import InputError
from handlegrasp.segmentation.adjacency import MeshGraph
from handlegrasp.tolerances import DIVISION_FLOOR

__all__ = ["HeatSmoother", "Curvature", "angle_deficit", "curvature"]


def angle_deficit(graph: MeshGraph) -> NDArray[np.float64]:
    """Discrete integrated Gaussian curvature per vertex, 2 pi - sum of corner angles, (n,).

    Vertices on an open border (a hole, a scan's edge) get 0: the curvature of the missing
    surface is unknown, and the geodesic curvature of a small hole's rim (about -2 rad per
    vertex) would otherwise read as a strong saddle and cut the surface at every hole.
    """
    v, f = graph.vertices, graph.faces
    n = len(v)
    angles = np.zeros(f.shape)
    for c in range(3):
        a = v[f[:, (c + 1) % 3]] - v[f[:, c]]
        b = v[f[:, (c + 2) % 3]] - v[f[:, c]]
        cr = np.linalg.norm(np.cross(a, b), axis=1)
        angles[:, c] = np.arctan2(cr, np.einsum("ij,ij->i", a, b))
    total = np.bincount(f.ravel(), weights=angles.ravel(), minlength=n)
    full = np.full(n, 2.0 * np.pi)
    # Border vertices: an edge used by one face only.
    e = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, idx, cnt = np.unique(e, axis=0, return_index=True, return_counts=True)
    border = np.unique(e[idx[cnt == 1]])
    deficit = full - total
    deficit[border] = 0.0
    return deficit


class HeatSmoother:
    """Surface heat-kernel averaging at a given radius.

    Parameters
    ----------
    graph : MeshGraph
    radius : float
        Root-mean-square reach of the kernel in mesh units.
    steps : int
        Implicit Euler steps (more steps give a smoother, more Gaussian kernel).
    """

    def __init__(self, graph: MeshGraph, radius: float, steps: int = 3) -> None:
        if not np.isfinite(radius) or radius <= 0:
            raise InputError(f"radius must be a positive finite length, got {radius}")
        if steps < 1:
            raise InputError(f"steps must be >= 1, got {steps}")
        self.radius = float(radius)
        self.steps = int(steps)
        self.time = self.radius**2 / 4.0
        floor = 1e-12 * max(graph.mean_edge, 1e-30) ** 2
        self._mass = np.maximum(graph.vertex_areas, floor)
        dt = self.time / self.steps
        system = (sp.diags(self._mass) + dt * graph.cotan_laplacian()).tocsc()
        self._solve = spla.factorized(system)

    def __call__(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """Average a per-vertex field, (n,) or (n, d) -> same shape."""
        x = np.asarray(values, dtype=np.float64)
        flat = x.reshape(len(x), -1)
        out = np.empty_like(flat)
        for col in range(flat.shape[1]):
            u = flat[:, col]
            for _ in range(self.steps):
                u = self._solve(self._mass * u)
            out[:, col] = u
        return out.reshape(x.shape)


@dataclass(frozen=True)
class Curvature:
    """Per-vertex curvature at one scale, all (n,) float.

    Attributes
    ----------
    gaussian : Gaussian curvature K (1 / length^2)
    mean : mean curvature H (1 / length), positive where convex
    normals : (n, 3) smoothed outward unit normals
    radius : the neighbourhood radius used
    """

    gaussian: NDArray[np.float64]
    mean: NDArray[np.float64]
    normals: NDArray[np.float64]
    radius: float

    def __post_init__(self) -> None:
        n = len(self.gaussian)
        if self.mean.shape != (n,) or self.normals.shape != (n, 3):
            raise InputError("Curvature fields must all have one row per vertex")

    @property
    def concaveness(self) -> NDArray[np.float64]:
        """Dimensionless concaveness ``-H * radius`` (positive = concave), (n,)."""
        return -self.mean * self.radius

    @property
    def hyperbolicity(self) -> NDArray[np.float64]:
        """Dimensionless ``sqrt(max(-K, 0)) * radius`` (positive = saddle), (n,)."""
        return np.sqrt(np.maximum(-self.gaussian, 0.0)) * self.radius


def curvature(graph: MeshGraph, smoother: HeatSmoother) -> Curvature:
    """Gaussian and mean curvature of every vertex at the smoother's scale."""
    density = angle_deficit(graph) / np.maximum(graph.vertex_areas, DIVISION_FLOOR)
    fields = np.column_stack([graph.vertices, graph.vertex_normals, density])
    smooth = smoother(fields)
    offset = smooth[:, :3] - graph.vertices
    normals = smooth[:, 3:6]
    norm = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, norm, out=graph.vertex_normals.copy(), where=norm > 1e-12)
    mean = -np.einsum("ij,ij->i", normals, offset) / (2.0 * smoother.time)
    return Curvature(smooth[:, 6], mean, normals, smoother.radius)
