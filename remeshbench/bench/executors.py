"""Where tasks run: a local pool or a Dask cluster; the same record for a task either way.

A task is one method on one mesh at one target (:class:`~remeshbench.bench.plan.Task`). Each runs
in its own process (:func:`~remeshbench.bench.isolation.run_isolated`: a fresh fork of the
method's warm fork server), so a crash or a hang is a recorded status, and its output is evaluated
against the input (:func:`remeshbench.metrics.evaluate` with ``details=True``, one
:class:`~remeshbench.metrics.Reference` per mesh). :func:`run_task` turns that into one row of
``records.csv``; the executors only decide where and how many at a time:

- :class:`LocalExecutor`: a thread pool of ``jobs`` threads, each waiting on its own task process
  (the method's work happens there, so threads are enough); meshes are read when their first task
  starts and released after their last (:class:`~remeshbench.bench.mesh_store.MeshStore`);
  outputs are evaluated in ``jobs`` evaluator processes, each mesh by one of them, which builds
  its Reference once per run (:class:`~remeshbench.bench.evaluator.EvaluatorPool`).
- :class:`DaskExecutor`: the same :func:`run_task` on Dask workers (an existing scheduler, or a
  ``LocalCluster`` of ``jobs`` single-threaded worker processes), each worker with its own fork
  servers and evaluator process (holding the last few meshes' references); each mesh is sent
  once, when its first task is submitted, and dropped after its last; a bounded number of tasks
  is in flight.

``run(tasks, on_record, concurrency, hint)`` calls ``on_record(record)`` in the calling thread as
each task finishes, so records are appended by one writer in finishing order; ``hint(task)``
gives the task's size-search start (:mod:`~remeshbench.bench.knob_cache`) when it is started.
"""

from __future__ import annotations

import concurrent.futures
import logging
import math
import threading
import time

from ..metrics import METRICS, Reference, evaluate
from ..metrics.validity import validity_problems
from ..results import VALUE_STATUSES, Status, utc_timestamp
from ..results.outputs import INPUT_MESH, OUTPUT_MESH
from .evaluator import EvaluatorPool
from .forkserver import ForkServerPool
from .isolation import run_isolated
from .mesh_store import MeshStore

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


def _no_hint(task):
    return None


