"""The contact normal a fingertip sees: face normals averaged over the patch under it.

A low-poly handle (an 8- or 16-sided tube) has facets narrower than the fingertip. A sphere of
radius ``r`` pressed on such a surface, placed a millimetre or two off (the benchmark perturbs
every contact by 2 mm), rests on a ridge as often as on a facet, and there it pushes along the
line from the touching point to its centre: between the two faces' normals, not along either.
The face normal of the sample then misstates the contact: two samples on the flanks of one
ridge look 50 degrees apart when the fingertip sees one normal on both, so no pinch pair
forms across a thin faceted loop and its patch never looks flat.

:func:`fingertip_normals` gives each sample the area-weighted mean of the normals of the
faces within a patch radius on its own side: those whose normals lie within
``config.sharp_angle`` of the sample's face normal. A thin part's far side faces away by far
more than that, and so does the other face of a sharp edge (a box handle's 90-degree edge
stays sharp: no averaging across it). The areas come from :func:`face_cloud`, a deterministic
cloud of small pieces of the faces (no random draws: the plans of other meshes keep their
random streams, and the mean has no sampling noise). On a smooth, finely tessellated surface
the patch is nearly symmetric about the sample and its mean normal is the face normal within a
fraction of a degree; the mean replaces the face normal only where the two differ by more than
``config.tip_angle`` (a ridge under the fingertip), so such meshes keep their face normals and
their plans.
"""

from __future__ import annotations

import math

import numpy as np

from .config import SynthesisConfig
from .pinch import flatness

__all__ = ["face_cloud", "patch_normals", "fingertip_normals", "centre_flatness"]

_DEFAULT = SynthesisConfig()
_MAX_PIECES = 200_000  # face_cloud stops splitting beyond this many pieces


def face_cloud(triangles: np.ndarray, longest: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pieces of ``(m, 3, 3)`` triangles, none with an edge over ``longest`` (> 0).

    Each piece comes from halving the longest edge of a larger one (a long thin strip of a
    low-poly tube is cut along its length), until every edge is at most ``longest`` or the
    pieces would exceed a fixed cap.

    Returns
    -------
    centres : (q, 3) float
        The pieces' centroids.
    areas : (q,) float
    faces : (q,) int
        The row of ``triangles`` each piece lies on.
    """
    tri = np.asarray(triangles, dtype=float).reshape(-1, 3, 3)
    rows = np.arange(len(tri))
    while len(tri):
        edge = np.stack([tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 1], tri[:, 0] - tri[:, 2]], 1)
        size = np.linalg.norm(edge, axis=2)  # (q, 3): edge k runs from corner k to k + 1
        long = size.max(axis=1) > longest
        if not long.any() or len(tri) + int(long.sum()) > _MAX_PIECES:
            break
        t, k = tri[long], size[long].argmax(axis=1)
        i = np.arange(len(t))
        a, b, c = t[i, k], t[i, (k + 1) % 3], t[i, (k + 2) % 3]
        mid = 0.5 * (a + b)
        tri = np.concatenate([tri[~long], np.stack([a, mid, c], 1), np.stack([mid, b, c], 1)])
        rows = np.concatenate([rows[~long], rows[long], rows[long]])
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    return tri.mean(axis=1), area, rows


def patch_normals(points: np.ndarray, normals: np.ndarray, triangles: np.ndarray,
                  face_normals: np.ndarray, radius: float, *,
                  config: SynthesisConfig = _DEFAULT) -> np.ndarray:
    """(k, 3) unit mean normal of each sample's patch, before the ``tip_angle`` rule.

    For each of the ``(k, 3)`` ``points`` with unit face ``normals`` ``(k, 3)``: the normalised
    area-weighted mean of the unit ``(m, 3)`` ``face_normals`` of the ``(m, 3, 3)``
    ``triangles`` over their parts within ``radius`` (pieces of :func:`face_cloud`, a quarter
    of ``radius`` long at most) whose normals lie within ``config.sharp_angle`` of the
    sample's face normal (the same side, the same smooth patch); the face normal itself when
    there are none.
    """
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=float)
    normals = np.asarray(normals, dtype=float)
    out = normals.copy()
    if len(points) == 0 or len(triangles) == 0 or not radius > 0:
        return out
    centres, area, rows = face_cloud(triangles, radius / 4)
    cloud_n = np.asarray(face_normals, dtype=float)[rows] * area[:, None]
    facing = math.cos(config.sharp_angle)
    near = cKDTree(centres).query_ball_point(points, radius)
    for i, idx in enumerate(near):
        if not idx:
            continue
        cn = cloud_n[idx]
        same = cn[cn @ normals[i] >= facing * area[idx]]  # cos(angle) >= facing, area-scaled
        if len(same):
            mean = same.sum(axis=0)
            size = float(np.linalg.norm(mean))
            if size > 0:
                out[i] = mean / size
    return out


def fingertip_normals(points: np.ndarray, normals: np.ndarray, triangles: np.ndarray,
                      face_normals: np.ndarray, radius: float, *,
                      config: SynthesisConfig = _DEFAULT) -> np.ndarray:
    """(k, 3) unit contact normals a fingertip sees at the ``(k, 3)`` samples.

    The patch mean (:func:`patch_normals`, over the ``(m, 3, 3)`` ``triangles`` with unit
    ``(m, 3)`` ``face_normals`` within ``radius``) where it lies more than
    ``config.tip_angle`` from the sample's face normal ``normals`` ``(k, 3)`` (a ridge under
    the fingertip); the face normal elsewhere, bit for bit. ``config.tip_angle >= pi`` turns
    the rule off.
    """
    normals = np.asarray(normals, dtype=float)
    if config.tip_angle >= math.pi or len(normals) == 0:
        return normals.copy()
    mean = patch_normals(points, normals, triangles, face_normals, radius, config=config)
    off = np.einsum("ij,ij->i", mean, normals) < math.cos(config.tip_angle)
    return np.where(off[:, None], mean, normals)


def centre_flatness(points: np.ndarray, normals: np.ndarray, cloud: np.ndarray,
                    cloud_normals: np.ndarray, tip: float, radius: float, *,
                    config: SynthesisConfig = _DEFAULT) -> np.ndarray:
    """(k,) float: :func:`.pinch.flatness` of the patch the fingertip's centre sees.

    A fingertip ball of radius ``tip`` touching at ``p`` with outward normal ``n`` has its
    centre at ``p + tip n``. Placed a little off, it is the centre that moves: the contact
    normal changes as the fingertip's centre moves over the offset surface, whose radius of
    curvature on a convex part is the surface's plus ``tip`` (a 9 mm fingertip on the 2 mm
    rounded rim of a thin loop turns by a tenth of the angle a point would). So the patch is
    the ``(c, 3)`` ``cloud`` samples whose own centres lie within ``radius`` of this one's:
    ``flatness`` of the centres ``points + tip normals`` (``(k, 3)`` each) among the cloud's
    ``cloud + tip cloud_normals``. On a flat face it is the surface flatness exactly; on a
    curved or faceted convex part it is higher; a thin part's far side, ``2 tip`` away, never
    enters.
    """
    points, normals = np.asarray(points, dtype=float), np.asarray(normals, dtype=float)
    cloud, cloud_normals = np.asarray(cloud, dtype=float), np.asarray(cloud_normals, dtype=float)
    return flatness(points + tip * normals, normals, cloud + tip * cloud_normals, cloud_normals,
                    radius, config=config)
