"""The independent pieces of a report (each model's pictures, each chart, each mesh figure) run
here or in a few worker processes.

A report of the quick suite with every method draws ~480 pictures and a dozen matplotlib
figures; one after the other they keep one core busy for a minute and a half, and nothing in
them depends on another except the mesh figures on the pictures. :class:`ReportJobs` runs them
in ``jobs`` processes (results in the order they were asked for, so the files and the log do
not depend on which worker finished first) or, with ``jobs=1``, here, one after the other.

Why *spawned* processes: VTK's off-screen (EGL / OSMesa) context must not be inherited through
``fork`` from a parent that has drawn already (a test process has); a spawned worker starts
clean and opens its own renderer at its first picture, kept for its later ones. Every piece
writes its own files; the pictures are the same pixels whichever process draws them (a test
compares ``jobs=1`` and ``jobs=2`` byte for byte).
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import Future, ProcessPoolExecutor

from .render import RenderUnavailable, Renderer

__all__ = ["RENDERER", "ReportJobs", "default_jobs"]


class _RendererSlot:
    """Stands for "this process's renderer" in a job's arguments (recognised by its type: a
    pickled copy is another object)."""

    def __repr__(self) -> str:
        return "RENDERER"


#: Put in a job's arguments where the renderer goes; replaced in the process that runs it.
RENDERER = _RendererSlot()

_process_renderer = None  # a worker's own renderer, opened at its first picture


def default_jobs() -> int:
    """Processes for a report: the cores this process may use, at most 4 (past that the
    workers' start-up outweighs the pictures a report has)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(4, cores))


def _worker_renderer(size):
    global _process_renderer
    if _process_renderer is None:
        try:
            _process_renderer = Renderer(size)
        except RenderUnavailable as exc:  # the parent could open one: not expected here
            raise RuntimeError(f"a report worker cannot draw: {exc}") from None
    return _process_renderer


def _with_renderer(values, renderer):
    return [renderer if isinstance(value, _RendererSlot) else value for value in values]


def _run_in_worker(size, fn, args, kwargs):
    needs = any(isinstance(v, _RendererSlot) for v in (*args, *kwargs.values()))
    renderer = _worker_renderer(size) if needs else None
    return fn(*_with_renderer(args, renderer),
              **dict(zip(kwargs, _with_renderer(kwargs.values(), renderer))))


class ReportJobs:
    """Run report pieces here (``jobs=1``) or in ``jobs`` spawned processes.

    Parameters
    ----------
    jobs : int
        Processes; 1 runs every piece in this process when it is submitted.
    renderer : render.Renderer, optional
        This process's renderer (for ``jobs=1``): what :data:`RENDERER` stands for here.
    why : str
        Why nothing can be drawn ("" when pictures can be): the pieces then get no renderer.
    size : (width, height) int
        The workers' renderer size (that of ``renderer`` when one is given).

    Notes
    -----
    :meth:`submit` returns a :class:`concurrent.futures.Future`; a piece's exception is raised
    by its ``result()``, as it would be in a loop. Use as a context manager: leaving it waits
    for the workers and shuts them down.
    """

    def __init__(self, jobs: int = 1, renderer=None, why: str = "", size=(400, 400)):
        self.jobs = max(1, int(jobs))
        self.renderer = renderer
        self.why = why
        self.size = tuple(getattr(renderer, "size", size))
        self._pool = None
        if self.jobs > 1:
            self._pool = ProcessPoolExecutor(self.jobs,
                                             mp_context=multiprocessing.get_context("spawn"))

    def submit(self, fn, *args, **kwargs) -> Future:
        """Run ``fn(*args, **kwargs)`` (module-level ``fn``, picklable arguments when
        ``jobs > 1``), :data:`RENDERER` in the arguments replaced by the running process's
        renderer."""
        if self._pool is not None:
            return self._pool.submit(_run_in_worker, self.size, fn, args, kwargs)
        future = Future()
        try:
            future.set_result(fn(*_with_renderer(args, self.renderer),
                                 **dict(zip(kwargs, _with_renderer(kwargs.values(),
                                                                   self.renderer)))))
        except Exception as exc:  # noqa: BLE001 -- handed to the caller by result(), as above
            future.set_exception(exc)
        return future

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
