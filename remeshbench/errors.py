"""Typed errors of remeshbench.

Every error the package raises on purpose is a :class:`RemeshError`, so a caller (or the benchmark
runner, which must record a failure and go on) can catch them all in one place, and tell apart:

- :class:`InvalidInputError` -- the input breaks a documented precondition (shape, dtype, NaN,
  index range, empty mesh, bad parameter). Also a ``ValueError``.
- :class:`OutputSizeError` -- an :class:`InvalidInputError`: the asked size makes a run whose
  estimated vertex count exceeds the method's cap (``max_vertices``); says both numbers.
- :class:`TopologyError` -- the connectivity cannot be handled (non-manifold edge or vertex,
  inconsistent orientation).
- :class:`SolverError` -- a numerical procedure failed (no convergence, target count not reached).
- :class:`MeshFileError` -- a mesh file is missing, unreadable, truncated or malformed.
- :class:`ChecksumError` -- a file's bytes do not match the checksum recorded for it.
- :class:`InvalidOutputError` -- a method returned something that is not a triangle mesh
  (wrong type or shape, NaN coordinates, out-of-range indices); recorded ``invalid_output``.
- :class:`ResultStoreError` -- a run directory cannot be written (no space, not writable).

The C++ core raises these same classes (see ``cpp/module.cpp``).
"""

from __future__ import annotations

__all__ = [
    "RemeshError",
    "InvalidInputError",
    "OutputSizeError",
    "TopologyError",
    "SolverError",
    "MeshFileError",
    "ChecksumError",
    "MethodUnavailableError",
    "InvalidOutputError",
    "ResultStoreError",
]


class RemeshError(Exception):
    """Base class of every error raised on purpose by remeshbench."""


class InvalidInputError(RemeshError, ValueError):
    """The input breaks a documented precondition; the message names the problem and where."""


class OutputSizeError(InvalidInputError):
    """A run would make more vertices than its cap allows (estimated before it starts).

    Attributes
    ----------
    estimate : int
        The estimated vertex count.
    cap : int
        The cap it exceeds.
    """

    def __init__(self, message: str, *, estimate: int = 0, cap: int = 0):
        super().__init__(message)
        self.estimate, self.cap = int(estimate), int(cap)

    def __reduce__(self):  # picklable across process boundaries (isolated runs)
        return (_output_size_error, (str(self), self.estimate, self.cap))


def _output_size_error(message, estimate, cap):
    return OutputSizeError(message, estimate=estimate, cap=cap)


class TopologyError(RemeshError):
    """The mesh connectivity cannot be handled (non-manifold, inconsistent orientation)."""


class SolverError(RemeshError, RuntimeError):
    """A numerical procedure failed to converge or produced non-finite values."""


class MeshFileError(InvalidInputError, OSError):
    """A mesh file is missing, unreadable, truncated, malformed or of an unknown format."""

    def __init__(self, path, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")

    def __reduce__(self):  # keep picklable across process boundaries (isolated runs)
        return (type(self), (self.path, self.problem))


class ChecksumError(RemeshError):
    """A file's SHA-256 differs from the one recorded for it."""


class MethodUnavailableError(RemeshError):
    """A method's optional dependency is not installed (the method is reported unavailable)."""


class InvalidOutputError(RemeshError):
    """A method returned something that is not a valid triangle mesh (the run's status is
    ``invalid_output``); the message names what is wrong."""


class ResultStoreError(RemeshError, OSError):
    """A run directory cannot be created or written (unwritable, no space left); the records
    written before stay intact."""
