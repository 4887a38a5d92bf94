"""Bad input to the harness fails loudly; CoACD runs cached, in a child, with a fallback."""

from __future__ import annotations

import math

import numpy as np
import pytest

import envs
from envs import examples
from envs.decompose import decompose, simplify
from envs.errors import TrialError
from handlegrasp.decomposition import DecompositionError
from handlegrasp.errors import InputError

# Contacts farther than this from the surface are refused (issue 7: "more than 1 cm off").
SURFACE_TOLERANCE = 0.01  # m
# A CoACD attempt given this little time cannot finish: the child is killed and we fall back.
IMPOSSIBLE_TIMEOUT = 1e-3  # s
# Faces (of ~6 mm) cut out of a mesh, so it is open like a scanned mesh (the YCB mug is).
PUNCTURE_EDGE = 0.006  # m
PUNCTURES = 6
# The voxel remesh of an open mesh may be this much bigger than the closed solid (~half a cell).
REMESH_VOLUME_TOLERANCE = 0.15


@pytest.fixture(scope="module")
def config(tmp_path_factory: pytest.TempPathFactory) -> envs.TrialConfig:
    return envs.TrialConfig(cache_dir=str(tmp_path_factory.mktemp("coacd")))


def _pinch():
    return examples.box_pinch()


def test_contact_off_the_surface_is_refused(config) -> None:
    contacts, normals = _pinch()
    contacts = contacts.copy()
    contacts[1, 0] += SURFACE_TOLERANCE * 1.5  # 1.5 cm out from the +x face
    with pytest.raises(TrialError, match=r"contacts \[1\].*within 0.01"):
        envs.run_trial(examples.box(), contacts, normals, config=config)


@pytest.mark.slow
def test_contact_just_off_the_surface_is_accepted(config) -> None:
    contacts, normals = _pinch()
    contacts = contacts + normals * SURFACE_TOLERANCE * 0.5
    env = envs.GraspEnv(examples.box(), contacts, normals, mu=0.8, config=config)
    env.reset()
    assert (env.penetrations() == 0).all()


@pytest.mark.parametrize(
    ("contacts", "normals", "message"),
    [
        (np.full((4, 3), np.nan), np.ones((4, 3)), "NaN"),
        (np.zeros((4, 3)), np.ones((3, 3)), "normals must have the contacts' shape"),
        (np.zeros((4, 2)), np.ones((4, 2)), r"\(n, 3\)"),
        (np.zeros((0, 3)), np.zeros((0, 3)), r"n >= 1"),
        (np.zeros((2, 3)), np.zeros((2, 3)), "non-zero"),
        ([["a", "b", "c"]], [[1, 0, 0]], "numeric"),
    ],
)
def test_malformed_grasps_raise_trial_error(contacts, normals, message, config) -> None:
    with pytest.raises(TrialError, match=message):
        envs.run_trial(examples.box(), contacts, normals, config=config)


def test_trial_error_is_a_value_error() -> None:
    assert issubclass(TrialError, ValueError) and issubclass(TrialError, InputError)


@pytest.mark.parametrize("mu", [0.0, -1.0, math.nan])
def test_bad_mu_raises(mu, config) -> None:
    contacts, normals = _pinch()
    with pytest.raises(TrialError, match="mu"):
        envs.run_trial(examples.box(), contacts, normals, mu=mu, config=config)


@pytest.mark.parametrize(
    "changes",
    [{"timestep": 0.0}, {"control_dt": 0.001}, {"mass": -1.0}, {"up": (0.0, 0.0, 0.0)},
     {"shake_ramp": 2.0}, {"density": math.inf}, {"coacd_attempts": 0}],
)
def test_bad_config_raises(changes) -> None:
    with pytest.raises(TrialError, match="TrialConfig"):
        envs.TrialConfig(**changes)


def test_missing_mesh_file_raises_input_error(tmp_path, config) -> None:
    contacts, normals = _pinch()
    with pytest.raises(InputError):
        envs.run_trial(tmp_path / "nope.stl", contacts, normals, config=config)


@pytest.mark.slow
def test_decomposition_is_cached_and_keyed_by_parameters(config) -> None:
    mesh = examples.mug()
    first = decompose(mesh, config)
    again = decompose(mesh, config)
    assert first.method == "coacd" and not first.fallback and first.n_hulls >= 2
    assert again.cached and again.key == first.key and again.n_hulls == first.n_hulls
    for a, b in zip(first.vertices, again.vertices, strict=True):
        np.testing.assert_array_equal(a, b)
    other = decompose(mesh, config.replace(coacd_threshold=0.2))
    assert other.key != first.key and not other.cached


