"""The meshes of a running plan: loaded when their first task starts, released after their last.

A run over a folder of thousands of models must not hold every mesh before the first task
(planning reads each once for its checksum and metadata, then releases it past
:data:`~remeshbench.bench.plan.KEEP_LOADED_MB`). The store counts each mesh's tasks still to
run; :meth:`MeshStore.acquire` reads a released mesh again (checking its checksum),
:meth:`MeshStore.done` drops the arrays after its last task and tells ``on_release`` (the
evaluators then forget the mesh's :class:`~remeshbench.metrics.Reference`, built once per run).
"""

from __future__ import annotations

import threading
import time

__all__ = ["MeshStore"]


class MeshStore:
    """Arrays and references of the meshes of a run, by mesh id.

    Parameters
    ----------
    meshes : dict
        mesh id -> :class:`~remeshbench.bench.plan.BenchMesh`.
    on_release : callable (mesh id) -> None, optional
        Called after a mesh's last task.
    """

    def __init__(self, meshes: dict, on_release=None):
        self.meshes = meshes
        self.on_release = on_release
        self._left: dict = {}
        self._expected: set = set()
        self._locks: dict = {}
        self._guard = threading.Lock()
        self.load_seconds = 0.0  # reading released meshes again
        self.loads = 0
        self._loaded = sum(1 for m in meshes.values() if m.vertices is not None)
        self.peak_loaded = self._loaded

    def expect(self, tasks) -> None:
        """Count ``tasks`` as still to run (a mesh is kept until they are done); a task counted
        before is not counted twice (the runner announces all of a run's tasks at once, so a
        mesh's Reference lives on from the ordinary groups into the timing groups)."""
        with self._guard:
            for t in tasks:
                if t.key in self._expected:
                    continue
                self._expected.add(t.key)
                self._left[t.mesh] = self._left.get(t.mesh, 0) + 1

    def _lock(self, mesh_id):
        with self._guard:
            return self._locks.setdefault(mesh_id, threading.Lock())

    def loaded(self) -> int:
        """Meshes whose arrays are in memory now."""
        return self._loaded

    def acquire(self, mesh_id) -> tuple:
        """``(vertices, faces)`` of a mesh, read again if it was released.

        Raises
        ------
        ChecksumError, RemeshError, OSError
            See :meth:`BenchMesh.arrays`.
        """
        mesh = self.meshes[mesh_id]
        with self._lock(mesh_id):
            if mesh.vertices is None:
                t = time.perf_counter()
                arrays = mesh.arrays()
                with self._guard:
                    self.load_seconds += time.perf_counter() - t
                    self.loads += 1
                    self._loaded += 1
                    self.peak_loaded = max(self.peak_loaded, self._loaded)
                return arrays
            return mesh.vertices, mesh.faces

    def done(self, mesh_id) -> None:
        """One task of the mesh finished; after its last, release the arrays (and tell
        ``on_release``)."""
        with self._guard:
            self._left[mesh_id] = self._left.get(mesh_id, 1) - 1
            last = self._left[mesh_id] <= 0
            if last:
                self._locks.pop(mesh_id, None)
        if last:
            if self.meshes[mesh_id].vertices is not None and self.meshes[mesh_id].release():
                with self._guard:
                    self._loaded -= 1
            if self.on_release is not None:
                self.on_release(mesh_id)

    def describe(self) -> dict:
        return {"reloads": self.loads, "reload_seconds": self.load_seconds,
                "peak_meshes_loaded": self.peak_loaded}
