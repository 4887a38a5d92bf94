"""Grasp synthesis on a part: certified, spaced, on the part, reproducible, honest failures."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp import forceclosure as fc
from handlegrasp.errors import GraspError, InputError
from handlegrasp.forceclosure.quality import task_directions
from handlegrasp.forceclosure.wrenches import edge_wrenches
from handlegrasp.synthesis import ReachFilter, SynthesisConfig

END_MARGIN = SynthesisConfig().end_margin

#: a contact lies on its face's plane to this distance (mesh units, parts ~0.1 long).
PLANE_TOL = 1e-9
#: the reported gravity score equals an LP recomputation to this relative tolerance.
SCORE_RTOL = 1e-5
MU = 0.5
RADIUS = 0.008  # fingertip radius for 3 cm thick handles
#: the two ends of a grasp on a straight 20 cm handle are at least this fraction of its
#: usable length apart (the moment arm against the shake).
ARM_FRACTION = 0.5
#: equal unit squeezes of the chosen grasp leave at most this net wrench (force plus moment
#: over the part's radius): the fingers hold the part instead of pushing it away.
BALANCE_TOL = 0.25

HANDLES = {
    "box": lambda: trimesh.creation.box((0.2, 0.03, 0.03)),
    "cylinder": lambda: trimesh.creation.cylinder(0.015, 0.15, sections=48),
}


def _all(mesh: trimesh.Trimesh) -> np.ndarray:
    return np.arange(len(mesh.faces))


@pytest.mark.parametrize("fingers", [4, 5])
@pytest.mark.parametrize("shape", sorted(HANDLES))
def test_grasp_is_certified_spaced_and_on_the_surface(shape: str, fingers: int) -> None:
    mesh = HANDLES[shape]()
    grasp = fc.synthesize(mesh, _all(mesh), fingers, MU, np.random.default_rng(1),
                          center=np.zeros(3), fingertip_radius=RADIUS)
    contacts, normals = grasp
    assert contacts.shape == normals.shape == (fingers, 3)
    assert fc.is_force_closure(contacts, normals, MU, method="lp")
    tips = contacts + RADIUS * normals  # fingertip ball centres: the balls must not overlap
    gaps = np.linalg.norm(tips[:, None] - tips[None], axis=2)
    assert gaps[~np.eye(fingers, dtype=bool)].min() >= 2 * RADIUS
    # each contact on its face's plane, with that face's outward normal
    fn = mesh.face_normals[grasp.faces]
    assert np.allclose(normals, fn)
    offset = np.einsum("ij,ij->i", contacts - mesh.triangles[grasp.faces][:, 0], fn)
    assert np.abs(offset).max() < PLANE_TOL
    # the 4-edge bound is below (it can equal epsilon up to round-off)
    assert grasp.quality > 0 and grasp.epsilon >= grasp.quality * (1 - SCORE_RTOL)
    assert grasp[0] is contacts and len(grasp) == 2


def test_same_seed_same_grasp_other_seed_other_grasp() -> None:
    mesh = HANDLES["cylinder"]()
    runs = [fc.synthesize(mesh, _all(mesh), 4, MU, np.random.default_rng(s)) for s in (3, 3, 4)]
    assert np.array_equal(runs[0].contacts, runs[1].contacts)
    assert np.array_equal(runs[0].faces, runs[1].faces)
    assert not np.array_equal(runs[0].contacts, runs[2].contacts)


def test_contacts_stay_on_the_given_part() -> None:
    bar = trimesh.creation.box((0.2, 0.03, 0.03))
    ball = trimesh.creation.icosphere(2, 0.05)
    ball.apply_translation([0.0, 0.0, 0.2])
    mesh = trimesh.util.concatenate([bar, ball])
    part = np.arange(len(bar.faces))
    grasp = fc.synthesize(mesh, part, 4, MU, np.random.default_rng(0))
    assert np.isin(grasp.faces, part).all()
    assert np.abs(grasp.contacts[:, 2]).max() <= 0.015 + PLANE_TOL


def _lp_finger_reach(wrenches: np.ndarray, direction: np.ndarray) -> float:
    """max s with s * direction made by edge forces of normal force <= 1 at each finger."""
    from scipy.optimize import linprog

    n, e, _ = wrenches.shape
    a_ub = np.zeros((n, n * e + 1))
    for i in range(n):
        a_ub[i, i * e:(i + 1) * e] = 1.0
    a_eq = np.hstack([wrenches.reshape(-1, 6).T, -direction[:, None]])
    res = linprog(np.r_[np.zeros(n * e), -1.0], A_ub=a_ub, b_ub=np.full(n, np.sqrt(1 + MU**2)),
                  A_eq=a_eq, b_eq=np.zeros(6), bounds=(0, None), method="highs")
    assert res.status == 0
    return float(res.x[-1])


def test_gravity_score_is_the_weight_held_with_unit_force_per_finger() -> None:
    mesh = HANDLES["box"]()
    down = np.array([0.0, 0.0, -1.0])
    grasp = fc.synthesize(mesh, _all(mesh), 4, MU, np.random.default_rng(2), gravity=down,
                          center=np.zeros(3))
    assert grasp.gravity and fc.is_force_closure(*grasp, MU, method="lp")
    w = edge_wrenches(grasp.contacts, grasp.normals, MU, grasp.edges, grasp.center, grasp.scale)
    reach = min(_lp_finger_reach(w, d) for d in task_directions(down))
    assert grasp.quality == pytest.approx(reach, rel=SCORE_RTOL)


def test_reach_filter_rejects_a_crease_narrower_than_the_fingertip() -> None:
    # two blocks 4 mm apart: a 5 mm fingertip cannot touch the faces inside the gap
    left = trimesh.creation.box((0.05, 0.05, 0.05))
    right = left.copy()
    left.apply_translation([-0.027, 0, 0])
    right.apply_translation([0.027, 0, 0])
    mesh = trimesh.util.concatenate([left, right])
    reach = ReachFilter(mesh, 0.005, np.random.default_rng(0))
    inner = np.array([[-0.002, 0.0, 0.0], [0.002, 0.0, 0.0]])
    inner_n = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    outer = np.array([[-0.052, 0.0, 0.0], [0.0, 0.0, 0.025]])
    outer_n = np.array([[-1.0, 0, 0], [0, 0, 1.0]])
    assert not reach(inner, inner_n).any()
    assert reach(outer, outer_n).all()
    # a 1 mm fingertip fits in the gap
    assert ReachFilter(mesh, 0.001, np.random.default_rng(0))(inner, inner_n).all()


def test_a_flat_part_raises_grasp_error_saying_what_was_tried() -> None:
    mesh = HANDLES["box"]()
    top = np.flatnonzero(mesh.face_normals[:, 2] > 0.9)  # one flat side: never force-closure
    with pytest.raises(GraspError, match=r"none closed.*best epsilon") as info:
        fc.synthesize(mesh, top, 4, MU, np.random.default_rng(0), budget=3)
    assert "3 tries" in str(info.value)


@pytest.mark.parametrize("kwargs,needle", [
    ({"fingers": 3}, "fingers"),
    ({"mu": 0.0}, "mu"),
    ({"faces": np.array([10_000])}, "faces"),
    ({"faces": np.array([], dtype=int)}, "faces"),
    ({"gravity": np.zeros(3)}, "gravity"),
    ({"fingertip_radius": -1.0}, "fingertip_radius"),
    ({"budget": 0}, "budget"),
    ({"rng": 0}, "Generator"),
])
def test_synthesize_bad_input(kwargs: dict, needle: str) -> None:
    mesh = HANDLES["box"]()
    args = {"mesh": mesh, "faces": _all(mesh), "fingers": 4, "mu": MU,
            "rng": np.random.default_rng(0)} | kwargs
    with pytest.raises(InputError) as info:
        fc.synthesize(**args)
    assert needle in str(info.value)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("shape", sorted(HANDLES))
def test_gravity_grasp_spreads_balanced_pinches_along_the_handle(shape: str, seed: int) -> None:
    mesh = HANDLES[shape]()
    length = float(np.max(mesh.extents))
    axis = int(np.argmax(mesh.extents))
    grasp = fc.synthesize(mesh, _all(mesh), 4, MU, np.random.default_rng(seed),
                          gravity=np.array([0.0, 0.0, -1.0]) if axis != 2 else np.array(
                              [1.0, 0.0, 0.0]), center=np.zeros(3), fingertip_radius=RADIUS)
    contacts, normals = grasp
    assert fc.is_force_closure(contacts, normals, MU, method="lp")
    along = contacts[:, axis]
    usable = (1.0 - 2.0 * END_MARGIN) * length
    assert np.ptp(along) >= ARM_FRACTION * usable
    assert np.abs(along).max() <= usable / 2 + PLANE_TOL  # clear of the ends
    f = -normals
    net = np.r_[f.sum(axis=0), np.cross(contacts / grasp.scale, f).sum(axis=0)]
    assert np.linalg.norm(net) <= BALANCE_TOL


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_box_contacts_keep_a_fingertip_radius_from_the_edges(seed: int) -> None:
    mesh = HANDLES["box"]()
    half = mesh.extents / 2
    grasp = fc.synthesize(mesh, _all(mesh), 4, MU, np.random.default_rng(seed),
                          gravity=np.array([0.0, 0.0, -1.0]), center=np.zeros(3),
                          fingertip_radius=RADIUS)
    for p, n in zip(*grasp, strict=True):
        across = np.abs(n) < 0.5  # the two in-face coordinates of the contact
        assert np.min(half[across] - np.abs(p[across])) >= RADIUS - PLANE_TOL


#: a thin plate (a spoon's handle) 2 mm thick, a fingertip patch of 6 mm radius: the far side
#: of the plate lies inside the patch's ball but must not count against its flatness.
PLATE = (0.03, 0.02, 0.002)
PATCH = 0.006
FLAT_PLATE = 0.99


def test_flatness_ignores_the_far_side_of_a_thin_part_and_pinches_form_across_it() -> None:
    from handlegrasp.synthesis.contacts import sample_contacts
    from handlegrasp.synthesis.pinch import flat_threshold, flatness, pinch_pairs

    FLAT_MIN = SynthesisConfig().flat_min

    plate = trimesh.creation.box(PLATE)
    tri, fn = np.asarray(plate.triangles), np.asarray(plate.face_normals)
    cloud, cloud_n, _ = sample_contacts(tri, fn, 4000, np.random.default_rng(0))
    top, bottom = np.array([[0.0, 0.0, PLATE[2] / 2]]), np.array([[0.0, 0.0, -PLATE[2] / 2]])
    up, down = np.array([[0.0, 0, 1]]), np.array([[0.0, 0, -1]])
    assert flatness(top, up, cloud, cloud_n, PATCH)[0] > FLAT_PLATE
    assert flatness(bottom, down, cloud, cloud_n, PATCH)[0] > FLAT_PLATE
    # a fingertip on the plate's 2 mm edge straddles the fold: not flat
    edge = np.array([[PLATE[0] / 2, 0.0, 0.0]])
    assert flatness(edge, np.array([[1.0, 0, 0]]), cloud, cloud_n, PATCH)[0] < FLAT_MIN
    # the opposite tips of a pinch across the plate are 2 r + 2 mm apart: a pair still forms
    pts, nrm = np.vstack([top, bottom]), np.vstack([up, down])
    tips = pts + RADIUS * nrm
    pairs, _ = pinch_pairs(pts, nrm, tips, MU, 2 * RADIUS, flat=np.ones(2))
    assert pairs.tolist() == [[0, 1]]
    # on a part curved everywhere the flattest fifth still qualifies
    curved = np.linspace(0.2, 0.6, 100)
    assert np.mean(curved >= flat_threshold(curved)) >= 0.2 - 1e-9
    assert flat_threshold(np.full(10, 0.95)) == FLAT_MIN


def test_reach_needs_a_clear_way_in_along_the_normal() -> None:
    # a floor under a ceiling 2.2 fingertip radii above it: a ball fits on the floor, but
    # no fingertip can come down onto it along the floor's normal
    r = RADIUS
    floor = trimesh.creation.box((0.2, 0.2, 0.01))
    floor.apply_translation([0, 0, -0.005])
    ceiling = trimesh.creation.box((0.2, 0.2, 0.01))
    ceiling.apply_translation([0, 0, 2.2 * r + 0.005])
    open_floor = trimesh.creation.box((0.2, 0.2, 0.01))
    open_floor.apply_translation([0.5, 0, -0.005])
    mesh = trimesh.util.concatenate([floor, ceiling, open_floor])
    reach = ReachFilter(mesh, r, np.random.default_rng(0), density=20000)
    points = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    up = np.array([[0.0, 0, 1], [0.0, 0, 1]])
    assert reach(points, up).tolist() == [False, True]


@pytest.mark.parametrize("seed", range(4))
def test_random_search_keeps_a_balanced_grasp_when_it_finds_one(seed: int) -> None:
    # the structured pinch search switched off, so the random search answers alone
    from handlegrasp.forceclosure.quality import balance

    BALANCE_MAX = SynthesisConfig().balance_max
    mesh = HANDLES["box"]()
    grasp = fc.synthesize(mesh, _all(mesh), 4, MU, np.random.default_rng(seed),
                          gravity=np.array([0.0, 0.0, -1.0]), center=np.zeros(3),
                          config=SynthesisConfig(searches=("random",)))
    assert grasp.tries > 0
    p, n = grasp.contacts, grasp.normals
    off = balance(p[:-1], n[:-1], p[-1:], n[-1:], grasp.center, grasp.scale)
    assert float(off[0]) <= BALANCE_MAX
