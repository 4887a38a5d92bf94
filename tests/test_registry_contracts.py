"""One contract for every registered planner, segmenter and corpus (dm_control's suite test).

The parameters are read from the registries at collection time, so a newly registered entry is
tested without anyone adding it here: its spec (name and description), determinism under a
seed, and clean errors on bad input. Meshes are small (the first synthetic mug); corpora give
one object and skip where their data is not on this machine.
"""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest
import trimesh

from benchmarks.corpora import CORPORA, BenchObject, Corpus, get_corpus
from benchmarks.errors import BenchError
from benchmarks.planners import PLANNERS, Budget, PlannedGrasp, Planner, get_planner
from handlegrasp.errors import HandleGraspError, InputError
from handlegrasp.geometry import closest_point
from handlegrasp.segmentation import SEGMENTERS, Segmenter, segment, segmenter
from handlegrasp.segmentation.api import _load_builtin

_load_builtin()  # registers the segmenters that load lazily (coacd), as segment() does

FINGERS = 4
MU = 0.5
SEED = 3
SETS = 20  # a small budget keeps the sampling planners fast; the contract is not about quality
FINGERTIP = 0.006  # m, inside the harness's 4-12 mm rule for a 12 cm mug
ON_SURFACE = 1e-6  # m: a contact lies on the mesh (plan_grasp maps back from a unit frame)
UNIT = 1e-9  # normals are unit vectors to rounding
# every corpus object is in metres: a realistic object is between a coin and a chair
EXTENT_RANGE = (0.01, 1.0)
#: segmenters that run CoACD for real (a child process, seconds each)
SLOW_SEGMENTERS = {"coacd"}

#: a mesh with no area: every planner and segmenter must refuse it with a clean error
FLAT = trimesh.Trimesh([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], [[0, 1, 2], [1, 2, 3]],
                       process=False)


@pytest.fixture(scope="module")
def mug() -> trimesh.Trimesh:
    return get_corpus("synthetic").objects(1)[0].mesh()


def _plan(name: str, mesh: trimesh.Trimesh, seed: int = SEED) -> PlannedGrasp:
    planner = get_planner(name, Budget(sets=SETS))
    return planner.plan(mesh, fingers=FINGERS, mu=MU, gravity=np.array([0.0, 0.0, -1.0]),
                        rng=np.random.default_rng(seed), seed=seed, fingertip_radius=FINGERTIP)


# --- planners -------------------------------------------------------------------------------

@pytest.mark.parametrize("name", list(PLANNERS))
def test_planner_spec(name: str) -> None:
    cls = PLANNERS[name]
    assert issubclass(cls, Planner) and cls.name == name
    assert isinstance(cls.description, str) and cls.description.strip()
    planner = get_planner(name, Budget(sets=SETS))
    assert planner.budget == Budget(sets=SETS)
    # the runner ships planners to worker processes and Ray tasks
    again = pickle.loads(pickle.dumps(planner))
    assert type(again) is cls and again.budget == planner.budget


@pytest.mark.parametrize("name", list(PLANNERS))
def test_planner_is_deterministic_under_a_seed(name: str, mug: trimesh.Trimesh) -> None:
    first, second = _plan(name, mug), _plan(name, mug)
    assert isinstance(first, PlannedGrasp)
    assert first.contacts.shape == first.normals.shape == (FINGERS, 3)
    np.testing.assert_array_equal(first.contacts, second.contacts)
    np.testing.assert_array_equal(first.normals, second.normals)
    assert json.dumps(first.info, sort_keys=True, default=str) == json.dumps(
        second.info, sort_keys=True, default=str)
    near, _, _ = closest_point(mug, first.contacts)
    assert np.linalg.norm(near - first.contacts, axis=1).max() < ON_SURFACE
    assert np.abs(np.linalg.norm(first.normals, axis=1) - 1.0).max() < UNIT
    json.dumps(first.info, default=str)  # recorded in the trial's JSON line


