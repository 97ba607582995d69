"""Kept meshes of a run: each task's output, and each model's prepared original once.

A run directory with kept outputs (``keep_outputs = true``, the default; ``remeshbench run
--no-keep-outputs`` to save the space) holds, beside ``records.csv``:

``outputs/<task_key>.npz``
    The mesh a task's metrics were computed from (statuses with a mesh: ``ok``,
    ``target_not_reached``, ``invalid_output`` when the method returned one; a failed evaluation
    too). Compressed numpy: ``vertices`` (n, 3) float64, ``faces`` (m, 3) int32 (int64 past 2^31
    vertices).
``originals/<mesh_sha256>.npz``
    The prepared input every method got (the arrays ``mesh_sha256`` is the checksum of), once
    per model however many tasks ran on it, with its ``mesh`` id.

Files are written through a temporary name and a rename, so a run killed mid-write leaves no half
file. The reports render from these (``remeshbench report`` can be redone without rerunning);
:func:`load_output` / :func:`load_original` read them back.

The runner hands a finished task's meshes to :class:`OutputKeeper` through the record dict under
:data:`OUTPUT_MESH` and :data:`INPUT_MESH` (``(vertices, faces)``); the writer removes them
(:meth:`OutputKeeper.pop`) before the record is written, so they never reach ``records.csv``, and
saves them (:meth:`OutputKeeper.save`) once the record is on disk.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

from ..errors import ResultStoreError

__all__ = ["OUTPUT_MESH", "INPUT_MESH", "OUTPUTS_DIR", "ORIGINALS_DIR", "OutputKeeper",
           "output_path", "original_path", "load_output", "load_original", "missing_reason"]

#: Record keys (not columns) that carry a task's output and input meshes to the writer.
OUTPUT_MESH = "_output_mesh"
INPUT_MESH = "_input_mesh"
OUTPUTS_DIR = "outputs"
ORIGINALS_DIR = "originals"


def _run_dir(run) -> Path:
    """A run directory from a path or a loaded run (``RunData``: its ``path``)."""
    path = Path(getattr(run, "path", run))
    return path.parent if path.is_file() else path


def output_path(run, task_key: str) -> Path:
    """Where the output of task ``task_key`` is (or would be) kept."""
    return _run_dir(run) / OUTPUTS_DIR / f"{task_key}.npz"


def original_path(run, mesh_sha256: str) -> Path:
    """Where the prepared original with checksum ``mesh_sha256`` is (or would be) kept."""
    return _run_dir(run) / ORIGINALS_DIR / f"{mesh_sha256}.npz"


def _save(path: Path, vertices, faces, **extra) -> None:
    import numpy as np  # on use: importing the results layer stays free of numpy
    faces = np.asarray(faces)
    small = len(vertices) < 2**31 - 1
    tmp = path.with_name(path.name + ".tmp.npz")  # np.savez adds .npz to other names
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        np.savez_compressed(tmp, vertices=np.asarray(vertices, dtype=np.float64),
                            faces=faces.astype(np.int32 if small else np.int64), **extra)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _load(path: Path):
    import numpy as np  # on use: importing the results layer stays free of numpy
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            vertices = np.asarray(data["vertices"], dtype=np.float64)
            faces = np.asarray(data["faces"], dtype=np.int64)
    except Exception as exc:  # noqa: BLE001 -- zip, npy and key errors all mean "unreadable"
        raise ResultStoreError(f"{path}: not a readable kept mesh ({type(exc).__name__}: "
                               f"{exc})") from None
    if vertices.ndim != 2 or vertices.shape[1:] != (3,) or faces.ndim != 2 or \
            faces.shape[1:] != (3,):
        raise ResultStoreError(f"{path}: not a kept mesh (vertices {vertices.shape}, faces "
                               f"{faces.shape})")
    return vertices, faces


def load_output(run, task_key: str):
    """The kept output mesh of a task.

    Parameters
    ----------
    run : path-like or RunData
        The run directory (or a loaded run).
    task_key : str
        The record's ``task_key``.

    Returns
    -------
    (vertices (n, 3) float64, faces (m, 3) int64) or None
        None when the run kept no output for that task (not kept, or the task produced no mesh).

    Raises
    ------
    ResultStoreError
        The file is there but is not a readable kept mesh (truncated, edited).
    """
    return _load(output_path(run, task_key))


def load_original(run, mesh_sha256: str):
    """The kept prepared original with checksum ``mesh_sha256`` (a record's ``mesh_sha256``),
    as ``(vertices (n, 3) float64, faces (m, 3) int64)``, or None when not kept."""
    return _load(original_path(run, mesh_sha256))


def missing_reason(run) -> str:
    """Why a run has no kept meshes ("" when it has some): run with ``--no-keep-outputs``, or by
    a version of remeshbench that did not keep them."""
    directory = _run_dir(run)
    if (directory / OUTPUTS_DIR).is_dir() or (directory / ORIGINALS_DIR).is_dir():
        return ""
    meta = getattr(run, "meta", None) or {}
    spec = meta.get("spec") if isinstance(meta.get("spec"), dict) else {}
    if spec.get("keep_outputs") is False:
        return ("the run was made with keep_outputs = false (--no-keep-outputs): it kept no "
                "meshes to draw; rerun without that flag to get the pictures")
    return ("the run directory holds no kept meshes (outputs/, originals/): it was made by a "
            "version of remeshbench that did not keep them; rerun it to get the pictures")


class OutputKeeper:
    """Saves the meshes a finished task's record carries, then forgets them.

    Parameters
    ----------
    run_dir : path-like
    keep : bool
        False: the meshes are dropped (``keep_outputs = false``).
    """

    def __init__(self, run_dir, keep: bool = True):
        self.run_dir, self.keep = Path(run_dir), bool(keep)
        self._originals: set[str] = set()

    @staticmethod
    def pop(record: dict):
        """Remove and return ``(output, original)`` (each ``(vertices, faces)`` or None) from a
        record, so that it holds only columns."""
        return record.pop(OUTPUT_MESH, None), record.pop(INPUT_MESH, None)

    def save(self, record: dict, output, original) -> None:
        """Keep a written record's meshes: the output by ``task_key``, the original once by
        ``mesh_sha256``.

        A mesh that cannot be written (disk full) gives a warning and stops the keeping for the
        rest of the run; the record, written before, is never lost for it.
        """
        import numpy as np  # on use: importing the results layer stays free of numpy
        if not self.keep:
            return
        try:
            sha = str(record.get("mesh_sha256") or "")
            if original is not None and sha and sha not in self._originals:
                path = original_path(self.run_dir, sha)
                if not path.exists():
                    _save(path, *original, mesh=np.asarray(str(record.get("mesh", ""))))
                self._originals.add(sha)
            if output is not None and record.get("task_key"):
                _save(output_path(self.run_dir, record["task_key"]), *output)
        except OSError as exc:
            self.keep = False
            warnings.warn(f"output meshes are no longer kept in {self.run_dir}: "
                          f"{exc.strerror or exc}; the records are written as before",
                          RuntimeWarning, stacklevel=2)
