"""A thin part seen from one side gets the back of a slab: known answers.

A plate 4 mm thick seen face on is fitted by a sheet on its seen face (no fitted back behind
it), so no grasp closes on the fitted unseen sides; the slab's back (the seen faces pushed
along their rays) gives the pinch across the plate's thickness. Views are rendered exactly by
the benchmark's numpy z-buffer (:func:`benchmarks.views.rasterise`).
"""

from __future__ import annotations

import numpy as np
import trimesh

from benchmarks.views import intrinsics, look_at, rasterise
from handlegrasp import plan_grasp
from handlegrasp.depth import DepthView
from handlegrasp.geometry import line_crossings
from handlegrasp.superquadric import Superquadric
from handlegrasp.view_completion import _ray_depths, complete_view
from handlegrasp.view_slab import THIN_BACK, back_gap, slab_back
from handlegrasp.view_surface import grid_mesh

# slab_back moves points along exact rays: float rounding only (metres)
RAY_ATOL = 1e-12
# The plate's fingertip radius (m) and thickness (m).
RADIUS = 0.008
THICKNESS = 0.004
# A guessed contact on the plate's slab lies THIN_BACK radii behind the seen face, which the
# exact rendering puts on the plate's face (the depth smoothing moves it under a millimetre).
BEHIND_ATOL = 1e-3
# The finger closing along a guessed contact's normal meets the true plate within this (m).
REACH_M = 0.03


def _view(mesh: trimesh.Trimesh, elevation_deg: float, azimuth_deg: float,
          target: np.ndarray, distance: float = 0.5) -> DepthView:
    e, a = np.radians(elevation_deg), np.radians(azimuth_deg)
    eye = target + distance * np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a),
                                        np.sin(e)])
    K = intrinsics((240, 320))
    pose = look_at(eye, target)
    return DepthView(rasterise(mesh.vertices, mesh.faces, pose, K, (240, 320)), K, pose)


def _plate() -> trimesh.Trimesh:
    """An upright plate 3 cm wide, 4 mm thick (along y), 14 cm tall, standing on z = 0."""
    plate = trimesh.creation.box((0.03, THICKNESS, 0.14))
    plate.apply_translation([0, 0, 0.07])
    return plate


def test_slab_back_lies_behind_on_the_same_rays() -> None:
    wall = trimesh.creation.box((0.1, 0.1, 0.01))
    view = _view(wall, 70.0, 30.0, np.zeros(3))
    seen = grid_mesh(view)
    faces = np.arange(len(seen.faces))
    back, back_faces = slab_back(seen, faces, view.camera, 0.005)
    front = np.asarray(seen.vertices)[np.unique(np.asarray(seen.faces))]
    ray_front = front - view.camera
    ray_back = back - view.camera
    # the same rays, 5 mm further along them
    assert np.allclose(np.linalg.norm(ray_back, axis=1) - np.linalg.norm(ray_front, axis=1),
                       0.005, atol=RAY_ATOL)
    assert np.allclose(np.cross(ray_front, ray_back), 0.0, atol=RAY_ATOL)
    slab = trimesh.Trimesh(back, back_faces, process=False)
    towards = view.camera - np.asarray(slab.triangles_center)
    assert (np.einsum("ij,ij->i", np.asarray(slab.face_normals), towards) < 0).all()


def _gap(view: DepthView, sq: Superquadric) -> float:
    seen = grid_mesh(view)
    candidate = sq.to_mesh(16)
    depth = _ray_depths(np.asarray(candidate.triangles_center), np.asarray(seen.vertices),
                        np.asarray(seen.vertex_normals), view.camera)
    return back_gap(candidate, depth, view.camera)


def _sheet() -> Superquadric:
    """A sheet 1 mm thick on the plate's seen face (y = +2 mm): the fit of a face seen alone."""
    return Superquadric.from_parts(size=(0.015, 0.0005, 0.07), shape=(0.2, 0.2),
                                   position=(0.0, THICKNESS / 2, 0.07))


def test_back_gap_tells_a_sheet_from_a_ball() -> None:
    ball = trimesh.creation.icosphere(4, radius=0.05)
    ball_model = Superquadric.from_parts(size=(0.05, 0.05, 0.05), shape=(1.0, 1.0))
    # the ball's own model: its back lies most of a diameter behind the seen cap
    assert _gap(_view(ball, 60.0, 0.0, np.zeros(3)), ball_model) > 0.05
    # a sheet on the plate's seen face: no back to speak of
    plate_view = _view(_plate(), 60.0, 90.0, np.array([0.0, 0.0, 0.07]))
    assert abs(_gap(plate_view, _sheet())) < THIN_BACK * RADIUS


def test_an_upright_plate_seen_face_on_is_pinched_across_its_thickness() -> None:
    plate = _plate()
    view = _view(plate, 60.0, 90.0, np.array([0.0, 0.0, 0.07]))
    plan = plan_grasp(view, seed=0, gravity=(0, 0, -1), fingertip_radius=RADIUS)
    assert any("got the back of a slab" in n for n in plan.notes)
    obs = plan.observed
    assert obs.any() and (~obs).any()
    # the guessed contacts are on the slab: behind the plate's seen face (y = +2 mm) by the
    # slab's thickness along their rays, facing away from the camera
    ray = plan.contacts[~obs] - view.camera
    ray /= np.linalg.norm(ray, axis=1)[:, None]
    front = plan.contacts[~obs] - (THIN_BACK * RADIUS) * ray
    assert np.allclose(front[:, 1], THICKNESS / 2, atol=BEHIND_ATOL)
    assert (np.einsum("ij,ij->i", plan.normals[~obs], ray) > 0).all()
    # a pinch across the thickness: seen and guessed contacts push against each other, and a
    # guessed finger closing along its line meets the plate
    assert (plan.normals[obs] @ plan.normals[~obs].T).min() < -0.9
    hits, _ = line_crossings(plate, plan.contacts[~obs], plan.normals[~obs], REACH_M)
    assert not np.isnan(hits).any()
    assert plan.force_closure["hull"]


def test_without_slabs_the_thin_plate_keeps_no_back() -> None:
    plate = _plate()
    view = _view(plate, 60.0, 90.0, np.array([0.0, 0.0, 0.07]))
    seen = grid_mesh(view)
    faces = np.arange(len(seen.faces))
    sheet = _sheet()
    plain = complete_view(seen, [faces], [sheet], view.camera, RADIUS)
    slabbed = complete_view(seen, [faces], [sheet], view.camera, RADIUS, slabs=True)
    assert len(plain.fitted_faces(0)) == 0 and plain.slabs == ()
    assert slabbed.slabs == (0,) and len(slabbed.fitted_faces(0)) == len(faces)