@pytest.mark.slow
def test_failing_coacd_falls_back_to_the_hull_and_says_so(tmp_path) -> None:
    cfg = envs.TrialConfig(cache_dir=str(tmp_path), coacd_timeout=IMPOSSIBLE_TIMEOUT)
    dec = decompose(examples.box(), cfg)
    assert dec.fallback and dec.method == "convex_hull" and dec.n_hulls == 1
    assert dec.attempts == cfg.coacd_attempts and len(dec.errors) == cfg.coacd_attempts
    assert all("timed out" in e for e in dec.errors)
    # the fallback is recorded in the trial result too, and warned about: never silent
    contacts, normals = _pinch()
    with pytest.warns(envs.DecompositionFallbackWarning, match="timed out"):
        r = envs.run_trial(examples.box(), contacts, normals, mu=0.8, config=cfg)
    assert r.fallback and r.decomposition["method"] == "convex_hull" and r.decomposition["errors"]


def test_failing_coacd_without_fallback_raises(tmp_path) -> None:
    cfg = envs.TrialConfig(
        cache_dir=str(tmp_path), coacd_timeout=IMPOSSIBLE_TIMEOUT, allow_fallback=False
    )
    with pytest.raises(DecompositionError, match="timed out"):
        decompose(examples.box(), cfg)


def test_simplify_caps_the_face_count() -> None:
    import trimesh

    dense = trimesh.creation.icosphere(subdivisions=5)  # 20480 faces
    small = simplify(dense, 2000)
    assert 0 < len(small.faces) <= 2000
    assert np.allclose(small.extents, dense.extents, rtol=0.1)
    # one route whatever is installed, and it says what it did
    assert small.metadata["simplified"] == {
        "method": "vertex_clustering", "faces_in": len(dense.faces), "faces": len(small.faces),
    }
    assert simplify(small, 2000) is small  # small enough already: untouched


# At this CoACD threshold the mug is one hull (its convex hull), which fills the handle's loop.
COARSE_THRESHOLD = 0.4


@pytest.mark.slow
def test_hulls_that_fill_a_gap_of_the_mesh_are_refined(tmp_path) -> None:
    from handlegrasp.geometry import closest_point

    mesh = examples.mug()
    point, _, face = closest_point(mesh, np.array([[examples.MUG_RADIUS, 0, 0]]))
    normal = mesh.face_normals[face]  # on the wall inside the loop, pointing at the handle
    cfg = envs.TrialConfig(cache_dir=str(tmp_path), coacd_threshold=COARSE_THRESHOLD)
    coarse = envs.GraspEnv(mesh, point, normal, mu=0.8, config=cfg.replace(refine_steps=0))
    assert coarse.scene.n_hulls == 1 and not coarse.scene.meta["clear"].all()
    assert envs.reachable(mesh, point, normal, cfg).all()  # the mesh itself leaves room
    env = envs.GraspEnv(mesh, point, normal, mu=0.8, config=cfg)
    assert env.scene.meta["clear"].all() and env.scene.n_hulls > 1
    assert env.scene.meta["coacd_threshold"] < COARSE_THRESHOLD
    env.reset()
    assert (env.penetrations() == 0).all()


def test_hull_mass_properties_match_the_mesh() -> None:
    import trimesh

    from envs.objects import _hull_integrals

    box = trimesh.creation.box(extents=(0.06, 0.06, 0.12))
    box.apply_translation([0.1, 0.0, 0.0])
    volume, com, inertia = _hull_integrals((np.asarray(box.vertices),))
    assert volume == pytest.approx(box.volume, rel=1e-9)
    np.testing.assert_allclose(com, box.center_mass, atol=1e-12)
    np.testing.assert_allclose(inertia, box.moment_inertia, rtol=1e-9, atol=1e-15)


def test_light_objects_get_the_least_mass_and_heavy_ones_their_density() -> None:
    import trimesh

    from envs.objects import mass_properties

    config = envs.TrialConfig()
    pencil = trimesh.creation.box(extents=(0.004, 0.004, 0.18))  # 1.4 g at 500 kg/m^3
    brick = trimesh.creation.box(extents=(0.06, 0.06, 0.12))
    mass, _, inertia = mass_properties(pencil, (), config)
    assert mass == pytest.approx(config.min_mass, rel=1e-9)
    # the box's own inertia at the least mass, plus the scene's tiny isotropic floor (1e-9 m)
    expected = config.min_mass * (2 * 0.004**2 / 12 + 1e-9)
    assert inertia[2, 2] == pytest.approx(expected, rel=1e-9)
    mass, _, _ = mass_properties(brick, (), config)
    assert mass == pytest.approx(brick.volume * config.density, rel=1e-9)
    with pytest.raises(TrialError, match="min_mass"):
        envs.TrialConfig(min_mass=-1.0)



