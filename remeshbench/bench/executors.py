"""Where tasks run: a local pool or a Dask cluster; the same record for a task either way.

A task is one method on one mesh at one target (:class:`~remeshbench.bench.plan.Task`). Each runs
in its own child process (:func:`~remeshbench.bench.isolation.run_isolated`), so a crash or a hang
is a recorded status, and its output is evaluated against the input
(:func:`remeshbench.metrics.evaluate` with ``details=True``, one
:class:`~remeshbench.metrics.Reference` per mesh). :func:`run_task` turns that into one row of
``records.csv``; the executors only decide where and how many at a time:

- :class:`LocalExecutor`: a thread pool of ``jobs`` threads, each waiting on its own child
  process (the method's work happens in the child, so threads are enough); evaluation happens
  in the parent, one at a time per mesh.
- :class:`DaskExecutor`: the same :func:`run_task` on Dask workers (an existing scheduler, or a
  ``LocalCluster`` of ``jobs`` single-threaded worker processes); each mesh is sent once.

``run(tasks, on_record, concurrency)`` calls ``on_record(record)`` in the calling thread as each
task finishes, so records are appended by one writer in finishing order.
"""

from __future__ import annotations

import concurrent.futures
import logging
import math
import threading

from ..metrics import METRICS, Reference, evaluate
from ..metrics.validity import validity_problems
from ..results import VALUE_STATUSES, Status, utc_timestamp
from .isolation import run_isolated
from ..results.outputs import INPUT_MESH, OUTPUT_MESH

__all__ = ["run_task", "unavailable_record", "LocalExecutor", "DaskExecutor", "make_executor"]


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def _search_columns(run) -> dict:
    """The size-knob search fields (docs/competitors.md, "Matched sizes"), read with defaults so
    that a worker without them still gives a record: from the RunResult, else from
    info["size_search"]."""
    info = run.info if isinstance(run.info, dict) else {}
    search = info.get("size_search") if isinstance(info.get("size_search"), dict) else {}
    tries = getattr(run, "knob_tries", None) or search.get("tries") or []
    search_seconds = getattr(run, "search_seconds", None)
    if not _finite(search_seconds):
        search_seconds = search.get("search_seconds", run.seconds)
    ran = run.status != Status.UNAVAILABLE and _finite(run.seconds)
    return {"search_seconds": search_seconds,
            "knob": getattr(run, "knob", None) or search.get("knob") or "",
            "tries": len(tries) if tries else (1 if ran else 0),
            "knob_tries": list(tries)}


def unavailable_record(task) -> dict:
    """The record of a task whose method cannot run here (not run at all)."""
    return {**task.id_columns(), "status": Status.UNAVAILABLE, "error": task.unavailable_reason,
            "tries": 0, "finished_at": utc_timestamp(), "info": {}, "details": {}, "knob_tries": []}


def run_task(task, vertices, faces, reference=None, lock=None) -> dict:
    """Run one task isolated and evaluate its output; never raises for a failing method.

    Parameters
    ----------
    task : Task
    vertices : (n, 3) float64
    faces : (m, 3) int64
    reference : Reference or callable () -> Reference, optional
        The evaluation reference of this mesh (built here when None).
    lock : threading.Lock, optional
        Held while evaluating (one evaluation per mesh at a time in a thread pool).

    Returns
    -------
    dict
        One row of ``records.csv`` (:func:`remeshbench.results.record_columns`).
    """
    if not task.available:
        return unavailable_record(task)
    run = run_isolated(task.name, vertices, faces, params=task.params,
                       target_vertices=task.target, timeout=task.timeout,
                       memory_mb=task.memory_mb)
    record = {**task.id_columns(), "status": run.status, "error": run.error,
              "seconds": run.seconds, "wall_seconds": run.wall_seconds,
              "peak_rss_mb": run.peak_rss_mb, "info": run.info, "details": {},
              **_search_columns(run)}
    if run.method_version:
        record["method_version"] = run.method_version
    if run.vertices is not None:  # the writer keeps them (results.outputs), never in the CSV
        record[OUTPUT_MESH], record[INPUT_MESH] = (run.vertices, run.faces), (vertices, faces)
        try:
            with lock or _NoLock():
                ref = reference() if callable(reference) else reference
                if ref is None:
                    ref = Reference((vertices, faces))
                kwargs = {"seed": task.seed, "target_vertices": task.target, "details": True}
                if task.samples:
                    kwargs["samples"] = task.samples
                row = evaluate(ref, (run.vertices, run.faces), **kwargs)
        except Exception as exc:  # noqa: BLE001 -- the run goes on; the row says why
            record.update(status=Status.EXCEPTION,
                          error=f"evaluation failed: {type(exc).__name__}: {exc}")
            row = {}
        record["details"] = {k: v for k, v in row.items() if k not in METRICS}
        record.update({k: v for k, v in row.items() if k in METRICS and k != "target_vertices"})
        if row and record["status"] in VALUE_STATUSES:
            why = validity_problems(row)
            if why:
                record.update(status=Status.INVALID_OUTPUT, error=why)
            elif record["status"] == Status.OK and task.window:
                lo, hi = task.window
                n = row.get("vertices")
                if _finite(n) and not lo * task.target <= n <= hi * task.target:
                    record.update(status=Status.TARGET_NOT_REACHED,
                                  error=f"{int(n)} vertices, outside the window "
                                        f"[{lo:g}, {hi:g}] x {task.target}")
    record["finished_at"] = utc_timestamp()
    return record


