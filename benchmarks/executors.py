"""Where trials run: in this process, in a local process pool, or as Ray tasks.

An executor maps a function over items and yields ``(index, result)`` as each finishes, in
completion order. The function (here :func:`benchmarks.trial.run_task`) never raises; an
exception in place of a result means the worker itself died (a segfault, a C++ abort, the OOM
killer): the local pool then restarts and reruns what was in flight one item at a time, so an
item whose worker dies again while it runs alone is the culprit, reported with a
:class:`WorkerCrash`, and the others finish normally.
"""

from __future__ import annotations

import os
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from benchmarks.errors import BenchError
from handlegrasp.errors import MissingExtraError, choices

__all__ = ["Executor", "SerialExecutor", "LocalExecutor", "RayExecutor", "WorkerCrash",
           "make_executor", "EXECUTORS"]

EXECUTORS = ("local", "ray")

#: times Ray runs a task whose worker died before it is recorded as a crash
MAX_STRIKES = 2


class WorkerCrash(RuntimeError):
    """The worker process running an item died."""


class Executor(ABC):
    """Maps a picklable function over items, yielding ``(index, result)`` as they finish."""

    name = ""
    workers = 1

    @abstractmethod
    def map_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]
                      ) -> Iterator[tuple[int, Any]]:
        """Yield ``(index, fn(items[index]))``, or ``(index, exception)`` when a worker died."""

    def close(self) -> None:  # noqa: B027 - most executors hold nothing
        """Release workers (idempotent)."""

    def describe(self) -> dict[str, Any]:
        return {"executor": self.name, "workers": self.workers}

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SerialExecutor(Executor):
    """Runs every item in this process, in order (tests, debugging, one core)."""

    name = "serial"

    def map_unordered(self, fn, items):  # noqa: ANN001, ANN201
        for i, item in enumerate(items):
            yield i, fn(item)


def _init_worker() -> None:
    """One thread per worker process: the pool already uses every core (torch, OpenBLAS and
    OpenMP read these when they are first imported, which is after this runs)."""
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ[var] = "1"


class LocalExecutor(Executor):
    """A pool of ``workers`` processes on this machine (default: every core).

    Keeps at most ``workers`` items in flight, so that when a worker dies only the items that
    were running are suspects; they are rerun one at a time before the rest continues.
    """

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = int(workers or os.cpu_count() or 1)
        if self.workers < 1:
            raise BenchError(f"workers must be >= 1, got {workers}")
        self._pool: Any = None

    def _new_pool(self) -> Any:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        # spawn: torch and MuJoCo threads do not survive fork reliably
        return ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn"),
                                   initializer=_init_worker)

    def map_unordered(self, fn, items):  # noqa: ANN001, ANN201
        from collections import deque
        from concurrent.futures import FIRST_COMPLETED, wait
        from concurrent.futures.process import BrokenProcessPool

        pending = deque(range(len(items)))
        suspects: deque[int] = deque()  # in flight when a worker died: rerun one at a time
        running: dict[Any, int] = {}
        alone: int | None = None  # the suspect running by itself
        if self._pool is None:
            self._pool = self._new_pool()
        while pending or suspects or running:
            if suspects:
                if not running:
                    alone = suspects.popleft()
                    running[self._pool.submit(fn, items[alone])] = alone
            else:
                alone = None
                while pending and len(running) < self.workers:
                    i = pending.popleft()
                    running[self._pool.submit(fn, items[i])] = i
            done, _ = wait(list(running), return_when=FIRST_COMPLETED)
            broken = False
            for fut in done:
                i = running.pop(fut)
                try:
                    result = fut.result()
                except BrokenProcessPool:
                    broken = True
                    if i == alone:  # it ran by itself and its worker died again: the culprit
                        yield i, WorkerCrash("the worker process died while running this item "
                                             "(twice: once with others, once alone)")
                    else:
                        suspects.append(i)
                    continue
                yield i, result
            if broken:
                suspects.extend(running.values())  # they died with the pool
                running.clear()
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = self._new_pool()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class RayExecutor(Executor):
    """Ray tasks, on a local instance (started here with ``workers`` CPUs) or on the cluster at
    ``address`` (``"auto"`` or ``host:port``). Every node needs this project installed.

    Needs the ``distributed`` extra (``pip install 'handlegrasp[distributed]'``).
    """

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None) -> None:
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        try:
            import ray
        except ImportError as exc:
            raise MissingExtraError(
                "--executor ray needs Ray: pip install 'handlegrasp[distributed]'"
            ) from exc
        self._ray = ray
        self.address = address
        self._started = False
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                      "ignore_reinit_error": True}
            if address:
                ray.init(address=address, **kwargs)
            else:
                ray.init(num_cpus=int(workers or os.cpu_count() or 1), **kwargs)
                self._started = True
        self.workers = int(ray.cluster_resources().get("CPU", 1))

    def map_unordered(self, fn, items):  # noqa: ANN001, ANN201
        ray = self._ray
        remote = ray.remote(num_cpus=1, max_retries=MAX_STRIKES - 1)(fn)
        refs = {remote.remote(item): i for i, item in enumerate(items)}
        while refs:
            done, _ = ray.wait(list(refs), num_returns=1)
            for ref in done:
                i = refs.pop(ref)
                try:
                    result = ray.get(ref)
                except ray.exceptions.WorkerCrashedError as exc:
                    result = WorkerCrash(f"the Ray worker died while running this item "
                                         f"({MAX_STRIKES} attempts): {exc}")
                except Exception as exc:  # RayTaskError (an import failure on a node...)
                    text = str(exc).strip().splitlines()
                    result = WorkerCrash(f"the Ray task failed: {type(exc).__name__}: "
                                         f"{text[-1] if text else ''}")
                yield i, result

    def describe(self) -> dict[str, Any]:
        out = super().describe()
        out["address"] = self.address or "local"
        out["nodes"] = len(self._ray.nodes())
        return out

    def close(self) -> None:
        if self._started and self._ray.is_initialized():
            self._ray.shutdown()
            self._started = False


def make_executor(name: str, *, workers: int | None = None, address: str | None = None) -> Executor:
    """``"local"`` (a process pool; ``workers=1`` runs in this process) or ``"ray"``."""
    if name == "local":
        if workers == 1:
            return SerialExecutor()
        return LocalExecutor(workers)
    if name == "ray":
        return RayExecutor(address, workers)
    if name == "serial":
        return SerialExecutor()
    raise BenchError(f"unknown executor {name!r}; valid: {choices(EXECUTORS)}")
