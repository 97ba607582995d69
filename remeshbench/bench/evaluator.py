"""Evaluation of task outputs in processes of their own, each original prepared once.

The metrics of a 10k-vertex output take about a second, much of it in native code that holds
the GIL (open3d's closest-point queries); in the runner's threads that stalls the other tasks'
bookkeeping, and a crash in it would end the run. So the local executor evaluates in ``jobs``
evaluator processes (``python -m remeshbench.bench.evaluator``). Each mesh is assigned to one of
them at its first evaluation and stays there until its last task (:meth:`EvaluatorPool.drop`):
that process builds the mesh's :class:`~remeshbench.metrics.Reference` (ray-casting scene,
curvature, normals) once and evaluates every output of the mesh against it, so a Reference is
built once per mesh and run. The numbers are those of an in-process
:func:`~remeshbench.metrics.evaluate` (tests/test_mesh_store.py compares them bit for bit). An
evaluator that dies costs the evaluation in flight (recorded ``exception``, "evaluation failed")
and is started again.

Protocol: length-prefixed pickles; requests on the process's stdin, answers on a separate pipe
(a library printing to stdout cannot garble them): ``("mesh", id, vertices, faces)`` ->
``("ok", seconds, cpu)``; ``("eval", id, vertices, faces, kwargs)`` -> ``("row", row, seconds,
cpu)``; ``("drop", id)`` (no answer); any failure -> ``("error", message)``. ``cpu`` is the CPU
time the request took in the evaluator (what the metrics cost without the machine's load).
"""

from __future__ import annotations

import os
import pickle
import struct
import subprocess
import sys
import threading
import time

from .isolation import child_environment

__all__ = ["EvaluatorPool", "EvaluationError"]

_HEADER = struct.Struct("!Q")


class EvaluationError(RuntimeError):
    """The evaluation failed (the message says why: a bad original, a dead evaluator, ...)."""


def _write(fh, message) -> None:
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    fh.write(_HEADER.pack(len(data)) + data)
    fh.flush()


def _read(fh):
    header = fh.read(_HEADER.size)
    if len(header) < _HEADER.size:
        raise EOFError
    size = _HEADER.unpack(header)[0]
    data = fh.read(size)
    if len(data) < size:
        raise EOFError
    return pickle.loads(data)


def serve(response_fd: int) -> int:
    """The evaluator's loop (in its own process) until stdin closes."""
    # start-up cost: only the evaluator process needs the metrics, the runner never evaluates
    from ..metrics import Reference, evaluate

    requests, responses = sys.stdin.buffer, os.fdopen(response_fd, "wb")
    refs: dict = {}
    while True:
        try:
            message = _read(requests)
        except EOFError:
            return 0
        kind = message[0]
        t, cpu = time.perf_counter(), time.process_time()
        try:
            if kind == "mesh":
                _, mesh_id, vertices, faces = message
                refs[mesh_id] = Reference((vertices, faces))
                _write(responses, ("ok", time.perf_counter() - t, time.process_time() - cpu))
            elif kind == "eval":
                _, mesh_id, vertices, faces, kwargs = message
                row = evaluate(refs[mesh_id], (vertices, faces), **kwargs)
                _write(responses, ("row", row, time.perf_counter() - t,
                                   time.process_time() - cpu))
            elif kind == "drop":
                refs.pop(message[1], None)
        except Exception as exc:  # noqa: BLE001 -- the runner records it and goes on
            _write(responses, ("error", f"{type(exc).__name__}: {exc}"))


class _Evaluator:
    """One evaluator process and the meshes it holds."""

    def __init__(self, env: dict):
        read_fd, write_fd = os.pipe()
        self.proc = subprocess.Popen([sys.executable, "-m", "remeshbench.bench.evaluator",
                                      str(write_fd)], stdin=subprocess.PIPE,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                     pass_fds=(write_fd,), env=env, start_new_session=True)
        os.close(write_fd)
        self.responses = os.fdopen(read_fd, "rb")
        self.meshes: set = set()
        self.lock = threading.Lock()

    def call(self, message):
        try:
            _write(self.proc.stdin, message)
            if message[0] == "drop":
                return None
            answer = _read(self.responses)
        except (EOFError, OSError, ValueError):
            code = self.proc.poll()
            raise EvaluationError(f"the evaluator process ended"
                                  + (f" (exit status {code})" if code is not None else ""))
        if answer[0] == "error":
            raise EvaluationError(answer[1])
        return answer

    def alive(self) -> bool:
        return self.proc.poll() is None

    def close(self) -> None:
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.responses.close()


class EvaluatorPool:
    """``size`` evaluator processes, started on first use; each mesh evaluated by one of them.

    Parameters
    ----------
    size : int
        Evaluator processes (the local executor uses one per job).
    """

    def __init__(self, size: int):
        self.size = max(1, int(size))
        self._evaluators: list = [None] * self.size
        self._locks = [threading.Lock() for _ in range(self.size)]  # one request at a time
        self._home: dict = {}  # mesh id -> evaluator index
        self._guard = threading.Lock()
        self.references = 0
        self.reference_seconds = 0.0
        self.cpu_seconds = 0.0  # of every request, references included
        self.started = 0

    def _evaluator(self, index: int) -> _Evaluator:
        """The slot's live evaluator (started, or started again: a new one holds no mesh)."""
        ev = self._evaluators[index]
        if ev is None or not ev.alive():
            if ev is not None:
                ev.close()
            ev = self._evaluators[index] = _Evaluator(child_environment())
            self.started += 1
        return ev

    def _index(self, mesh_id) -> int:
        with self._guard:
            if mesh_id not in self._home:  # the slot holding the fewest meshes
                held = [0] * self.size
                for i in self._home.values():
                    held[i] += 1
                self._home[mesh_id] = held.index(min(held))
            return self._home[mesh_id]

    def evaluate(self, mesh_id, arrays, vertices, faces, **kwargs) -> tuple[dict, float]:
        """The metrics row of ``(vertices, faces)`` against mesh ``mesh_id``.

        Parameters
        ----------
        arrays : callable () -> (vertices, faces)
            The original's arrays, called when the mesh's evaluator does not hold it yet.
        **kwargs
            Of :func:`remeshbench.metrics.evaluate`.

        Returns
        -------
        row : dict
        reference_seconds : float
            Time spent building the mesh's Reference for this call (0 when it was held).

        Raises
        ------
        EvaluationError
        """
        index = self._index(mesh_id)
        with self._locks[index]:
            ev = self._evaluator(index)
            built = 0.0
            if mesh_id not in ev.meshes:
                _, built, cpu = ev.call(("mesh", mesh_id, *arrays()))
                ev.meshes.add(mesh_id)
                with self._guard:
                    self.references += 1
                    self.reference_seconds += built
                    self.cpu_seconds += cpu
            _, row, _, cpu = ev.call(("eval", mesh_id, vertices, faces, kwargs))
            with self._guard:
                self.cpu_seconds += cpu
            return row, built

    def drop(self, mesh_id) -> None:
        """The mesh's last task is done: its evaluator forgets its Reference."""
        with self._guard:
            index = self._home.pop(mesh_id, None)
        if index is None:
            return
        with self._locks[index]:
            ev = self._evaluators[index]
            if ev is not None and mesh_id in ev.meshes:
                ev.meshes.discard(mesh_id)
                try:
                    ev.call(("drop", mesh_id))
                except EvaluationError:
                    pass

    def close(self) -> None:
        for ev in self._evaluators:
            if ev is not None:
                ev.close()
        self._evaluators = [None] * self.size


if __name__ == "__main__":
    sys.exit(serve(int(sys.argv[1])))