def run_task(task, vertices, faces, reference=None, lock=None, *, knob_hint=None,
             pool=None, evaluator=None) -> dict:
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
    knob_hint : dict, optional
        Where the method's size search starts (:meth:`KnobTable.hint`).
    pool : ForkServerPool, optional
        The fork servers to run the task in (default: this process's).
    evaluator : callable (vertices, faces, **kwargs) -> dict, optional
        Evaluates the output instead of :func:`~remeshbench.metrics.evaluate` here (the local
        executor's evaluator processes); ``reference`` and ``lock`` are then unused.

    Returns
    -------
    dict
        One row of ``records.csv`` (:func:`remeshbench.results.record_columns`), carrying the
        output and input meshes for the writer to keep (:mod:`remeshbench.results.outputs`).
    """
    if not task.available:
        return unavailable_record(task)
    started = time.perf_counter()
    run = run_isolated(task.name, vertices, faces, params=task.params,
                       target_vertices=task.target, timeout=task.timeout,
                       memory_mb=task.memory_mb, window=task.window,
                       wall_timeout=task.wall_timeout, knob_hint=knob_hint, pool=pool)
    record = {**task.id_columns(), "status": run.status, "error": run.error,
              "seconds": run.seconds, "wall_seconds": run.wall_seconds,
              "cpu_seconds": run.cpu_seconds, "peak_rss_mb": run.peak_rss_mb, "info": run.info,
              "details": {}, **_search_columns(run)}
    if run.method_version:
        record["method_version"] = run.method_version
    if run.vertices is not None:  # the writer keeps them (results.outputs), never in the CSV
        record[OUTPUT_MESH], record[INPUT_MESH] = (run.vertices, run.faces), (vertices, faces)
        t_eval = time.perf_counter()
        kwargs = {"seed": task.seed, "target_vertices": task.target, "details": True}
        if task.samples:
            kwargs["samples"] = task.samples
        try:
            if evaluator is not None:
                row = evaluator(run.vertices, run.faces, **kwargs)
            else:
                with lock or _NoLock():
                    ref = reference() if callable(reference) else reference
                    if ref is None:
                        ref = Reference((vertices, faces))
                    row = evaluate(ref, (run.vertices, run.faces), **kwargs)
        except Exception as exc:  # noqa: BLE001 -- the run goes on; the row says why
            record.update(status=Status.EXCEPTION,
                          error=f"evaluation failed: {type(exc).__name__}: {exc}")
            row = {}
        record["eval_seconds"] = time.perf_counter() - t_eval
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
    record["task_seconds"] = time.perf_counter() - started
    record["finished_at"] = utc_timestamp()
    return record


def _failed_record(task, exc, started: float) -> dict:
    """The record of a task whose input could not be read again (its file changed or went)."""
    return {**task.id_columns(), "status": Status.EXCEPTION, "tries": 0,
            "error": f"input mesh not readable again: {type(exc).__name__}: {exc}",
            "task_seconds": time.perf_counter() - started, "finished_at": utc_timestamp(),
            "info": {},
            "details": {}, "knob_tries": []}


class _NoLock:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class LocalExecutor:
    """Tasks on this machine, ``jobs`` task processes at a time.

    Parameters
    ----------
    meshes : dict
        mesh id -> :class:`~remeshbench.bench.plan.BenchMesh`.
    jobs : int
    """

    name = "local"

    def __init__(self, meshes: dict, jobs: int):
        self.meshes, self.jobs = meshes, max(1, int(jobs))
        self.evaluators = EvaluatorPool(self.jobs)
        self.store = MeshStore(meshes, on_release=self.evaluators.drop)
        self.pool = ForkServerPool()

    def describe(self) -> dict:
        return {"executor": "local", "jobs": self.jobs, "isolation": "fork server per method"}

    def stats(self) -> dict:
        """What the run cost around the tasks: meshes read again, references, fork servers."""
        return {**self.store.describe(), "references_built": self.evaluators.references,
                "reference_seconds": self.evaluators.reference_seconds,
                "metrics_cpu": self.evaluators.cpu_seconds,
                "evaluators_started": self.evaluators.started,
                "fork_servers_started": self.pool.started}

    def _one(self, task, hint):
        started = time.perf_counter()
        try:
            vertices, faces = self.store.acquire(task.mesh)
        except Exception as exc:  # noqa: BLE001 -- ChecksumError, MeshFileError, OSError
            self.store.done(task.mesh)
            return _failed_record(task, exc, started)

        def evaluate(out_vertices, out_faces, **kwargs):
            return self.evaluators.evaluate(task.mesh, lambda: self.store.acquire(task.mesh),
                                            out_vertices, out_faces, **kwargs)[0]

        try:
            return run_task(task, vertices, faces, knob_hint=hint(task), pool=self.pool,
                            evaluator=evaluate)
        finally:
            self.store.done(task.mesh)  # the last task of a mesh releases it

    def run(self, tasks, on_record, concurrency: int | None = None, hint=None) -> None:
        """Run ``tasks`` in their order, at most ``concurrency`` (default ``jobs``) at a time."""
        tasks = list(tasks)
        hint = hint or _no_hint
        self.store.expect(tasks)
        width = max(1, min(concurrency or self.jobs, len(tasks) or 1))
        if width == 1:
            for t in tasks:
                on_record(self._one(t, hint))
            return
        pool = concurrent.futures.ThreadPoolExecutor(width, thread_name_prefix="remeshbench-task")
        try:
            # submitted in order; the pool starts them in that order as threads free up
            futures = [pool.submit(self._one, t, hint) for t in tasks]
            for future in concurrent.futures.as_completed(futures):
                on_record(future.result())
        except BaseException:
            # Ctrl-C (or a store failure): start nothing new and end the tasks in flight (their
            # fork servers kill them); they are not recorded, so --resume runs them again
            pool.shutdown(wait=False, cancel_futures=True)
            self.pool.close()
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    def close(self) -> None:
        self.evaluators.close()
        self.pool.close()


_WORKER_EVALUATOR = None  # per Dask worker process: its evaluator process
_WORKER_MESHES: list = []  # mesh checksums its evaluator holds, oldest first
_WORKER_MESHES_KEPT = 4


def _dask_run_task(task, mesh, hint=None):
    """run_task on a Dask worker. The worker evaluates in an evaluator process of its own, as
    the local executor does, holding the references of the last few meshes it saw (the tasks of
    a mesh are submitted together); a worker does not know a mesh's last task."""
    global _WORKER_EVALUATOR
    vertices, faces = mesh
    if _WORKER_EVALUATOR is None:
        import atexit

        _WORKER_EVALUATOR = EvaluatorPool(1)
        atexit.register(_WORKER_EVALUATOR.close)
    key = task.mesh_sha256
    if key in _WORKER_MESHES:
        _WORKER_MESHES.remove(key)
    _WORKER_MESHES.append(key)
    while len(_WORKER_MESHES) > _WORKER_MESHES_KEPT:
        _WORKER_EVALUATOR.drop(_WORKER_MESHES.pop(0))

    def evaluate(out_vertices, out_faces, **kwargs):
        return _WORKER_EVALUATOR.evaluate(key, lambda: (vertices, faces), out_vertices,
                                          out_faces, **kwargs)[0]

    return run_task(task, vertices, faces, knob_hint=hint, evaluator=evaluate)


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
        self.store = MeshStore(meshes)
        self._cluster = None
        if scheduler:
            self.client = Client(scheduler)
        else:
            # one thread per worker: each worker waits on one task process at a time
            self._cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1,
                                         processes=True, dashboard_address=None,
                                         memory_limit=0, silence_logs=logging.ERROR)
            self.client = Client(self._cluster)
        self._scattered: dict = {}
        self._left: dict = {}

    def describe(self) -> dict:
        workers = self.client.scheduler_info().get("workers", {})
        return {"executor": "dask", "scheduler": self.scheduler or "LocalCluster",
                "workers": len(workers),
                "threads": sum(w.get("nthreads", 0) for w in workers.values()),
                "isolation": "fork server per method and worker"}

    def stats(self) -> dict:
        return self.store.describe()

    def _threads(self) -> int:
        workers = self.client.scheduler_info().get("workers", {})
        return max(1, sum(w.get("nthreads", 0) for w in workers.values()))

    def _submit(self, task, hint):
        """Submit one task; its mesh is read (if released) and sent at its mesh's first task."""
        if task.mesh not in self._scattered:
            [self._scattered[task.mesh]] = self.client.scatter(
                [self.store.acquire(task.mesh)], hash=False)
        return self.client.submit(_dask_run_task, task, self._scattered[task.mesh], hint(task),
                                  pure=False)

    def _finished(self, task) -> None:
        self._left[task.mesh] -= 1
        if self._left[task.mesh] == 0:  # its last task: the cluster and this process drop it
            self._scattered.pop(task.mesh, None)
        self.store.done(task.mesh)

    def run(self, tasks, on_record, concurrency: int | None = None, hint=None) -> None:
        """Run ``tasks`` in their order with at most ``concurrency`` (default: 2 per worker
        thread) submitted at a time, so that only the meshes of those are held."""
        from dask.distributed import as_completed  # optional third-party (the dask extra)

        tasks = list(tasks)
        hint = hint or _no_hint
        self.store.expect(tasks)
        for t in tasks:
            self._left[t.mesh] = self._left.get(t.mesh, 0) + 1
        width = concurrency or 2 * self._threads()
        queue = iter(tasks)
        running: dict = {}
        done = as_completed()

        def top_up():
            while len(running) < width:
                t = next(queue, None)
                if t is None:
                    return
                try:
                    future = self._submit(t, hint)
                except Exception as exc:  # noqa: BLE001 -- its mesh cannot be read again
                    self._finished(t)
                    on_record(_failed_record(t, exc, time.perf_counter()))
                    continue
                running[future] = t
                done.add(future)

        try:
            top_up()
            while running:
                future = next(done)
                task = running.pop(future)
                record = future.result()
                self._finished(task)
                on_record(record)
                top_up()
        finally:
            for future in running:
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
