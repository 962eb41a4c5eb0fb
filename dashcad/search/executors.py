"""Where a sweep's or a search's designs are built: in this process (``-j 1``), in a pool
of long-lived local worker processes (``-j N``, the default), or on a Dask distributed
cluster (``--executor dask --scheduler ADDRESS``).

Each worker process imports dashcad once and builds design after design (no interpreter
start per design; its caches stay warm). Every executor runs the same function on the
same items, so results do not depend on where they ran; ``map`` yields ``(index,
result)`` as items finish, with an exception object as the result of an item whose
worker died.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from dashcad.errors import DashcadError
from dashcad.mujoco_env import load_mujoco

EXECUTORS = ("local", "dask")


class WorkerDied(RuntimeError):
    """The process running an item died (it crashed twice, or the cluster gave up on it)."""


def warm(parent_pid: int | None = None) -> None:
    """Import what every build needs, once per worker process; with ``parent_pid`` (a
    local worker), die with the sweep that started it, even when it is killed with -9."""
    if parent_pid is not None:
        from dashcad.export.coacd_worker import die_with_parent
        os.environ["DASHCAD_PARENT_PID"] = str(parent_pid)
        die_with_parent()
    load_mujoco()
    import manifold3d  # noqa: F401
    import trimesh  # noqa: F401
    import yourdfpy  # noqa: F401

    import dashcad.build  # noqa: F401


class InlineExecutor:
    """Everything in this process, one item after another."""

    workers = 1
    lock = "file"
    name = "inline"

    def map(self, fn: Callable, items: list) -> Iterator[tuple[int, Any]]:
        for i, item in enumerate(items):
            try:
                result = fn(item)
            except Exception as e:  # noqa: BLE001 - reported as the item's result
                result = e
            yield i, result

    def close(self) -> None:
        pass


class LocalExecutor:
    """``workers`` long-lived processes on this machine, each running one item at a time.
    A worker that dies takes only its own item with it: the worker is restarted and the
    item tried once more, then reported as :class:`WorkerDied`."""

    lock = "file"
    name = "local"

    def __init__(self, workers: int):
        self.workers = workers
        self._lanes: list[ProcessPoolExecutor | None] = [None] * workers

    def _lane(self, k: int) -> ProcessPoolExecutor:
        if self._lanes[k] is None:
            ctx = multiprocessing.get_context("spawn")  # a clean interpreter, as on a cluster node
            self._lanes[k] = ProcessPoolExecutor(1, mp_context=ctx, initializer=warm,
                                                  initargs=(os.getpid(),))
        return self._lanes[k]

    def map(self, fn: Callable, items: list) -> Iterator[tuple[int, Any]]:
        todo = list(range(len(items)))[::-1]
        tries = dict.fromkeys(todo, 0)
        running: dict = {}  # future -> (lane, item index)

        def feed(k: int) -> None:
            if todo:
                i = todo.pop()
                running[self._lane(k).submit(fn, items[i])] = (k, i)

        for k in range(self.workers):
            feed(k)
        while running:
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                k, i = running.pop(fut)
                try:
                    result = fut.result()
                except BrokenProcessPool:
                    self._lanes[k].shutdown(wait=False)
                    self._lanes[k] = None
                    tries[i] += 1
                    if tries[i] < 2:
                        todo.append(i)
                        feed(k)
                        continue
                    result = WorkerDied("the worker process died building this design (twice)")
                except Exception as e:  # noqa: BLE001 - reported as the item's result
                    result = e
                feed(k)
                yield i, result

    def close(self) -> None:
        for k, lane in enumerate(self._lanes):
            if lane is not None:
                lane.shutdown(wait=True, cancel_futures=True)
                self._lanes[k] = None


class DaskExecutor:
    """Items as tasks on a Dask distributed cluster: the scheduler at ``address``, or,
    without one, a local cluster of ``workers`` single-threaded worker processes.
    Every worker must run this dashcad version and see the same files (the designs, the
    params folder, the output folder and the collision cache) at the same paths."""

    lock = "dask"
    name = "dask"

    def __init__(self, address: str | None, workers: int = 2, retries: int = 1):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise DashcadError("--executor dask needs Dask distributed\n"
                               "  fix:  pip install 'dashcad[dask]' (or pip install 'dask[distributed]')") from None
        self.retries, self._cluster = retries, None
        try:
            if address is None:
                self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                             host="127.0.0.1", dashboard_address=None)
                address = self._cluster.scheduler_address
            self.client = Client(address, timeout="20s")
        except (OSError, TimeoutError) as e:
            self.close()
            raise DashcadError(f"cannot reach the Dask scheduler at {address}: {e}\n"
                               "  fix:  start one with 'dask scheduler' and workers with "
                               "'dask worker ADDRESS', then pass --scheduler tcp://HOST:8786") from None
        self.address = address
        self._check_versions()
        self.workers = max(1, sum(w.get("nthreads", 1) for w in self.client.scheduler_info()["workers"].values()))

    def _check_versions(self) -> None:
        versions = self.client.run(_version)
        here = _version()
        wrong = {w: v for w, v in versions.items() if v != here}
        if wrong:
            self.close()
            raise DashcadError(f"the Dask workers run other dashcad code: {wrong} (here: {here})\n"
                               "  fix:  install this dashcad on every worker (pip install -e . from the same commit)")

    def map(self, fn: Callable, items: list) -> Iterator[tuple[int, Any]]:
        from distributed import as_completed
        futures = {self.client.submit(fn, item, pure=False, retries=self.retries): i for i, item in enumerate(items)}
        for fut in as_completed(futures):
            i = futures[fut]
            if fut.status == "error":
                yield i, WorkerDied(f"the Dask task failed: {fut.exception()!r}")
            else:
                yield i, fut.result()
            fut.release()

    def close(self) -> None:
        client = getattr(self, "client", None)
        if client is not None:
            client.close()
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def _version() -> str:
    from dashcad import __version__ as v
    from dashcad.fingerprint import code_fingerprint
    return f"{v} (code {code_fingerprint()})"


def executor(kind: str, jobs: int | None, scheduler: str | None = None):
    """The executor the CLI's ``--executor`` / ``-j`` / ``--scheduler`` ask for."""
    n = jobs or os.cpu_count() or 1
    if kind == "dask":
        return DaskExecutor(scheduler, n)
    if scheduler is not None:
        raise DashcadError("--scheduler is an address of a Dask cluster\n  fix:  add --executor dask")
    return InlineExecutor() if n == 1 else LocalExecutor(n)
