"""The random n-th-finger search under a constraint (``on``, ``count_on``): the braced grasp's
fallback where the pinch search finds no opposing pair to build its sets from."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh

from handlegrasp import forceclosure as fc
from handlegrasp.errors import GraspError
from handlegrasp.synthesis import SynthesisConfig, SynthesizedGrasp, spread_seeds
from handlegrasp.synthesis.pinch_search import PinchSearch
from handlegrasp.synthesis.problem import check_synthesis

MU = 0.5  # a pinch pair needs two normals at least 180 - 2 atan(MU) = 126.9 degrees apart
RADIUS = 0.006  # fingertip radius (m)
DOWN = np.array([0.0, 0.0, -1.0])
RANDOM_ONLY = dataclasses.replace(SynthesisConfig(), searches=("random",))


def _tetrahedron() -> tuple[trimesh.Trimesh, np.ndarray, np.ndarray]:
    """A regular tetrahedron of 14 cm edges, subdivided to 256 faces, and its lower half (the
    faces below its centre, on all four sides) as ``on``: its face normals are 109.5 degrees
    apart, so no two contacts anywhere on it oppose within the friction cone (no pinch pair),
    and yet four contacts, one per side, close it. Returns the mesh, ``on`` and all faces."""
    corners = 0.05 * np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    mesh = trimesh.Trimesh(corners, [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    mesh.fix_normals()
    mesh = mesh.subdivide().subdivide().subdivide()
    lower = np.flatnonzero(mesh.triangles_center[:, 2] < 0.0)
    return mesh, lower, np.arange(len(mesh.faces))


def _synth(mesh: trimesh.Trimesh, faces: np.ndarray, fingers: int, seed: int,
           **kwargs: object) -> SynthesizedGrasp:
    return fc.synthesize(mesh, faces, fingers, MU, np.random.default_rng(seed), gravity=DOWN,
                         center=mesh.center_mass, fingertip_radius=RADIUS, **kwargs)


def test_the_pinch_search_finds_nothing_on_the_tetrahedron() -> None:
    mesh, lower, everything = _tetrahedron()
    rng = np.random.default_rng(0)
    problem = check_synthesis(mesh, everything, 4, MU, rng, gravity=DOWN,
                              center=mesh.center_mass, edges=8, fingertip_radius=RADIUS,
                              config=SynthesisConfig(), on=lower, count_on=2)
    proposal = PinchSearch().propose(problem, rng)
    assert proposal.candidates == ()
    assert "with 2 of its 4 contacts on the 128 faces" in proposal.why


@pytest.mark.parametrize("fingers", [4, 5])
def test_the_random_search_keeps_exactly_count_on_contacts_for_every_count(fingers: int) -> None:
    mesh, lower, everything = _tetrahedron()
    for count_on in range(1, fingers + 1):
        grasp = _synth(mesh, everything, fingers, 0, on=lower, count_on=count_on)
        assert grasp.tries >= 1  # the random search found it, not the pinch search
        assert len(grasp.contacts) == fingers
        assert np.count_nonzero(np.isin(grasp.faces, lower)) == count_on
        assert fc.is_force_closure(grasp.contacts, grasp.normals, MU, method="lp")
        assert fc.is_force_closure_sufficient(grasp.contacts, grasp.normals, MU,
                                              center=mesh.center_mass, scale=grasp.scale)


def test_the_constrained_random_search_is_deterministic_under_a_seed() -> None:
    mesh, lower, everything = _tetrahedron()
    first, again = (_synth(mesh, everything, 4, 7, on=lower, count_on=2) for _ in range(2))
    np.testing.assert_array_equal(first.contacts, again.contacts)
    np.testing.assert_array_equal(first.faces, again.faces)
    assert first.quality == again.quality


@pytest.mark.parametrize("count_on", [1, 2, 3, 4])
def test_the_random_search_alone_honours_the_constraint_on_a_handle(count_on: int) -> None:
    # a 12 x 8 x 10 cm box and, 4 cm beside it, a 10 cm bar of 1.6 cm square section
    box = trimesh.creation.box((0.12, 0.08, 0.10))
    bar = trimesh.creation.box((0.016, 0.016, 0.10))
    bar.apply_translation([0.108, 0.0, 0.0])
    mesh = trimesh.util.concatenate([box, bar])
    bar_faces = np.arange(len(box.faces), len(mesh.faces))
    grasp = _synth(mesh, np.arange(len(mesh.faces)), 4, 0, on=bar_faces, count_on=count_on,
                   config=RANDOM_ONLY)
    assert np.count_nonzero(np.isin(grasp.faces, bar_faces)) == count_on
    assert fc.is_force_closure(grasp.contacts, grasp.normals, MU, method="lp")


def test_no_faces_beside_on_says_so() -> None:
    mesh, _, everything = _tetrahedron()
    with pytest.raises(GraspError, match="with 2 of them on the 256 faces of `on`.* on the "
                                         "other 0: 0 seed sets tested"):
        _synth(mesh, everything, 4, 0, on=everything, count_on=2)


def test_spread_seeds_keep_their_quota_inside() -> None:
    rng = np.random.default_rng(3)
    points = rng.normal(size=(200, 3))
    normals = points / np.linalg.norm(points, axis=1, keepdims=True)
    inside = points[:, 0] > 0.5
    for quota in range(4):
        seeds = spread_seeds(points, normals, 3, 0.1, rng, within=inside, quota=quota)
        assert seeds is not None and len(set(seeds.tolist())) == 3
        assert np.count_nonzero(inside[seeds]) == quota
        gaps = np.linalg.norm(points[seeds][:, None] - points[seeds][None], axis=2)
        assert gaps[np.triu_indices(3, 1)].min() >= 0.1
    assert spread_seeds(points, normals, 3, 0.1, rng, within=np.zeros(200, bool), quota=1) is None


def _brace_on(mesh: trimesh.Trimesh, handle: np.ndarray) -> tuple[SynthesizedGrasp, bool, str]:
    """``brace`` (default tuning) of a grasp on ``handle`` alone, its score set to 0: a handle
    that holds nothing of the weight, which any braced grasp replaces."""
    from handlegrasp.brace import brace

    rng = np.random.default_rng(0)

    def synth(surface: trimesh.Trimesh, faces: np.ndarray, **kwargs: object) -> SynthesizedGrasp:
        return fc.synthesize(surface, faces, 4, MU, rng, gravity=DOWN, center=mesh.center_mass,
                             fingertip_radius=RADIUS, **kwargs)

    weak = dataclasses.replace(synth(mesh, handle), quality=0.0)
    rest = np.setdiff1d(np.arange(len(mesh.faces)), handle)
    return brace(weak, synth, mesh, [handle, rest], [0], None, 4, None)


def test_brace_falls_back_on_the_random_search_where_no_pinch_set_closes() -> None:
    mesh, lower, _ = _tetrahedron()
    grasp, braced, note = _brace_on(mesh, lower)
    assert braced and grasp.tries >= 1  # a random set
    assert f"{np.count_nonzero(np.isin(grasp.faces, lower))} of the 4 contacts" in note


def test_brace_asks_the_random_search_only_when_no_pinch_set_closes_for_any_count() -> None:
    box = trimesh.creation.box((0.12, 0.08, 0.10))
    bar = trimesh.creation.box((0.016, 0.016, 0.10))
    bar.apply_translation([0.108, 0.0, 0.0])
    mesh = trimesh.util.concatenate([box, bar])
    grasp, braced, _ = _brace_on(mesh, np.arange(len(box.faces), len(mesh.faces)))
    assert braced and grasp.tries == 0  # the pinch search's set