class _NoLock:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class LocalExecutor:
    """Tasks on this machine, ``jobs`` child processes at a time.

    Parameters
    ----------
    meshes : dict
        mesh id -> :class:`~remeshbench.bench.plan.BenchMesh`.
    jobs : int
    """

    name = "local"

    def __init__(self, meshes: dict, jobs: int):
        self.meshes, self.jobs = meshes, max(1, int(jobs))
        self._refs: dict = {}
        self._locks: dict = {}
        self._guard = threading.Lock()
        self._left: dict = {}

    def describe(self) -> dict:
        return {"executor": "local", "jobs": self.jobs}

    def _reference(self, mesh_id):
        def build():
            if mesh_id not in self._refs:  # called under the mesh's lock
                mesh = self.meshes[mesh_id]
                self._refs[mesh_id] = Reference((mesh.vertices, mesh.faces))
            return self._refs[mesh_id]

        return build

    def _one(self, task):
        with self._guard:
            lock = self._locks.setdefault(task.mesh, threading.Lock())
        mesh = self.meshes[task.mesh]
        record = run_task(task, mesh.vertices, mesh.faces, self._reference(task.mesh), lock)
        with self._guard:  # drop a mesh's reference once its last task is done
            self._left[task.mesh] -= 1
            if self._left[task.mesh] == 0:
                self._refs.pop(task.mesh, None)
        return record

    def run(self, tasks, on_record, concurrency: int | None = None) -> None:
        """Run ``tasks``, at most ``concurrency`` (default ``jobs``) at a time."""
        tasks = list(tasks)
        with self._guard:
            for t in tasks:
                self._left[t.mesh] = self._left.get(t.mesh, 0) + 1
        width = max(1, min(concurrency or self.jobs, len(tasks) or 1))
        if width == 1:
            for t in tasks:
                on_record(self._one(t))
            return
        pool = concurrent.futures.ThreadPoolExecutor(width, thread_name_prefix="remeshbench-task")
        try:
            futures = [pool.submit(self._one, t) for t in tasks]
            for future in concurrent.futures.as_completed(futures):
                on_record(future.result())
        finally:
            # on Ctrl-C: start nothing new; the tasks in flight finish in their own processes
            pool.shutdown(wait=True, cancel_futures=True)

    def close(self) -> None:
        self._refs.clear()


_WORKER_REFS: dict = {}  # mesh checksum -> Reference, per Dask worker process


def _dask_run_task(task, mesh):
    """run_task on a Dask worker, with a small per-worker cache of references."""
    vertices, faces = mesh

    def reference():
        if task.mesh_sha256 not in _WORKER_REFS:
            while len(_WORKER_REFS) >= 4:
                _WORKER_REFS.pop(next(iter(_WORKER_REFS)))
            _WORKER_REFS[task.mesh_sha256] = Reference((vertices, faces))
        return _WORKER_REFS[task.mesh_sha256]

    return run_task(task, vertices, faces, reference)


class DaskExecutor:
    """Tasks on a Dask cluster.

    Parameters
    ----------
    meshes : dict
        mesh id -> BenchMesh.
    jobs : int
        Workers of the LocalCluster (ignored with ``scheduler``).
    scheduler : str, optional
        Address of an existing scheduler (``tcp://host:8786``); a LocalCluster otherwise.
    """

    name = "dask"

    def __init__(self, meshes: dict, jobs: int, scheduler: str | None = None):
        from dask.distributed import Client, LocalCluster  # optional third-party (the dask extra)

        self.meshes, self.jobs, self.scheduler = meshes, max(1, int(jobs)), scheduler
        self._cluster = None
        if scheduler:
            self.client = Client(scheduler)
        else:
            # one thread per worker: each worker waits on one child process at a time
            self._cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1,
                                         processes=True, dashboard_address=None,
                                         memory_limit=0, silence_logs=logging.ERROR)
            self.client = Client(self._cluster)
        self._scattered: dict = {}

    def describe(self) -> dict:
        workers = self.client.scheduler_info().get("workers", {})
        return {"executor": "dask", "scheduler": self.scheduler or "LocalCluster",
                "workers": len(workers),
                "threads": sum(w.get("nthreads", 0) for w in workers.values())}

    def _mesh(self, mesh_id):
        if mesh_id not in self._scattered:
            mesh = self.meshes[mesh_id]
            [self._scattered[mesh_id]] = self.client.scatter([(mesh.vertices, mesh.faces)],
                                                             hash=False)
        return self._scattered[mesh_id]

    def run(self, tasks, on_record, concurrency: int | None = None) -> None:
        from dask.distributed import as_completed  # optional third-party (the dask extra)

        tasks = list(tasks)
        if concurrency == 1:  # timing tasks: one at a time on the whole cluster
            for t in tasks:
                on_record(self.client.submit(_dask_run_task, t, self._mesh(t.mesh),
                                             pure=False).result())
            return
        futures = [self.client.submit(_dask_run_task, t, self._mesh(t.mesh), pure=False)
                   for t in tasks]
        try:
            for future in as_completed(futures):
                on_record(future.result())
        finally:
            for future in futures:
                future.cancel()

    def close(self) -> None:
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(kind: str, meshes: dict, jobs: int, scheduler: str | None = None):
    """The executor named ``kind`` ("local" or "dask")."""
    if kind == "dask":
        return DaskExecutor(meshes, jobs, scheduler)
    return LocalExecutor(meshes, jobs)
