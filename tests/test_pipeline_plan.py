"""plan_grasp: the handle survives any pose and scale, the same seed gives the same plan, the
contacts lie on the handle in the input's coordinates, odd objects and bad arguments."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from handlegrasp import plan_grasp
from handlegrasp.errors import InputError, PlanError
from handlegrasp.geometry import closest_point
from handlegrasp.synth import make_object

# Contacts are points on the mesh surface: allow float noise, relative to the object's size.
ON_SURFACE_RTOL = 1e-6
# Normals are unit vectors, and outward: close to the normal of the face they lie on.
UNIT_ATOL = 1e-9
OUTWARD_MIN_COS = 0.5
# The normalised object frame removes pose and scale up to rounding: plans agree to this,
# relative to the object's size.
POSE_RTOL = 1e-6
# Vertex noise that must not move a single face to another part: 1 um RMS on a 10 cm object,
# relative to the object's size (the segmentation holds to ~1e-3 on the mug).
NOISE_RTOL = 1e-5
# A part counts as "the handle" when most of its area lies on the labelled handle faces.
MAJORITY = 0.5
GRAVITY_SEEDS = range(4)  # plan seeds among which the weight must change some grasp


@pytest.fixture(scope="module")
def mug():
    return make_object("mug", 40)


@pytest.fixture(scope="module")
def mug_plan(mug):
    return plan_grasp(mug.mesh, seed=0)


def closest_faces(mesh: trimesh.Trimesh, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from each point to the mesh surface and the nearest face (exact, brute force)."""
    _, distance, face = closest_point(mesh, points)
    return distance, face


def _handle_share(obj, faces: np.ndarray) -> float:
    """Share of the area of ``faces`` that lies on the object's labelled handle."""
    area = obj.mesh.area_faces[faces]
    return float(area[obj.face_labels[faces] == obj.handle].sum() / area.sum())


def _moved(mesh: trimesh.Trimesh, seed: int) -> tuple[trimesh.Trimesh, np.ndarray, np.ndarray,
                                                       float]:
    rng = np.random.default_rng(seed)
    rotation = Rotation.random(random_state=rng).as_matrix()
    translation = rng.uniform(-5.0, 5.0, 3)
    scale = float(np.exp(rng.uniform(np.log(0.01), np.log(100.0))))
    vertices = scale * mesh.vertices @ rotation.T + translation
    return trimesh.Trimesh(vertices, mesh.faces, process=False), rotation, translation, scale


def test_mug_plan_grasps_the_handle_in_input_coordinates(mug, mug_plan) -> None:
    plan = mug_plan
    assert _handle_share(mug, plan.parts[plan.handle].faces) > MAJORITY
    assert plan.grasp_part == plan.handle and plan.contacts.shape == (4, 3)
    assert plan.force_closure["sufficient"] and plan.force_closure["epsilon"] > 0
    size = float(np.linalg.norm(mug.mesh.extents))
    distance, triangle = closest_faces(mug.mesh, plan.contacts)
    assert distance.max() < ON_SURFACE_RTOL * size
    np.testing.assert_allclose(np.linalg.norm(plan.normals, axis=1), 1.0, atol=UNIT_ATOL)
    cos = np.einsum("ij,ij->i", plan.normals, mug.mesh.face_normals[triangle])
    assert cos.min() > OUTWARD_MIN_COS
    assert np.isin(triangle, plan.parts[plan.handle].faces).all()
    stages = {"load", "frame", "segment", "fit", "handle", "grasp", "total"}
    assert stages <= set(plan.timings) and all(v >= 0 for v in plan.timings.values())


@pytest.mark.parametrize("seed", [1, 2])
def test_pose_and_scale_never_change_the_handle(mug, mug_plan, seed: int) -> None:
    moved, rotation, translation, scale = _moved(mug.mesh, seed)
    # the default fingertip rule is in metres (clipped), not scale-free: scale the tip with it
    plan = plan_grasp(moved, seed=0, fingertip_radius=scale * mug_plan.fingertip_radius)
    assert np.array_equal(np.sort(plan.parts[plan.handle].faces),
                          np.sort(mug_plan.parts[mug_plan.handle].faces))
    size = scale * float(np.linalg.norm(mug.mesh.extents))
    expected = scale * mug_plan.contacts @ rotation.T + translation
    np.testing.assert_allclose(plan.contacts, expected, atol=POSE_RTOL * size)
    np.testing.assert_allclose(plan.normals, mug_plan.normals @ rotation.T, atol=POSE_RTOL)


def _handle_faces(plan) -> np.ndarray:
    return np.sort(plan.parts[plan.handle].faces)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_vertex_noise_never_changes_the_handle(mug, mug_plan, seed: int) -> None:
    size = float(np.linalg.norm(mug.mesh.extents))
    noise = np.random.default_rng(seed).normal(size=mug.mesh.vertices.shape)
    noisy = mug.mesh.vertices + noise * NOISE_RTOL * size / np.sqrt(3)  # RMS NOISE_RTOL * size
    plan = plan_grasp(trimesh.Trimesh(noisy, mug.mesh.faces, process=False), seed=0)
    assert np.array_equal(_handle_faces(plan), _handle_faces(mug_plan))


