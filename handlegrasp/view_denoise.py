"""Depth noise taken out of a single view before it is triangulated.

A structured-light or stereo camera's depth is noisy along its rays (a millimetre or more at
half a metre), about as much as the spacing of the points the view is thinned to. The
segmentation measures curvature on the triangulated surface, so that noise alone cuts a mug's
body into a dozen patches. Both smoothers below move points only along their camera rays (the
direction the noise is in) and never across a depth edge:

- :func:`smooth_depth`: a depth image's inverse depth (linear in the pixel coordinates on a
  plane, so a plane stays exact) averaged by a Gaussian of :data:`SIGMA_PIXELS` pixels over the
  valid pixels, then again over only the pixels within :data:`EDGE_SHARE` of their depth of the
  first average (a handle and the wall behind it are not mixed); a pixel with too few such
  neighbours keeps its depth.
- :func:`smooth_cloud`: each point moved along its ray onto the plane of its
  :data:`CLOUD_NEIGHBOURS` nearest points (those within :data:`EDGE_SHARE` of its depth from
  the camera).
"""

from __future__ import annotations

import numpy as np

from handlegrasp.depth import DepthView
from handlegrasp.pointcloud import PointCloud

__all__ = ["smooth_depth", "smooth_cloud", "SIGMA_PIXELS", "EDGE_SHARE", "MIN_SUPPORT",
           "CLOUD_NEIGHBOURS"]

#: Gaussian standard deviation (pixels) of the depth image's smoothing: about 50 pixels are
#: averaged, a bias of kappa sigma^2 / 2 on a surface of curvature kappa (0.3 mm on a 15 mm
#: handle seen from 0.6 m by a 600-pixel focal length).
SIGMA_PIXELS = 2.0
#: A neighbour whose depth differs from the first average by more than this share of it lies
#: across a depth edge (1%: 6 mm at 0.6 m, four times the noise there).
EDGE_SHARE = 0.01
#: A pixel keeps its measured depth when the neighbours on its side of every edge weigh less
#: than this share of a full Gaussian window (a lone pixel, a thin rim).
MIN_SUPPORT = 0.2
#: Points whose plane a cloud's point is moved onto (itself included).
CLOUD_NEIGHBOURS = 24
_TRUNCATE = 2.5


def _masked_gaussian(values: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from scipy import ndimage

    num = ndimage.gaussian_filter(values * weights, SIGMA_PIXELS, mode="constant",
                                  truncate=_TRUNCATE)
    den = ndimage.gaussian_filter(weights, SIGMA_PIXELS, mode="constant", truncate=_TRUNCATE)
    return num, den


def smooth_depth(view: DepthView) -> DepthView:
    """The view with its valid depths smoothed along the rays (see the module docstring);
    invalid pixels stay invalid, K and the pose are the view's.

    Returns
    -------
    DepthView
        ``depth`` (H, W) of the same shape.
    """
    valid = np.asarray(view.valid)
    depth = np.where(valid, np.asarray(view.depth, dtype=float), 1.0)
    inverse = np.where(valid, 1.0 / depth, 0.0)
    num, den = _masked_gaussian(inverse, valid.astype(float))
    first = np.where(den > 0, num / np.maximum(den, 1e-300), 0.0)
    first_depth = np.where(first > 0, 1.0 / np.maximum(first, 1e-300), np.inf)
    same_side = valid & (np.abs(depth - first_depth) <= EDGE_SHARE * first_depth)
    num, den = _masked_gaussian(inverse, same_side.astype(float))
    full = _masked_gaussian(np.ones_like(inverse), np.ones_like(inverse))[1]
    enough = valid & same_side & (den >= MIN_SUPPORT * full) & (num > 0)
    smoothed = np.where(enough, den / np.maximum(num, 1e-300), depth)
    return DepthView(np.where(valid, smoothed, 0.0), view.K, view.camera_to_world, view.support)


def smooth_cloud(cloud: PointCloud, subset: np.ndarray | None = None) -> PointCloud:
    """The cloud with each point moved along its ray from ``cloud.viewpoint`` onto the plane
    of its nearest neighbours on the same side of any depth edge (see the module docstring).
    A point whose ray grazes that plane (within 15 degrees), or with fewer than 3 such
    neighbours, stays. Normals, when given, are kept; the camera is the cloud's.

    ``subset`` (M,) int: only those points are smoothed and returned, each still against its
    neighbours in the whole cloud (the same points as smoothing all and taking the subset).

    Returns
    -------
    PointCloud
        (N, 3) points in the same order, or the (M, 3) points of ``subset``.
    """
    from scipy.spatial import cKDTree

    everything = np.asarray(cloud.points, dtype=float)
    pick = np.arange(len(everything)) if subset is None else np.asarray(subset, dtype=np.int64)
    points = everything[pick]
    k = int(min(CLOUD_NEIGHBOURS, len(everything)))
    camera = cloud.viewpoint
    rays = points - camera
    dist = np.linalg.norm(rays, axis=1)
    dirs = rays / np.maximum(dist, 1e-300)[:, None]
    _, idx = cKDTree(everything).query(points, k=k)
    all_dist = np.linalg.norm(everything - camera, axis=1)
    near = np.abs(all_dist[idx] - dist[:, None]) <= EDGE_SHARE * dist[:, None]   # (M, k)
    w = near.astype(float)
    count = w.sum(axis=1)
    nbrs = everything[idx]                                                # (M, k, 3)
    centre = (nbrs * w[:, :, None]).sum(axis=1) / np.maximum(count, 1.0)[:, None]
    centred = (nbrs - centre[:, None, :]) * w[:, :, None]
    _, vecs = np.linalg.eigh(np.einsum("nki,nkj->nij", centred, centred))
    normal = vecs[:, :, 0]
    facing = np.einsum("ij,ij->i", dirs, normal)
    ok = (count >= 3) & (np.abs(facing) >= np.sin(np.radians(15.0)))
    t = np.einsum("ij,ij->i", centre - camera, normal) / np.where(ok, facing, 1.0)
    moved = np.where(ok[:, None], camera + t[:, None] * dirs, points)
    normals = None if cloud.normals is None else np.asarray(cloud.normals)[pick]
    return PointCloud(moved, normals, cloud.camera, cloud.support)
