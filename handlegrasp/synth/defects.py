"""The defects real container meshes have, applied to a carved container with its face labels.

- ``"single-surface"``: the body modelled as one surface with no thickness (outer wall and
  base; no inner wall, no rim), so the mesh is open (not watertight), as many CAD cups are.
- ``"low-poly"``: about :data:`LOW_FACES` faces by vertex clustering on a grid
  (:func:`handlegrasp.decomposition.simplify.cluster_vertices`, the route of the bench's
  ``envs.decompose.simplify``), as a decimated scan or a coarse export; thin walls may collapse
  into one sheet, as they do there.
- ``"noisy"``: Gaussian vertex noise of :data:`NOISE` of the bounding diagonal (a scan).

Each keeps, for every face left, the index of the input solid it lies on.
"""

from __future__ import annotations

import numpy as np
import trimesh

from handlegrasp.errors import InputError, choices

__all__ = ["DEFECTS", "LOW_FACES", "NOISE", "apply_defect", "single_surface", "cluster",
           "noisy"]

DEFECTS = ("none", "single-surface", "low-poly", "noisy")
LOW_FACES = 1000  # issue 13: "low face counts (decimate to ~1000 faces)"
# Scanner noise: 0.1% of the diagonal is 0.1 mm on a 10 cm mug, well under the thinnest wall
# (2% of the diameter), so the walls never cross.
NOISE = 0.001
RIM_NORMAL = 0.99  # a face of the outer solid this flat and at the rim height is the rim
CLUSTER_ROUNDS = 12


def _subset(mesh: trimesh.Trimesh, keep: np.ndarray) -> trimesh.Trimesh:
    out = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    out.remove_unreferenced_vertices()
    return out


def single_surface(mesh: trimesh.Trimesh, surface: np.ndarray, height: float,
                   inner: int = 1, outer: int = 0) -> tuple[trimesh.Trimesh, np.ndarray]:
    """Drop the inner wall and the rim: the body keeps only its outside.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    surface : (n_faces,) int
        Input solid of each face (``inner`` faces are removed, and ``outer`` faces on the rim).
    height : float
        The rim's height (z).
    """
    centre_z = mesh.triangles_center[:, 2]
    rim = ((surface == outer) & (mesh.face_normals[:, 2] > RIM_NORMAL)
           & (centre_z > height - 1e-6 * max(height, 1.0)))
    keep = np.flatnonzero((surface != inner) & ~rim)
    return _subset(mesh, keep), surface[keep]


def cluster(mesh: trimesh.Trimesh, max_faces: int = LOW_FACES
            ) -> tuple[trimesh.Trimesh, np.ndarray]:
    """Vertex clustering on a grid to at most ``max_faces`` faces.

    Returns
    -------
    mesh : trimesh.Trimesh
    kept : (m,) int
        For each face of the result, the face of ``mesh`` it came from.
    """
    from handlegrasp.decomposition.simplify import cluster_vertices

    if len(mesh.faces) <= max_faces:
        return mesh.copy(), np.arange(len(mesh.faces))
    merged, faces, kept = cluster_vertices(mesh.vertices, mesh.faces, max_faces, CLUSTER_ROUNDS)
    out = trimesh.Trimesh(merged, faces, process=False)
    out.remove_unreferenced_vertices()
    return out, kept


def noisy(mesh: trimesh.Trimesh, rng: np.random.Generator, share: float = NOISE
          ) -> trimesh.Trimesh:
    """``mesh`` with every vertex moved by N(0, (share * diagonal)^2) per axis."""
    sigma = share * float(np.linalg.norm(mesh.extents))
    moved = mesh.vertices + rng.normal(0.0, sigma, mesh.vertices.shape)
    return trimesh.Trimesh(moved, mesh.faces.copy(), process=False)


def apply_defect(defect: str, mesh: trimesh.Trimesh, surface: np.ndarray, height: float,
                 rng: np.random.Generator) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The mesh with ``defect`` (one of :data:`DEFECTS`) and its faces' input solids (n_faces,)."""
    if defect == "none":
        return mesh, surface
    if defect == "single-surface":
        return single_surface(mesh, surface, height)
    if defect == "low-poly":
        out, kept = cluster(mesh)
        return out, surface[kept]
    if defect == "noisy":
        return noisy(mesh, rng), surface
    raise InputError(f"unknown defect {defect!r}; valid: {choices(DEFECTS)}")
