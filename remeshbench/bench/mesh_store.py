"""The meshes of a running plan: loaded when their first task starts, released after their last.

A run over a folder of thousands of models must not hold every mesh before the first task
(planning reads each once for its checksum and metadata, then releases it past
:data:`~remeshbench.bench.plan.KEEP_LOADED_MB`). The store counts each mesh's tasks still to
run; :meth:`MeshStore.acquire` reads a released mesh again (checking its checksum),
:meth:`MeshStore.done` drops the arrays and the mesh's evaluation
:class:`~remeshbench.metrics.Reference` after its last task. The Reference of a mesh is built
once per run (:meth:`MeshStore.reference`), whatever the number of its tasks and groups.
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
    """

    def __init__(self, meshes: dict):
        self.meshes = meshes
        self._left: dict = {}
        self._refs: dict = {}
        self._locks: dict = {}
        self._guard = threading.Lock()
        self.load_seconds = 0.0  # reading released meshes again
        self.loads = 0
        self.reference_seconds = 0.0
        self.references = 0
        self.peak_loaded = 0

    def expect(self, tasks) -> None:
        """Count ``tasks`` as still to run (a mesh is kept until they are done)."""
        with self._guard:
            for t in tasks:
                self._left[t.mesh] = self._left.get(t.mesh, 0) + 1

    def _lock(self, mesh_id):
        with self._guard:
            return self._locks.setdefault(mesh_id, threading.RLock())

    def loaded(self) -> int:
        return sum(1 for m in self.meshes.values() if m.vertices is not None)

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
                    self.peak_loaded = max(self.peak_loaded, self.loaded())
                return arrays
            return mesh.vertices, mesh.faces

    def reference(self, mesh_id):
        """The mesh's evaluation Reference, built at the first call (under the mesh's lock, so
        two tasks of one mesh never build it twice)."""
        from ..metrics import Reference

        with self._lock(mesh_id):
            ref = self._refs.get(mesh_id)
            if ref is None:
                mesh = self.meshes[mesh_id]
                t = time.perf_counter()
                ref = self._refs[mesh_id] = Reference(mesh.arrays())
                with self._guard:
                    self.reference_seconds += time.perf_counter() - t
                    self.references += 1
            return ref

    def evaluation_lock(self, mesh_id):
        """Held while a task of the mesh is evaluated (one evaluation per mesh at a time)."""
        return self._lock(mesh_id)

    def done(self, mesh_id) -> None:
        """One task of the mesh finished; after its last, release the arrays and Reference."""
        with self._guard:
            self._left[mesh_id] = self._left.get(mesh_id, 1) - 1
            last = self._left[mesh_id] <= 0
            if last:
                self._refs.pop(mesh_id, None)
                self._locks.pop(mesh_id, None)
        if last:
            self.meshes[mesh_id].release()

    def describe(self) -> dict:
        return {"reloads": self.loads, "reload_seconds": self.load_seconds,
                "references_built": self.references, "reference_seconds": self.reference_seconds}

    def close(self) -> None:
        with self._guard:
            self._refs.clear()
