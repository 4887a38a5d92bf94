"""The surface one depth camera sees, reconstructed as an open triangle mesh.

The pipeline (segmentation, superquadric fits, handle choice, contact search) works on a mesh.
A single view is a 2.5D surface seen from one point, so it is triangulated where it was seen:

- a :class:`~handlegrasp.depth.DepthView`: the pixel grid, two triangles per 2x2 block of valid
  pixels (:func:`grid_mesh`);
- a :class:`~handlegrasp.pointcloud.PointCloud`: its points projected onto the plane one unit in
  front of the camera (along the mean viewing direction) and Delaunay-triangulated there
  (:func:`cloud_mesh`); a cloud without a camera position is taken as seen from the origin.

Either way a triangle whose longest edge exceeds :data:`MAX_EDGE_FACTOR` times the footprint of
one pixel (or of the cloud's median angular spacing) at the triangle's nearest depth is dropped:
it bridges a depth discontinuity (a handle and the body behind it), not a surface. Every
triangle is wound to face the camera, so the mesh's normals point out of the object. The mesh is
left open (holes are not filled: the unseen side is unknown, not flat).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from handlegrasp.depth import DepthView, load_depth
from handlegrasp.errors import InputError
from handlegrasp.pointcloud import PointCloud, is_point_cloud_file, load_point_cloud

__all__ = ["grid_mesh", "grid_stride", "cloud_mesh", "thin", "view_subset", "reconstruct",
           "single_view_input", "ViewInput", "MAX_EDGE_FACTOR", "MAX_VIEW_ANGLE",
           "MAX_VIEW_POINTS"]

#: A triangle with an edge longer than this many pixel footprints at its depth bridges a depth
#: discontinuity. A grid triangle's edges are 1 and sqrt(2) footprints on a surface facing the
#: camera and grow as 1/cos of the angle to the surface: 6 keeps surfaces up to ~76 degrees
#: from facing the camera, and drops every jump deeper than ~6 footprints (~6 mm at 0.6 m for
#: a 640-pixel, 60-degree camera).
MAX_EDGE_FACTOR = 6.0
#: A cloud's points must lie within this angle (degrees) of the mean viewing direction.
MAX_VIEW_ANGLE = 80.0
#: A view is thinned to about this many points before it is triangulated: the pipeline's time
#: grows with the faces, and ~4,000 points still sample a 10 cm object every ~2 mm.
MAX_VIEW_POINTS = 4000
#: A Delaunay triangle whose area in the view plane is below this share of a sample's square
#: is a sliver (on the hull of the points): its winding is not defined, so it is dropped.
SLIVER_SHARE = 1e-6


def _keep_short(vertices: np.ndarray, faces: np.ndarray, depth: np.ndarray,
                spacing: float) -> np.ndarray:
    """(F,) bool: triangles whose longest edge is at most MAX_EDGE_FACTOR * spacing * depth,
    with ``depth`` (V,) each vertex's depth along the viewing axis and ``spacing`` the angular
    size of one sample (radians; a pixel: 1 / focal length)."""
    tri = vertices[faces]
    longest = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).max(axis=1)
    return longest <= MAX_EDGE_FACTOR * spacing * depth[faces].min(axis=1)


def _finish(vertices: np.ndarray, faces: np.ndarray, what: str) -> trimesh.Trimesh:
    if len(faces) == 0:
        raise InputError(f"{what}: no surface is left after dropping the triangles across depth "
                         f"discontinuities (edges over {MAX_EDGE_FACTOR:g} sample footprints); "
                         "the points are too sparse or scattered to form a surface")
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    mesh.remove_unreferenced_vertices()
    return mesh


def grid_stride(view: DepthView, max_points: int = MAX_VIEW_POINTS) -> int:
    """Every how many rows and columns :func:`grid_mesh` keeps a pixel: the smallest stride
    that leaves at most about ``max_points`` valid pixels."""
    return max(1, int(np.ceil(np.sqrt(view.valid.sum() / max_points))))


def grid_mesh(view: DepthView, max_points: int = MAX_VIEW_POINTS) -> trimesh.Trimesh:
    """The depth image's valid pixels triangulated on their grid, in world coordinates.

    Every :func:`grid_stride`-th row and column is kept, so about ``max_points`` pixels at most.

    Returns
    -------
    trimesh.Trimesh
        Open mesh; vertices (V, 3) are the kept valid pixels' world points, faces (F, 3) face
        the camera. Raises :class:`InputError` when no triangle is left.
    """
    step = grid_stride(view, max_points)
    valid = view.valid[::step, ::step]
    h, w = valid.shape
    index = -np.ones((h, w), dtype=np.int64)
    index[valid] = np.arange(int(valid.sum()))
    vertices = view.world_points()[::step, ::step][valid]
    depth = view.depth[::step, ::step][valid]
    a, b = index[:-1, :-1], index[:-1, 1:]   # (r, c), (r, c + 1)
    c, d = index[1:, :-1], index[1:, 1:]     # (r + 1, c), (r + 1, c + 1)
    # wound (r,c) -> (r+1,c) -> (r,c+1): in the OpenCV camera frame its normal points at the camera
    faces = np.concatenate([np.stack([a, c, b], -1).reshape(-1, 3),
                            np.stack([b, c, d], -1).reshape(-1, 3)])
    faces = faces[(faces >= 0).all(axis=1)]
    spacing = step / float(np.sqrt(view.K[0, 0] * view.K[1, 1]))
    faces = faces[_keep_short(vertices, faces, depth, spacing)]
    return _finish(vertices, faces, "the depth image")


def thin(points: np.ndarray, max_points: int = MAX_VIEW_POINTS) -> np.ndarray:
    """(M,) int: indices of a subset of ``points`` (N, d) at least ``r`` apart, M about
    ``max_points`` (all of them when N <= max_points). Greedy in index order (a point is kept
    when no point kept before it lies within ``r``), so the subset depends only on the points'
    order and distances, never on their pose."""
    from scipy.spatial import cKDTree

    if len(points) <= max_points:
        return np.arange(len(points))
    tree = cKDTree(points)
    spacing = float(np.median(tree.query(points, k=2)[0][:, 1]))
    radius = spacing * np.sqrt(len(points) / max_points)
    pairs = tree.query_pairs(radius, output_type="ndarray")   # (P, 2), i < j in each row
    pairs = pairs[np.argsort(pairs[:, 0], kind="stable")]
    later = pairs[:, 1]
    bounds = np.concatenate([[0], np.cumsum(np.bincount(pairs[:, 0], minlength=len(points)))])
    free = np.ones(len(points), dtype=bool)
    keep = []
    for i in range(len(points)):
        if free[i]:
            keep.append(i)
            free[later[bounds[i]:bounds[i + 1]]] = False
    return np.asarray(keep, dtype=np.int64)


def view_subset(cloud: PointCloud, max_points: int = MAX_VIEW_POINTS) -> np.ndarray:
    """(M,) int: the points of ``cloud`` a view is thinned to, :func:`thin` on their unit
    rays from ``cloud.viewpoint``: evenly spread in the image, as a depth image's pixel stride
    is, whatever the depth noise (it lies along the rays) or the smoothing (it moves points
    along them). Raises :class:`InputError` when a point lies at the camera position."""
    rays = np.asarray(cloud.points, dtype=float) - cloud.viewpoint
    dist = np.linalg.norm(rays, axis=1)
    if not dist.min() > 0:
        raise InputError("a point of the cloud lies at the camera position; give the camera's "
                         "true position (PointCloud(camera=...))")
    return thin(rays / dist[:, None], max_points)


def cloud_mesh(cloud: PointCloud, max_points: int | None = MAX_VIEW_POINTS
               ) -> trimesh.Trimesh:
    """The cloud triangulated as seen from its camera (the origin when it has none), thinned
    first to about ``max_points`` points (:func:`view_subset`; None: not thinned).

    Returns
    -------
    trimesh.Trimesh
        Open mesh on the cloud's points (V <= N: points no triangle keeps are dropped), faces
        facing the camera. Raises :class:`InputError` when the points do not lie within
        :data:`MAX_VIEW_ANGLE` of one viewing direction or no triangle is left.
    """
    from scipy.spatial import Delaunay, cKDTree

    points = np.asarray(cloud.points, dtype=float)
    if max_points is not None:
        points = points[view_subset(cloud, max_points)]
    rays = points - cloud.viewpoint
    dist = np.linalg.norm(rays, axis=1)
    if not dist.min() > 0:
        raise InputError("a point of the cloud lies at the camera position; give the camera's "
                         "true position (PointCloud(camera=...))")
    axis = (rays / dist[:, None]).mean(axis=0)
    cos_min = float(np.cos(np.radians(MAX_VIEW_ANGLE)))
    if not np.linalg.norm(axis) > 0:
        raise InputError("the cloud surrounds its camera position: it is no single view")
    axis /= np.linalg.norm(axis)
    depth = rays @ axis
    if (depth <= cos_min * dist).any():
        where = "the origin (no camera position was given)" if cloud.camera is None \
            else "the camera"
        raise InputError(f"the cloud is not one view from {where}: some points lie more than "
                         f"{MAX_VIEW_ANGLE:g} degrees from the mean viewing direction; give "
                         "the camera position the points were seen from")
    x = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(axis, x)
    plane = np.stack([rays @ x, rays @ y], axis=1) / depth[:, None]
    try:
        faces = np.asarray(Delaunay(plane).simplices, dtype=np.int64)
    except Exception as exc:  # scipy's QhullError: all points on one line of sight, ...
        raise InputError(f"the cloud cannot be triangulated as one view: {exc}") from None
    p = plane[faces]
    signed = (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) \
        - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1])
    spacing = float(np.median(cKDTree(plane).query(plane, k=2)[0][:, 1]))
    keep = np.abs(signed) > 2 * SLIVER_SHARE * spacing**2
    faces, signed = faces[keep], signed[keep]
    # (x, y, axis) is right-handed, so a triangle counter-clockwise in the plane faces away
    flip = signed > 0
    faces[flip] = faces[flip][:, ::-1]
    faces = _canonical(faces[_keep_short(points, faces, depth, spacing)])
    return _finish(points, faces, "the point cloud")


def _canonical(faces: np.ndarray) -> np.ndarray:
    """(F, 3) faces in an order that depends only on their point indices, not on qhull's
    output order: each starts at its smallest index (winding kept), sorted lexicographically.
    So a cloud moved rigidly with its camera gives the same faces in the same order."""
    order = (np.argmin(faces, axis=1)[:, None] + np.arange(3)) % 3
    rolled = np.take_along_axis(faces, order, axis=1)
    return rolled[np.lexsort(rolled.T[::-1])]


ViewSource = PointCloud | DepthView | np.ndarray


@dataclass(frozen=True)
class ViewInput:
    """A single view turned into the mesh ``plan_grasp`` plans on.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        The reconstructed open surface; a plan's ``Part.faces`` index its faces.
    notes : list of str
        What the plan should say about its input.
    input_path : str or None
        The file the view came from.
    seconds : float
        Time spent loading and reconstructing.
    support : (4,) float or None
        The plane the object rests on (:mod:`handlegrasp.support`), in the mesh's coordinates.
    to_world : (4, 4) float or None
        Where the mesh is in its camera's frame (a depth image's), the rigid motion from it to
        the world: :meth:`finish` moves the plan there. None: the mesh is in world coordinates.
    """

    mesh: trimesh.Trimesh
    camera: np.ndarray
    notes: list[str] = field(default_factory=list)
    input_path: str | None = None
    seconds: float = 0.0
    support: np.ndarray | None = None
    to_world: np.ndarray | None = None

    def world_mesh(self) -> trimesh.Trimesh:
        """:attr:`mesh` in world coordinates, where the plan's contacts are (a copy where the
        mesh is in its camera's frame)."""
        if self.to_world is None:
            return self.mesh
        moved = self.mesh.copy()
        moved.apply_transform(self.to_world)
        return moved

    def local_gravity(self, gravity: np.ndarray | None) -> np.ndarray | None:
        """A world (3,) direction in the mesh's coordinates (None stays None)."""
        if gravity is None or self.to_world is None:
            return gravity
        return np.asarray(gravity, dtype=float) @ self.to_world[:3, :3]

    def __post_init__(self) -> None:
        camera = np.asarray(self.camera, dtype=float)
        if camera.shape != (3,) or not np.isfinite(camera).all():
            raise InputError(f"ViewInput.camera must be a finite (3,) position, got {camera!r}")
        object.__setattr__(self, "camera", camera)

    def finish(self, plan: Any, gravity: np.ndarray | None = None) -> Any:
        """``plan`` (a GraspPlan on :attr:`mesh`, its ``observed`` flags set by the contact
        search) in world coordinates (its geometry moved by :attr:`to_world`, its gravity the
        caller's ``gravity``), with the view's notes, its input path and the reconstruction
        time (``timings["view"]``, added to ``total``); a plan that found no handle says that
        the handle may be out of sight."""
        if self.to_world is not None:
            from handlegrasp.forceclosure import force_closure_report

            m = self.to_world
            contacts, normals = plan.contacts @ m[:3, :3].T + m[:3, 3], plan.normals @ m[:3, :3].T
            plan = replace(plan, contacts=contacts, normals=normals, gravity=gravity,
                           frame=None if plan.frame is None else plan.frame.transformed(m),
                           parts=[part if part.superquadric is None else replace(
                               part, superquadric=part.superquadric.transformed(m))
                               for part in plan.parts],
                           # the cones' tangents depend on the frame: checked where the plan is
                           force_closure=force_closure_report(contacts, normals, plan.mu,
                                                              plan.config.edges))
        timings = dict(plan.timings)
        timings["view"] = self.seconds
        timings["total"] = timings.get("total", 0.0) + self.seconds
        notes = self.notes + list(plan.notes)
        if not plan.handle_found:
            notes.append("single view: no handle is visible from this camera (it may be hidden "
                         f"behind the body): {plan.no_handle_reason}; the grasp is on what was "
                         f"seen of the body, part {plan.grasp_part}")
        return replace(plan, notes=notes, input_path=self.input_path, timings=timings)


