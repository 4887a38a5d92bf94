"""The Ray executor on a local Ray instance (as CI runs it): the same trials as in this process,
record for record, and a Ray task whose worker dies is recorded as a crash."""

from __future__ import annotations

import os
import sys

import pytest

from benchmarks.executors import RayExecutor, SerialExecutor, WorkerCrash
from benchmarks.runner import BenchConfig, run_bench

ray = pytest.importorskip("ray", reason="the Ray executor needs the 'distributed' extra")

RAY_CPUS = 2
OBJECTS = 2
# Fields that must agree between a Ray run and a serial run of the same trials: MuJoCo and the
# planners are deterministic under a seed, so the outcome is the same wherever it runs.
SAME = ("status", "success", "lifted", "reason", "seed", "contacts", "executed_contacts")


@pytest.fixture(scope="module")
def ray_executor():
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    if ray.is_initialized():
        pytest.skip("a Ray instance is already running in this process")
    # Ray workers cannot import this test module: ship its functions by value
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    ex = RayExecutor(workers=RAY_CPUS)
    yield ex
    ex.close()
    assert not ray.is_initialized()


def _square(x: int) -> int:
    return x * x


def _die(x: int) -> int:
    if x == 1:
        os._exit(3)
    return x


def test_ray_maps_like_serial(ray_executor) -> None:
    items = list(range(5))
    got = dict(ray_executor.map_unordered(_square, items))
    assert got == dict(SerialExecutor().map_unordered(_square, items))
    assert ray_executor.describe()["workers"] == RAY_CPUS


def test_ray_worker_death_is_a_crash_record(ray_executor) -> None:
    got = dict(ray_executor.map_unordered(_die, [0, 1, 2]))
    assert got[0] == 0 and got[2] == 2
    assert isinstance(got[1], WorkerCrash) and "worker died" in str(got[1])


@pytest.mark.slow
def test_ray_bench_matches_serial(ray_executor, tmp_path) -> None:
    common = dict(corpora=("synthetic",), planners=("random",), trials=1, limit=OBJECTS,
                  replays=False, gallery=0)
    on_ray = run_bench(BenchConfig(out=str(tmp_path / "ray"), executor="ray", **common),
                       progress=False, log=lambda _: None)
    here = run_bench(BenchConfig(out=str(tmp_path / "serial"), workers=1, **common),
                     progress=False, log=lambda _: None)
    assert on_ray.summary["machine"]["executor"] == "ray"
    a = {r["key"]: r for r in on_ray.records}
    b = {r["key"]: r for r in here.records}
    assert set(a) == set(b) and len(a) == OBJECTS
    for key in a:
        for field in SAME:
            assert a[key][field] == b[key][field], (key, field)
    assert {r["pid"] for r in a.values()}.isdisjoint({os.getpid()})  # ran in Ray workers
