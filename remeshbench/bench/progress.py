"""Progress of a run: a rich bar (count, ETA, failures) on a terminal, plain lines otherwise.

Plain lines (a log file, CI, a pipe) look like::

    [  3/12] quality procedural/sphere-n2000-s0 csf t=1000 ok 0.41 s | failures 1 | eta 0:00:20
"""

from __future__ import annotations

import collections
import sys
import time

from ..results import Status

__all__ = ["Progress"]


def _clock(seconds: float) -> str:
    seconds = int(max(0, seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class Progress:
    """Reports finished tasks.

    Parameters
    ----------
    total : int
        Tasks to run in this process (resumed ones excluded).
    stream : file, optional
        Where to write (default: stderr).
    tty : bool, optional
        Force the bar (True) or plain lines (False); default: ``stream.isatty()``.
    """

    def __init__(self, total: int, stream=None, tty: bool | None = None):
        self.stream = stream or sys.stderr
        self.total, self.count = int(total), 0
        self.failures: collections.Counter = collections.Counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)()) if tty is None else tty
        self._start = time.monotonic()
        self._bar = None

    def __enter__(self):
        if self.tty:
            # start-up cost (rich, ~0.3 s): the bar is drawn only on a terminal
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress as Bar, TextColumn,
                                       TimeElapsedColumn, TimeRemainingColumn)

            self._bar = Bar(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                            TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(),
                            TextColumn("{task.fields[failures]}"),
                            console=Console(file=self.stream), transient=False)
            self._bar.start()
            self._task = self._bar.add_task("tasks", total=self.total, failures="no failures")
        return self

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.stop()
        return False

    def _failures_text(self) -> str:
        if not self.failures:
            return "no failures"
        return f"failures {sum(self.failures.values())} (" + ", ".join(
            f"{k} {v}" for k, v in sorted(self.failures.items())) + ")"

    def note(self, message: str) -> None:
        """A line of text (above the bar on a terminal)."""
        if self._bar is not None:
            self._bar.console.print(message, markup=False, highlight=False)
        else:
            print(message, file=self.stream, flush=True)

    def update(self, record: dict) -> None:
        """One task finished with ``record``."""
        self.count += 1
        status = record.get("status", "")
        if status != Status.OK:
            self.failures[status] += 1
        seconds = record.get("seconds")
        took = f"{seconds:.2f} s" if isinstance(seconds, float) and seconds == seconds else "-"
        what = (f"{record.get('group', '')} {record.get('mesh', '')} {record.get('method', '')} "
                f"t={record.get('target_vertices', '')}"
                + (f" r{record['repeat']}" if record.get("repeat") else ""))
        if self._bar is not None:
            self._bar.update(self._task, advance=1, failures=self._failures_text())
            if status != Status.OK:  # the current failures, as they happen, above the bar
                self._bar.console.print(f"{what}: {status}: {str(record.get('error', ''))[:160]}",
                                        markup=False, highlight=False)
            return
        elapsed = time.monotonic() - self._start
        eta = elapsed / self.count * (self.total - self.count) if self.count else 0.0
        width = len(str(self.total))
        error = f" ({str(record.get('error', ''))[:120]})" if status != Status.OK and record.get("error") else ""
        print(f"[{self.count:{width}d}/{self.total}] {what} {status} {took}{error} | "
              f"{self._failures_text()} | eta {_clock(eta)}", file=self.stream, flush=True)