def reconstruct(source: ViewSource | str | PathLike[str]
                ) -> tuple[trimesh.Trimesh, list[str], np.ndarray]:
    """The open mesh of a view (DepthView, PointCloud, (N, 3) or (N, 6) array, or a
    point-cloud / depth ``.npz`` file), notes on how it was made, and the (3,) camera position
    it was seen from (a cloud without one: the origin)."""
    if isinstance(source, str | PathLike):
        path = Path(source)
        source = load_depth(path) if path.suffix.lower() == ".npz" else load_point_cloud(path)
    if isinstance(source, np.ndarray):
        arr = np.asarray(source, dtype=float)
        if arr.ndim != 2 or arr.shape[1] not in (3, 6):
            raise InputError(f"a point cloud array must have shape (N, 3) or (N, 6) (points and "
                             f"normals), got {arr.shape}")
        source = PointCloud(arr[:, :3], arr[:, 3:] if arr.shape[1] == 6 else None)
    from handlegrasp.view_denoise import smooth_cloud, smooth_depth

    if isinstance(source, DepthView):
        mesh, step = grid_mesh(smooth_depth(source)), grid_stride(source)
        every = "" if step == 1 else f", every {step}th row and column kept,"
        return mesh, [f"single view: a {source.depth.shape[1]}x{source.depth.shape[0]} depth "
                      f"image, {int(source.valid.sum()):,} valid pixels smoothed along their rays"
                      f"{every} triangulated on "
                      f"their grid ({len(mesh.vertices):,} points, {len(mesh.faces):,} faces, "
                      "open); contacts lie on it or on the unseen side of its parts' fitted "
                      "superquadrics (GraspPlan.observed says which)"], source.camera
    # thinned first (on the rays, which the smoothing does not move), then only the kept
    # points smoothed, each against its neighbours in the whole cloud
    mesh = cloud_mesh(smooth_cloud(source, view_subset(source)), max_points=None)
    thinned = "" if len(source) <= MAX_VIEW_POINTS else f" thinned to ~{MAX_VIEW_POINTS:,}"
    notes = [f"single view: a cloud of {len(source):,} points smoothed along their rays"
             f"{thinned}, triangulated as seen "
             f"from its camera ({len(mesh.vertices):,} points, {len(mesh.faces):,} faces, open); "
             "contacts lie on it or on the unseen side of its parts' fitted superquadrics "
             "(GraspPlan.observed says which)"]
    if source.camera is None:
        notes.append("the cloud has no camera position: it was taken as seen from the origin "
                     "(depth sensors give clouds in their own frame)")
    return mesh, notes, source.viewpoint


def single_view_input(source: object) -> ViewInput | None:
    """``plan_grasp``'s entry: a :class:`ViewInput` for a single view (a PointCloud, a
    DepthView, an (N, 3)/(N, 6) array, a ``.xyz``/``.npy``/face-less PLY/depth ``.npz`` path),
    None for a mesh."""
    import time

    start = time.perf_counter()
    path = None
    if isinstance(source, str | PathLike):
        suffix = Path(source).suffix.lower()
        if suffix != ".npz" and not is_point_cloud_file(source):
            return None
        path = str(source)
        source = load_depth(source) if suffix == ".npz" else load_point_cloud(source)
    elif not isinstance(source, PointCloud | DepthView | np.ndarray):
        return None
    to_world = None
    if isinstance(source, DepthView):  # planned in its camera's frame: the pose cannot reach it
        to_world = source.rigid_pose
        source = source.in_camera_frame()
    mesh, notes, camera = reconstruct(source)  # type: ignore[arg-type]
    support = getattr(source, "support", None)
    if support is not None:
        notes.append("single view: the object rests on the given support plane; the parts' "
                     "fits keep from under it")
    return ViewInput(mesh, camera, notes, path, time.perf_counter() - start, support, to_world)
