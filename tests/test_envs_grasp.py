"""The harness takes the planner's grasp value (issue 16, item 5): a ``handlegrasp.Grasp`` at every
entry, as it is, or contacts and normals arrays validated once into one."""

from __future__ import annotations

import numpy as np
import pytest

import envs
from benchmarks.corpora.base import BenchObject
from benchmarks.planners import PlannedGrasp, Planner
from benchmarks.trial import TrialTask, run_task
from envs import examples
from envs.decompose import decompose
from envs.errors import TrialError
from envs.scene import as_grasp
from handlegrasp.geometry import closest_point
from handlegrasp.grasp import Grasp

# The bench records executed contacts rounded to 6 decimals (benchmarks.trial._json_array).
RECORD_ROUNDING = 1e-6  # m


@pytest.fixture(scope="module")
def config(tmp_path_factory: pytest.TempPathFactory) -> envs.TrialConfig:
    return envs.TrialConfig(cache_dir=str(tmp_path_factory.mktemp("coacd")))


def test_arrays_become_the_grasp_a_planner_would_make() -> None:
    contacts, normals = examples.box_pinch()
    grasp = as_grasp(contacts, 3.0 * normals)
    assert isinstance(grasp, Grasp)
    np.testing.assert_array_equal(grasp.normals, Grasp.normalised(contacts, normals).normals)
    assert as_grasp(grasp) is grasp  # a Grasp is taken as it is, not validated again


def test_arrays_without_normals_are_refused(config) -> None:
    contacts, _ = examples.box_pinch()
    with pytest.raises(TrialError, match="got no normals"):
        envs.run_trial(examples.box(), contacts, config=config)
    with pytest.raises(TrialError, match="got no contacts"):
        envs.reachable(examples.box(), None, config=config)


@pytest.mark.parametrize("entry", ["run_trial", "GraspEnv", "build_scene", "reachable"])
def test_a_grasp_and_normals_together_are_refused(entry: str, config) -> None:
    contacts, normals = examples.box_pinch()
    grasp = Grasp(contacts, normals)
    box = examples.box()
    with pytest.raises(TrialError, match="not a Grasp and normals"):
        if entry == "run_trial":
            envs.run_trial(box, grasp, normals, config=config)
        elif entry == "GraspEnv":
            envs.GraspEnv(box, grasp, normals, config=config)
        elif entry == "build_scene":
            envs.build_scene(box, grasp, normals, mu=0.5, config=config)
        else:
            envs.reachable(box, grasp, normals, config)


def test_reachable_takes_a_grasp(config) -> None:
    mesh = examples.mug()
    pinch, pinch_normals = examples.mug_handle_grasp(mesh)
    loop, _, face = closest_point(mesh, np.array([[examples.MUG_RADIUS, 0, 0]]))
    contacts = np.r_[loop, pinch]  # the first inside the handle's loop, pointing at the handle
    normals = np.r_[mesh.face_normals[face], pinch_normals]
    rigid = config.replace(adapt_radius=False)  # the nominal finger does not fit in the loop
    want = envs.reachable(mesh, contacts, normals, rigid)
    assert not want[0] and want[1:].all()
    got = envs.reachable(mesh, Grasp.normalised(contacts, normals), config=rigid)
    np.testing.assert_array_equal(got, want)


@pytest.mark.slow
def test_a_grasp_runs_the_trial_its_arrays_run(config) -> None:
    contacts, normals = examples.box_pinch()
    box = examples.box()
    seeded = config.replace(seed_perturbation=0.001)  # the contacts' noise, drawn from the seed
    decompose(box, seeded)  # cached: both trials report the same decomposition facts
    by_arrays = envs.run_trial(box, contacts, normals, mu=0.8, seed=3, config=seeded)
    by_grasp = envs.run_trial(box, Grasp.normalised(contacts, normals), mu=0.8, seed=3,
                              config=seeded)
    for name in by_arrays.__dataclass_fields__:
        if name != "wall_time":
            np.testing.assert_array_equal(getattr(by_grasp, name), getattr(by_arrays, name),
                                          err_msg=name)


class _BoxPinch(Planner):
    """The box pinch, whatever the mesh; ``observed`` flags its contacts (None: all seen)."""

    name = "test-box-pinch"

    def __init__(self, observed: np.ndarray | None = None) -> None:
        self.observed = observed

    def plan(self, mesh, **kw) -> PlannedGrasp:  # noqa: ANN001
        return PlannedGrasp(*examples.box_pinch(), observed=self.observed)


# a contact on a fitted unseen side is a guess: the flags reach the simulator (issue 15)
@pytest.mark.parametrize("observed", [None, np.array([False, True, True, True])])
def test_the_bench_passes_the_executed_grasp_to_the_simulator(observed) -> None:
    box = examples.box()
    obj = BenchObject(corpus="test", name="box", category="box", vertices=box.vertices,
                      faces=box.faces)
    seen: list[object] = []

    def simulate(mesh, grasp, **kw) -> envs.TrialResult:  # noqa: ANN001
        seen.append(grasp)
        return envs.TrialResult(success=True, lifted=True, reason="held", displacement=0.0,
                                rotation=0.0, sim_time=0.0, wall_time=0.0)

    record = run_task(TrialTask(key="k", obj=obj, planner=_BoxPinch(observed), trial=0, seed=1,
                                simulator=simulate, mass_model="volume"))
    assert record["status"] == "ok", record["error"]
    (grasp,) = seen
    assert isinstance(grasp, Grasp)
    np.testing.assert_array_equal(grasp.observed, np.ones(4, bool) if observed is None
                                  else observed)
    np.testing.assert_allclose(grasp.contacts, record["executed_contacts"], atol=RECORD_ROUNDING)
    np.testing.assert_allclose(grasp.normals, record["executed_normals"], atol=RECORD_ROUNDING)
    assert not np.allclose(grasp.contacts, examples.box_pinch()[0])  # the hand was misplaced
