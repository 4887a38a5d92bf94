"""Contact candidates on a part of a mesh: area-weighted samples, fingertip reach, spread seeds.

Helpers of :mod:`.synthesis`. Normals are the faces' outward normals (docs/ARCHITECTURE.md,
"Units and frames"); ``load_mesh`` orients the faces of a closed mesh outward.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from handlegrasp.errors import InputError

from .cones import check_mu, cross

if TYPE_CHECKING:
    import trimesh
    from scipy.spatial import cKDTree

__all__ = ["REACH_SLACK", "APPROACH", "sample_contacts", "ReachFilter", "spread_seeds",
           "check_synthesis"]

#: a fingertip ball of radius r touching at p (centre p + r n) may come this fraction of r
#: closer to the rest of the surface than r before the contact counts as unreachable: the
#: surface is known through samples only, and a flat face itself is at distance exactly r.
REACH_SLACK = 0.1
#: a fingertip also needs a clear way in: its ball must fit at these distances (fingertip
#: radii) further out along the normal, where it comes from (a side of a mug's handle next to
#: the body can be touched, but no fingertip gets there along the normal).
APPROACH = (0.0, 0.5, 1.0)


def sample_contacts(triangles: np.ndarray, normals: np.ndarray, count: int,
                    rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points spread uniformly by area over triangles, with their faces' normals.

    Parameters
    ----------
    triangles : (m, 3, 3) float
    normals : (m, 3) float
        Unit outward normals of the triangles.
    count : int
    rng : np.random.Generator

    Returns
    -------
    points : (count, 3) float
    normals : (count, 3) float
    rows : (count,) int
        Index of each sample's triangle.
    """
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    area = 0.5 * np.linalg.norm(cross(b - a, c - a), axis=1)
    rows = rng.choice(len(triangles), size=count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    pts = a[rows] + u[:, None] * (b[rows] - a[rows]) + v[:, None] * (c[rows] - a[rows])
    return pts, normals[rows], rows


class ReachFilter:
    """Whether a fingertip ball of a given radius can touch the surface at a point.

    A ball of radius ``r`` touching at ``p`` with outward normal ``n`` has its centre at
    ``p + r n``; it fits when no other part of the surface is closer to that centre than
    ``(1 - REACH_SLACK) r``, and so does a ball moved out along ``n`` by each of ``APPROACH``
    (times ``r``: the way the fingertip comes in). The surface is represented by the mesh's
    vertices, face centroids and ``density`` area-weighted samples of the *whole* mesh (other
    parts can block a crease too), so creases narrower than the fingertip are rejected up to
    the sample spacing.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    radius : float
        Fingertip radius, > 0, in the mesh's units.
    rng : np.random.Generator
    density : int
        Extra surface samples.
    """

    def __init__(self, mesh: trimesh.Trimesh, radius: float, rng: np.random.Generator,
                 density: int = 3000) -> None:
        from scipy.spatial import cKDTree

        tri = np.asarray(mesh.triangles, dtype=float)
        fn = np.asarray(mesh.face_normals, dtype=float)
        extra, _, _ = sample_contacts(tri, fn, density, rng)
        cloud = np.vstack([np.asarray(mesh.vertices, dtype=float), tri.mean(axis=1), extra])
        self.radius = float(radius)
        self.tree: cKDTree = cKDTree(cloud)
        self.mesh = mesh

    def __call__(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """(k,) bool: which contacts (``(k, 3)`` points, unit normals) a fingertip reaches."""
        if len(points) == 0:
            return np.zeros(0, dtype=bool)
        ok = np.ones(len(points), dtype=bool)
        for out in APPROACH:
            centres = points + (1.0 + out) * self.radius * normals
            dist, _ = self.tree.query(centres, k=1)
            ok &= dist >= (1.0 - REACH_SLACK) * self.radius
        return ok

    def exact(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """(k,) bool: the same test against every triangle instead of the samples, for the few
        contacts of a chosen grasp, and each ball's centre must lie outside the surface (a
        scanned can's inner lid faces point into the solid, and samples cannot tell)."""
        from handlegrasp.geometry import signed_distance

        centres = np.concatenate([points + (1.0 + out) * self.radius * normals
                                  for out in APPROACH])
        ok = signed_distance(self.mesh, centres) >= (1.0 - REACH_SLACK) * self.radius
        return ok.reshape(len(APPROACH), len(points)).all(axis=0)


def spread_seeds(points: np.ndarray, normals: np.ndarray, count: int, spacing: float,
                 rng: np.random.Generator, *, first: int | None = None) -> np.ndarray | None:
    """Indices of ``count`` well-spread contacts among candidates: an antipodal pair, then
    farthest-point additions.

    The first contact is random; the second maximises the antipodal score
    ``min(-u . n_1, u . n_2)`` (``u`` the unit vector from the first to the second point: both
    contact forces push along the line between them), drawn among the best eighth for variety;
    each further contact is the candidate farthest from those chosen. Every chosen contact is at
    least ``spacing`` from the others.

    Parameters
    ----------
    points : (k, 3) float
    normals : (k, 3) float, unit outward
    count : int, >= 2
    spacing : float
        Least distance between chosen contacts.
    rng : np.random.Generator
    first : int or None
        The first contact; None draws it.

    Returns
    -------
    (count,) int or None
        None when the candidates cannot hold ``count`` contacts that far apart.
    """
    k = len(points)
    if k < count:
        return None
    if first is None:
        first = int(rng.integers(k))
    d = points - points[first]
    dist = np.linalg.norm(d, axis=1)
    u = d / np.maximum(dist, 1e-300)[:, None]
    score = np.minimum(-(u @ normals[first]), np.einsum("ij,ij->i", u, normals))
    score[dist < spacing] = -np.inf
    if not np.isfinite(score).any():
        return None
    top = np.argsort(-score)[: max(1, int(np.count_nonzero(np.isfinite(score))) // 8)]
    chosen = [first, int(top[rng.integers(len(top))])]
    near = np.minimum(dist, np.linalg.norm(points - points[chosen[1]], axis=1))
    while len(chosen) < count:
        nxt = int(np.argmax(near))
        if near[nxt] < spacing:
            return None
        chosen.append(nxt)
        near = np.minimum(near, np.linalg.norm(points - points[nxt], axis=1))
    return np.asarray(chosen, dtype=int)


def check_synthesis(mesh: trimesh.Trimesh, faces: object, fingers: int, mu: float,
           rng: np.random.Generator, gravity: object, center: object,
           fingertip_radius: float | None, budget: int) -> tuple:
    """Validate :func:`.synthesis.synthesize`'s arguments.

    Returns
    -------
    tuple
        The part's triangles ``(m, 3, 3)`` and unit normals ``(m, 3)``, the face indices
        ``(m,)``, the centre ``(3,)``, the unit gravity ``(3,)`` or None, the fingertip radius
        or None, and the budget.
    """
    import trimesh

    if not isinstance(mesh, trimesh.Trimesh):
        raise InputError(f"mesh must be a trimesh.Trimesh, got {type(mesh).__name__}")
    if isinstance(fingers, bool) or int(fingers) != fingers or fingers < 4:
        raise InputError(f"fingers must be an integer >= 4 (Proposition 3 needs three "
                         f"contacts besides the n-th), got {fingers!r}")
    check_mu(mu)
    if not isinstance(rng, np.random.Generator):
        raise InputError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    face_ids = np.asarray(faces)
    if face_ids.ndim != 1 or face_ids.size == 0 or not np.issubdtype(face_ids.dtype, np.integer):
        raise InputError(f"faces must be a non-empty (m,) integer array, got shape "
                         f"{face_ids.shape} of {face_ids.dtype}")
    if face_ids.min() < 0 or face_ids.max() >= len(mesh.faces):
        raise InputError(f"faces must index the mesh's {len(mesh.faces)} faces, got values in "
                         f"[{face_ids.min()}, {face_ids.max()}]")
    tri = np.asarray(mesh.triangles, dtype=float)[face_ids]
    fn = np.asarray(mesh.face_normals, dtype=float)[face_ids]
    if not np.asarray(mesh.area_faces, dtype=float)[face_ids].sum() > 0:
        raise InputError(f"the {face_ids.size} faces have no area to place contacts on")
    g_hat = None
    if gravity is not None:
        g = np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)) or not np.linalg.norm(g) > 0:
            raise InputError(f"gravity must be a finite non-zero (3,) direction, got {gravity!r}")
        g_hat = g / np.linalg.norm(g)
    if center is None:
        c = np.asarray(mesh.centroid, dtype=float)
    else:
        c = np.asarray(center, dtype=float)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise InputError(f"center must be a finite (3,) point, got {center!r}")
    radius = None
    if fingertip_radius is not None:
        radius = float(fingertip_radius)
        if not np.isfinite(radius) or radius <= 0:
            raise InputError(f"fingertip_radius must be a length > 0 or None, got "
                             f"{fingertip_radius!r}")
    if isinstance(budget, bool) or int(budget) != budget or budget < 1:
        raise InputError(f"budget must be an integer >= 1 (tries), got {budget!r}")
    return tri, fn, face_ids, c, g_hat, radius, int(budget)