@pytest.mark.parametrize("seed", [1, 2])
def test_a_float32_round_trip_never_changes_the_handle(mug, mug_plan, seed: int) -> None:
    # Posed first, so the rounding is float32's at the pose's coordinates (up to 1e-4 of the
    # size for a small object far from the origin), not at the mug's own.
    moved, _, _, scale = _moved(mug.mesh, seed)
    rounded = moved.vertices.astype(np.float32).astype(np.float64)
    assert not np.array_equal(rounded, moved.vertices)
    plan = plan_grasp(trimesh.Trimesh(rounded, mug.mesh.faces, process=False), seed=0,
                      fingertip_radius=scale * mug_plan.fingertip_radius)  # as the pose test
    assert np.array_equal(_handle_faces(plan), _handle_faces(mug_plan))


def test_same_seed_same_plan(mug, mug_plan) -> None:
    again = plan_grasp(mug.mesh, seed=0)
    np.testing.assert_array_equal(again.contacts, mug_plan.contacts)
    np.testing.assert_array_equal(again.normals, mug_plan.normals)
    assert again.handle == mug_plan.handle
    other = plan_grasp(mug.mesh, seed=1)
    assert not np.array_equal(other.contacts, mug_plan.contacts)


def test_parts_are_mapped_back_to_the_input(mug, mug_plan) -> None:
    faces = np.concatenate([p.faces for p in mug_plan.parts])
    assert np.array_equal(np.sort(faces), np.arange(len(mug.mesh.faces)))
    handle = mug_plan.parts[mug_plan.handle].superquadric
    points = handle.sample_surface(200, np.random.default_rng(0))
    distance, _ = closest_faces(mug.mesh, points)
    assert np.median(distance) < 0.05 * float(np.linalg.norm(mug.mesh.extents))


def test_to_dict_is_json_with_the_contract_keys(mug_plan) -> None:
    data = json.loads(json.dumps(mug_plan.to_dict()))
    assert {"contacts", "normals", "handle", "parts", "force_closure", "timings"} <= set(data)
    assert {"sufficient", "hull", "epsilon"} <= set(data["force_closure"])
    for part in data["parts"]:
        assert {"n_faces", "superquadric", "code"} <= set(part)
        assert len(part["code"]) == 8
    assert np.allclose(data["contacts"], mug_plan.contacts)


def test_a_sphere_is_its_own_handle() -> None:
    plan = plan_grasp(trimesh.creation.icosphere(3, radius=0.05), seed=0)
    assert plan.handle == plan.grasp_part
    assert plan.force_closure["sufficient"]
    assert not plan.handle_found and plan.no_handle_reason  # ... and no handle


def test_a_flat_plate_gets_a_plan_or_a_clear_error() -> None:
    plate = trimesh.creation.box((0.2, 0.15, 0.004))
    try:
        plan = plan_grasp(plate, seed=0)
    except PlanError as exc:
        assert "tried" in str(exc) or "fitted" in str(exc)
    else:
        assert plan.force_closure["hull"]


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")  # the sheet has no volume
def test_a_single_part_that_no_superquadric_fits_is_still_the_handle() -> None:
    # too thin to fit (coplanar points; a 0.1 mm sheet is fitted by a thin slab), but with one
    # part there is nothing to choose between
    sheet = trimesh.creation.box((0.2, 0.05, 1e-8))
    plan = plan_grasp(sheet, seed=0)
    assert len(plan.parts) == 1 and plan.parts[0].superquadric is None
    assert "coplanar" in plan.parts[0].fit_error  # the reason is carried into the part
    assert plan.handle == plan.grasp_part == 0
    assert plan.force_closure["sufficient"] and plan.force_closure["hull"]


def test_no_closing_grasp_raises_plan_error_saying_what_was_tried() -> None:
    # on a sphere every normal passes through the centre: with almost no friction nothing
    # resists a torque about it, so no grasp closes on any part
    with pytest.raises(PlanError, match="tried part 0"):
        plan_grasp(trimesh.creation.icosphere(2), mu=1e-3, seed=0, budget=50)