@pytest.mark.parametrize("name", list(PLANNERS))
def test_planner_refuses_a_mesh_without_area_cleanly(name: str) -> None:
    # a HandleGraspError is recorded as a planning failure; anything else would be a crash
    with pytest.raises(HandleGraspError) as info:
        _plan(name, FLAT)
    assert isinstance(info.value, ValueError) and "area" in str(info.value)


def test_unknown_planner_lists_the_registered_ones() -> None:
    with pytest.raises(BenchError) as info:
        get_planner("no-such-planner")
    assert all(repr(name) in str(info.value) for name in PLANNERS)


# --- segmenters -----------------------------------------------------------------------------

def _segmenter_params() -> list:
    return [pytest.param(name, marks=pytest.mark.slow) if name in SLOW_SEGMENTERS else name
            for name in SEGMENTERS]


@pytest.mark.parametrize("name", list(SEGMENTERS))
def test_segmenter_spec(name: str) -> None:
    cls = SEGMENTERS[name]
    assert issubclass(cls, Segmenter) and cls.name == name
    assert cls.__doc__ and cls.__doc__.strip()
    assert isinstance(segmenter(name), cls)  # the defaults are a valid configuration


@pytest.mark.parametrize("name", _segmenter_params())
def test_segmenter_is_deterministic(name: str, mug: trimesh.Trimesh) -> None:
    first, second = segment(mug, method=name), segment(mug, method=name)
    assert first.shape == (len(mug.faces),) and first.dtype == np.int64
    np.testing.assert_array_equal(first, second)
    # labels are 0..k-1, every one used
    np.testing.assert_array_equal(np.unique(first), np.arange(first.max() + 1))


@pytest.mark.parametrize("name", list(SEGMENTERS))
def test_segmenter_refuses_bad_input_cleanly(name: str) -> None:
    with pytest.raises(InputError, match="no_such_option"):
        segmenter(name, no_such_option=1)
    with pytest.raises(InputError):
        segment(object(), method=name)
    bad = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, np.nan]])
    with pytest.raises(InputError):
        segment(trimesh.Trimesh(bad, [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]],
                                process=False), method=name)


# --- corpora --------------------------------------------------------------------------------

def _corpus(name: str) -> Corpus:
    corpus = CORPORA[name]()
    if not corpus.available():
        pytest.skip(f"corpus {name!r} is not on this machine ({CORPORA[name].description})")
    return corpus


@pytest.mark.parametrize("name", list(CORPORA))
def test_corpus_spec(name: str) -> None:
    cls = CORPORA[name]
    assert issubclass(cls, Corpus) and cls.name == name
    assert isinstance(cls.description, str) and cls.description.strip()
    assert isinstance(cls().available(), bool)


@pytest.mark.parametrize("name", list(CORPORA))
def test_corpus_first_object_is_fixed_and_in_metres(name: str) -> None:
    first = _corpus(name).objects(1)
    again = CORPORA[name]().objects(1)
    assert len(first) == len(again) == 1
    obj, twin = first[0], again[0]
    assert isinstance(obj, BenchObject) and obj.corpus == name and obj.uid == twin.uid
    np.testing.assert_array_equal(obj.vertices, twin.vertices)
    np.testing.assert_array_equal(obj.faces, twin.faces)
    extent = float(np.max(np.ptp(obj.vertices, axis=0)))
    assert EXTENT_RANGE[0] <= extent <= EXTENT_RANGE[1], extent
    if obj.labelled:
        assert len(obj.handle_faces()) > 0
    json.dumps(obj.describe())  # recorded with each trial


@pytest.mark.parametrize("name", list(CORPORA))
def test_corpus_limit_zero_gives_no_objects(name: str) -> None:
    assert _corpus(name).objects(0) == []


def test_unknown_corpus_lists_the_registered_ones(tmp_path) -> None:
    with pytest.raises(BenchError) as info:
        get_corpus(str(tmp_path / "no-such-folder"))
    assert all(repr(name) in str(info.value) for name in CORPORA)