def _punctured(mesh, seed: int = 0):
    """``mesh`` cut into faces of at most PUNCTURE_EDGE, PUNCTURES of them deleted: open."""
    import trimesh

    fine = mesh.subdivide_to_size(PUNCTURE_EDGE)
    drop = np.random.default_rng(seed).choice(len(fine.faces), PUNCTURES, replace=False)
    out = trimesh.Trimesh(fine.vertices, np.delete(fine.faces, drop, axis=0))
    assert not out.is_watertight
    return out


def _winding(vertices: np.ndarray, faces: np.ndarray, point: np.ndarray) -> float:
    """Winding number of a closed mesh around ``point`` (1 inside, 0 outside)."""
    a, b, c = (vertices[faces[:, k]] - point for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", b, c) * la
    den += np.einsum("ij,ij->i", c, a) * lb
    return float(np.sum(2 * np.arctan2(det, den)) / (4 * np.pi))


def test_an_open_mesh_is_remeshed_watertight_with_its_handle_loop_open() -> None:
    # CoACD remeshes a mesh that is not watertight into ~100k faces and then takes minutes (the
    # YCB mug timed out and fell back to one hull): the harness closes it itself, faithfully.
    from handlegrasp.decomposition.prepare import prepare

    mug = examples.mug()
    open_mug = _punctured(mug)
    cfg = envs.TrialConfig()
    v, f, info = prepare(open_mug.vertices, open_mug.faces, cfg.simplify_faces, cfg.remesh_voxels)
    assert info["method"] == "voxel_remesh" and info["watertight"]
    assert info["preprocess_mode"] == "off" and 4 <= len(f) <= 2 * cfg.simplify_faces
    assert info["faces_in"] == len(open_mug.faces) and info["faces"] == len(f)
    assert info["voxel_size"] == pytest.approx(max(open_mug.extents) / cfg.remesh_voxels)
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    assert (uses == 2).all()  # closed: every edge between exactly two triangles
    assert _winding(v, f, np.zeros(3)) == pytest.approx(1.0, abs=1e-6)  # inside the body
    gap = examples.HANDLE_RADIUS - examples.HANDLE_TUBE  # between the wall and the ring
    hole = np.array([examples.MUG_RADIUS + gap / 2, 0.0, 0.0])
    assert abs(_winding(v, f, hole)) < 1e-6  # the handle's loop stays open
    tube = np.array([examples.MUG_RADIUS + examples.HANDLE_RADIUS, 0.0, 0.0])
    assert _winding(v, f, tube) == pytest.approx(1.0, abs=1e-6)  # the handle itself is kept
    solid = abs(float(np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum()))
    assert solid / 6 == pytest.approx(mug.volume, rel=REMESH_VOLUME_TOLERANCE)
    _, _, closed_info = prepare(mug.vertices, mug.faces, cfg.simplify_faces, 64)
    assert closed_info["method"] == "manifold3d" and closed_info["preprocess_mode"] == "off"


@pytest.mark.slow
def test_an_open_mesh_decomposes_without_coacd_remeshing_and_says_how(tmp_path) -> None:
    cfg = envs.TrialConfig(cache_dir=str(tmp_path), simplify_faces=200, remesh_voxels=24)
    box = _punctured(examples.box())
    dec = decompose(box, cfg)
    assert dec.method == "coacd" and not dec.errors
    prep = dec.info()["prepared"]
    assert prep["method"] == "voxel_remesh" and prep["preprocess_mode"] == "off"
    assert prep["faces_in"] == len(box.faces) and prep["coacd_seconds"] > 0
    again = decompose(box, cfg)
    assert again.cached and again.prepared == dec.prepared
    other = cfg.replace(remesh_voxels=32)
    assert other.decomposition_params() != cfg.decomposition_params()  # another cache key
    assert dec.key != decompose_key(box, other)


def decompose_key(mesh, config) -> str:
    from handlegrasp.decomposition import cache_key

    return cache_key(np.asarray(mesh.vertices), np.asarray(mesh.faces),
                     config.decomposition_params())


def test_an_element_an_entity_cannot_find_is_an_internal_trial_error() -> None:
    import mujoco

    from envs.lookup import element_id

    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    assert element_id(model, mujoco.mjtObj.mjOBJ_BODY, "world") == 0
    with pytest.raises(TrialError, match="no mjOBJ_GEOM named 'object/hull_0'"):
        element_id(model, mujoco.mjtObj.mjOBJ_GEOM, "object/hull_0")