@pytest.mark.parametrize("kwargs, match", [
    ({"fingers": 3}, "fingers"),
    ({"fingers": 4.5}, "fingers"),
    ({"mu": 0.0}, "mu"),
    ({"mu": float("nan")}, "mu"),
    ({"gravity": (0.0, 0.0, 0.0)}, "gravity"),
    ({"gravity": (0.0, 1.0)}, "gravity"),
    ({"colour": "red"}, "unknown option"),
])
def test_bad_arguments_raise_input_error(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        plan_grasp(trimesh.creation.icosphere(1), **kwargs)


def test_gravity_is_taken_in_the_input_coordinates(mug, mug_plan) -> None:
    gravity = np.array([0.0, 0.0, -1.0])
    plan = plan_grasp(mug.mesh, seed=0, gravity=gravity)
    # the weight changes the grasp for some seed (seen with point fingertips: with the default
    # 8 mm ones, or on the stretch of this handle standing free of the body with some seeds,
    # the first grasp found happens to hold the weight too)
    changed = []
    for seed in GRAVITY_SEEDS:
        point = plan_grasp(mug.mesh, seed=seed, fingertip_radius=0)
        point_weight = plan_grasp(mug.mesh, seed=seed, gravity=gravity, fingertip_radius=0)
        changed.append(not np.allclose(point_weight.contacts, point.contacts))
    assert any(changed)
    moved, rotation, translation, scale = _moved(mug.mesh, 3)
    moved_plan = plan_grasp(moved, seed=0, gravity=rotation @ gravity * 9.81,
                            fingertip_radius=scale * plan.fingertip_radius)
    size = scale * float(np.linalg.norm(mug.mesh.extents))
    expected = scale * plan.contacts @ rotation.T + translation
    np.testing.assert_allclose(moved_plan.contacts, expected, atol=POSE_RTOL * size)
    assert plan.force_closure["hull"]


def test_default_fingertip_radius_is_the_harness_rule_and_leaves_room(mug, mug_plan) -> None:
    import envs
    from handlegrasp.fingertip import fingertip_radius

    assert mug_plan.fingertip_radius_source == "default rule"
    assert mug_plan.fingertip_radius == fingertip_radius(float(np.max(mug.mesh.extents)))
    # what the harness will build: every contact has a clear start for that fingertip
    assert envs.reachable(mug.mesh, mug_plan.contacts, mug_plan.normals).all()


def test_a_given_fingertip_radius_is_used_and_recorded(mug) -> None:
    plan = plan_grasp(mug.mesh, seed=0, fingertip_radius=0.005)
    assert plan.fingertip_radius == 0.005 and plan.fingertip_radius_source == "given"
    point = plan_grasp(mug.mesh, seed=0, fingertip_radius=0)
    assert point.fingertip_radius == 0.0 and point.fingertip_radius_source == "given"


@pytest.mark.parametrize("radius", [-0.001, float("nan"), float("inf"), "9 mm", True])
def test_a_bad_fingertip_radius_raises_input_error(radius) -> None:
    with pytest.raises(InputError, match="fingertip_radius"):
        plan_grasp(trimesh.creation.icosphere(1, radius=0.05), fingertip_radius=radius)


def test_a_mesh_in_millimetres_is_told_the_default_assumes_metres() -> None:
    plan = plan_grasp(trimesh.creation.icosphere(3, radius=50.0), seed=0)
    assert plan.fingertip_radius_source == "default rule"
    assert any("metres" in note and "fingertip_radius" in note for note in plan.notes)


def test_fit_failures_say_why() -> None:
    from handlegrasp.superquadric.parts import fit_parts_explained

    box = trimesh.creation.box((1.0, 0.5, 0.25))
    top = np.flatnonzero(box.face_normals[:, 2] > 0.5)  # one flat face: coplanar points
    (sq, why), (whole, none) = fit_parts_explained(box, [top, np.arange(len(box.faces))],
                                                    np.random.default_rng(0))
    assert sq is None and "coplanar" in why
    assert whole is not None and none is None


def test_fitted_parts_have_no_fit_error(mug_plan) -> None:
    assert all((p.superquadric is None) == (p.fit_error is not None) for p in mug_plan.parts)


def test_a_part_without_a_superquadric_is_named_in_the_notes(monkeypatch) -> None:
    # A segmenter that cuts one flat side (two coplanar triangles) off a box: no superquadric
    # fits that side, so it can never be chosen, and the plan must say so rather than stay quiet.
    from handlegrasp.segmentation.api import SEGMENTERS, Segmenter

    class OneSide(Segmenter):
        def segment_graph(self, graph):
            v, f = graph.vertices, graph.faces
            normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
            return (normals @ normals[0] > 0.5).astype(np.int64)

    monkeypatch.setitem(SEGMENTERS, "one-side", OneSide)
    box = trimesh.creation.box((0.2, 0.1, 0.05))
    plan = plan_grasp(box, seed=0, segment={"method": "one-side"})
    side = next(i for i, p in enumerate(plan.parts) if len(p.faces) == 2)
    assert plan.parts[side].superquadric is None and plan.parts[side].fit_error
    assert plan.handle != side
    assert any(note.startswith(f"part {side} (2 faces) has no superquadric") and
               plan.parts[side].fit_error in note for note in plan.notes)


def test_the_strategy_follows_the_handles_shape(mug_plan) -> None:
    assert mug_plan.strategy == "loop"  # a mug's handle joins the body at both ends
    assert json.loads(json.dumps(mug_plan.to_dict()))["strategy"] == "loop"
    hammer = plan_grasp(make_object("hammer", 40).mesh, seed=0)
    assert hammer.strategy == "bar"
    ball = plan_grasp(trimesh.creation.icosphere(3, radius=0.05), seed=0)
    assert ball.strategy == "body"


def test_an_unknown_strategy_is_refused(mug_plan) -> None:
    with pytest.raises(InputError, match="strategy must be one of"):
        dataclasses.replace(mug_plan, strategy="wrap")
