"""Sparse connectivity of a triangle mesh: welded vertices, edges, face pairs, Laplacians.

Everything here is vectorised over vertices and faces with numpy and scipy.sparse; no Python
loop runs per vertex or per face.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from handlegrasp.errors import InputError

__all__ = [
    "MeshGraph",
    "weld_vertices",
    "principal_diagonal",
    "face_adjacency",
    "vertex_adjacency",
    "k_ring",
]


def weld_vertices(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], digits: int = 9
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Merge vertices that coincide (to ``digits`` of the bounding diagonal).

    Face count and order are kept; only the vertex indices change.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    vertices : (n', 3) float, the used, unique vertices
    faces : (m, 3) int into them
    """
    diag = float(np.linalg.norm(np.ptp(vertices, axis=0))) or 1.0
    q = np.round((vertices - vertices.min(axis=0)) / diag * 10.0**digits).astype(np.int64)
    _, first, inv = np.unique(q, axis=0, return_index=True, return_inverse=True)
    inv = inv.ravel()
    f = inv[faces]
    used = np.unique(f)
    remap = np.full(len(first), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return vertices[first[used]], remap[f]


def principal_diagonal(vertices: NDArray[np.float64], weights: NDArray[np.float64]) -> float:
    """Diagonal of the bounding box in the principal axes of the area-weighted vertices.

    Unlike the axis-aligned box's diagonal it does not change when the object turns, and the
    area weights keep it from depending on how finely the surface is meshed.

    Parameters
    ----------
    vertices : (n, 3) float
    weights : (n,) float, non-negative (vertex areas)
    """
    w = weights if weights.sum() > 0 else np.ones(len(vertices))
    centre = (w[:, None] * vertices).sum(axis=0) / w.sum()
    d = vertices - centre
    _, axes = np.linalg.eigh((w[:, None] * d).T @ d)
    diag = float(np.linalg.norm(np.ptp(d @ axes, axis=0)))
    return diag if diag > 0 else 1.0


def face_adjacency(faces: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Pairs of faces that share an edge, with that edge.

    A non-manifold edge shared by more than two faces links its consecutive faces in a chain.

    Parameters
    ----------
    faces : (m, 3) int

    Returns
    -------
    pairs : (p, 2) int, face indices
    edges : (p, 2) int, the shared edge's vertex indices
    """
    f = np.asarray(faces, dtype=np.int64)
    e = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    owner = np.repeat(np.arange(len(f)), 3)
    key = e[:, 0] * (int(f.max(initial=0)) + 1) + e[:, 1]
    order = np.argsort(key, kind="stable")
    ks = key[order]
    same = np.flatnonzero(ks[1:] == ks[:-1])
    a, b = owner[order[same]], owner[order[same + 1]]
    keep = a != b
    return np.stack([a[keep], b[keep]], axis=1), e[order[same[keep]]]


def vertex_adjacency(faces: ArrayLike, n_vertices: int) -> sp.csr_matrix:
    """Symmetric 0/1 vertex adjacency over the mesh edges, (n, n) csr."""
    f = np.asarray(faces, dtype=np.int64)
    i = f[:, [0, 1, 2, 1, 2, 0]].ravel()
    j = f[:, [1, 2, 0, 0, 1, 2]].ravel()
    a = sp.csr_matrix((np.ones(len(i)), (i, j)), shape=(n_vertices, n_vertices))
    a.data[:] = 1.0
    a.setdiag(0)
    a.eliminate_zeros()
    return a


def k_ring(adjacency: sp.spmatrix, k: int) -> sp.csr_matrix:
    """0/1 matrix of the vertices within ``k`` edges of each vertex (itself included).

    Memory grows as k^2 per vertex: use :class:`MeshGraph.smooth` for large neighbourhoods.
    """
    if k < 0:
        raise InputError(f"k must be >= 0, got {k}")
    n = adjacency.shape[0]
    step = (adjacency + sp.identity(n, format="csr")).tocsr()
    step.data[:] = 1.0
    ring = sp.identity(n, format="csr")
    for _ in range(k):
        ring = ring @ step
        ring.data[:] = 1.0
    return ring.tocsr()


@dataclass(frozen=True)
class MeshGraph:
    """A welded triangle mesh with the sparse operators segmentation needs.

    Attributes
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int, same count and order as the input faces
    face_areas : (m,) float
    face_normals : (m, 3) float, unit (zero for degenerate faces)
    vertex_areas : (n,) float, one third of the incident face areas
    vertex_normals : (n, 3) float, area-weighted, unit
    adjacency : (n, n) csr, 0/1 over edges
    edges : (e, 2) int, unique undirected edges
    mean_edge : float
    diagonal : float, diagonal of the bounding box in the principal axes (rotation invariant)
    """

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    face_areas: NDArray[np.float64]
    face_normals: NDArray[np.float64]
    vertex_areas: NDArray[np.float64]
    vertex_normals: NDArray[np.float64]
    adjacency: sp.csr_matrix
    edges: NDArray[np.int64]
    mean_edge: float
    diagonal: float

    def __post_init__(self) -> None:
        n, m = len(self.vertices), len(self.faces)
        if self.vertices.shape != (n, 3) or self.faces.shape != (m, 3):
            raise InputError("MeshGraph needs (n, 3) vertices and (m, 3) faces")
        if self.vertex_areas.shape != (n,) or self.face_areas.shape != (m,):
            raise InputError("MeshGraph areas do not match the vertex and face counts")

    @classmethod
    def from_arrays(cls, vertices: ArrayLike, faces: ArrayLike) -> MeshGraph:
        """Weld and index a mesh given as arrays.

        Parameters
        ----------
        vertices : (n, 3) float
        faces : (m, 3) int
        """
        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces)
        if v.ndim != 2 or v.shape[1] != 3 or len(v) < 3:
            raise InputError(f"vertices must be (n, 3) with n >= 3, got shape {v.shape}")
        if f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
            raise InputError(f"faces must be (m, 3) triangles with m >= 1, got shape {f.shape}")
        if not np.issubdtype(f.dtype, np.integer) or f.min() < 0 or f.max() >= len(v):
            raise InputError(f"faces must be integer indices in 0..{len(v) - 1}")
        if not np.all(np.isfinite(v)):
            raise InputError("vertices contain NaN or infinite coordinates")
        v, f = weld_vertices(v, f.astype(np.int64))
        return cls.from_indexed(v, f)

    @classmethod
    def from_indexed(
        cls,
        vertices: NDArray[np.float64],
        faces: NDArray[np.int64],
        diagonal: float | None = None,
    ) -> MeshGraph:
        """Index a mesh as given, without welding (coincident vertices stay apart).

        Parameters
        ----------
        vertices : (n, 3) float, every one used by some face
        faces : (m, 3) int into them
        diagonal : the size to use (another graph's, so both see the same neighbourhood);
            None: this mesh's :func:`principal_diagonal`
        """
        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces, dtype=np.int64)
        n = len(v)
        cross = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        dbl = np.linalg.norm(cross, axis=1)
        fa = 0.5 * dbl
        fn = np.divide(cross, dbl[:, None], out=np.zeros_like(cross), where=dbl[:, None] > 0)
        va = np.bincount(f.ravel(), weights=np.repeat(fa / 3.0, 3), minlength=n)
        vn = np.zeros((n, 3))
        for c in range(3):
            np.add.at(vn, f[:, c], cross)
        norm = np.linalg.norm(vn, axis=1, keepdims=True)
        vn = np.divide(vn, norm, out=np.zeros_like(vn), where=norm > 0)
        adj = vertex_adjacency(f, n)
        upper = sp.triu(adj).tocoo()
        edges = np.stack([upper.row, upper.col], axis=1).astype(np.int64)
        lengths = np.linalg.norm(v[edges[:, 0]] - v[edges[:, 1]], axis=1)
        diag = principal_diagonal(v, va) if diagonal is None else float(diagonal)
        return cls(v, f, fa, fn, va, vn, adj, edges, float(lengths.mean()), diag)

    @classmethod
    def from_mesh(cls, mesh: object) -> MeshGraph:
        """From a ``trimesh.Trimesh`` or any object with ``vertices`` and ``faces``."""
        try:
            return cls.from_arrays(mesh.vertices, mesh.faces)  # type: ignore[attr-defined]
        except AttributeError as exc:
            raise InputError(
                f"expected a mesh with .vertices and .faces, got {type(mesh).__name__}"
            ) from exc

    def cotan_laplacian(self, clip: float = 20.0) -> sp.csr_matrix:
        """Positive semi-definite cotangent Laplacian, weights clipped to [0, clip], (n, n)."""
        v, f = self.vertices, self.faces
        n = len(v)
        rows, cols, vals = [], [], []
        for c in range(3):
            i, j, k = f[:, c], f[:, (c + 1) % 3], f[:, (c + 2) % 3]
            u, w = v[i] - v[k], v[j] - v[k]
            cr = np.linalg.norm(np.cross(u, w), axis=1)
            cot = np.einsum("ij,ij->i", u, w) / np.maximum(cr, 1e-30)
            rows.append(i)
            cols.append(j)
            vals.append(0.5 * np.clip(cot, 0.0, clip))
        i = np.concatenate(rows + cols)
        j = np.concatenate(cols + rows)
        w = np.concatenate(vals + vals)
        wmat = sp.csr_matrix((w, (i, j)), shape=(n, n))
        # Guarantee connectivity along every edge, even where both cotangents were clipped.
        wmat = wmat + 1e-3 * self.adjacency
        return (sp.diags(np.asarray(wmat.sum(axis=1)).ravel()) - wmat).tocsr()
