"""A spinner with the elapsed time on stderr while a long call runs -- only on a terminal, so
logs, pipes and ``--json`` consumers never see it."""

from __future__ import annotations

import sys
import threading
import time

__all__ = ["Elapsed"]

_FRAMES = "|/-\\"


class Elapsed:
    """Context manager: ``with Elapsed("remeshing x.obj with csf"): ...``.

    Parameters
    ----------
    label : str
        What is running.
    stream : file, optional
        Where to draw (default ``sys.stderr``); nothing is drawn unless it is a TTY.
    delay : float
        Seconds before the line appears, so quick calls do not flicker.
    interval : float
        Seconds between redraws.
    """

    def __init__(self, label: str, stream=None, *, delay: float = 0.5, interval: float = 0.1):
        self.label, self.delay, self.interval = label, delay, interval
        self.stream = sys.stderr if stream is None else stream
        self._stop = threading.Event()
        self._thread = None
        self._drawn = False

    def _active(self) -> bool:
        try:
            return self.stream.isatty()
        except (AttributeError, ValueError):  # closed or not a real file
            return False

    def _run(self, start: float) -> None:
        if self._stop.wait(self.delay):
            return
        frame = 0
        while not self._stop.is_set():
            self.stream.write(f"\r{_FRAMES[frame % len(_FRAMES)]} {self.label} ... "
                              f"{time.perf_counter() - start:.1f} s elapsed")
            self.stream.flush()
            self._drawn = True
            frame += 1
            self._stop.wait(self.interval)

    def __enter__(self):
        if self._active():
            self._thread = threading.Thread(target=self._run, args=(time.perf_counter(),),
                                            daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc):
        if self._thread is not None:
            self._stop.set()
            self._thread.join()
            if self._drawn:  # erase the line, so what follows starts on a clean one
                self.stream.write("\r\x1b[K")
                self.stream.flush()
        return False
