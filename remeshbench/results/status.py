"""Run statuses: one vocabulary for the API, the CLI, the records and the reports.

Every writer of a status (the isolated worker, the runner's evaluation, ``remeshbench remesh``)
uses :class:`Status`; a reader may compare with the plain strings (``Status.OK == "ok"``), which
is what ``records.csv`` holds. Meanings: docs/results-format.md ("Statuses").
"""

from __future__ import annotations

import enum

__all__ = ["Status", "STATUSES", "VALUE_STATUSES"]


class Status(str, enum.Enum):
    """The outcome of one task (a ``str``: members compare equal to their value)."""

    #: a valid mesh inside the group's vertex window
    OK = "ok"
    #: a valid mesh outside the window (or the method said so): kept and evaluated
    TARGET_NOT_REACHED = "target_not_reached"
    #: not a usable mesh (wrong type, NaN, out-of-range indices, non-manifold, duplicate or
    #: zero-area faces, faces wound against their neighbours); evaluated when there is a mesh,
    #: never repaired
    INVALID_OUTPUT = "invalid_output"
    #: the method raised (or its evaluation failed)
    EXCEPTION = "exception"
    #: the method's process died (a signal, or an exit without a result)
    CRASH = "crash"
    #: killed after the task's time limit
    TIMEOUT = "timeout"
    #: the task's memory limit was hit
    OOM = "oom"
    #: the method cannot run here (not run at all)
    UNAVAILABLE = "unavailable"

    def __str__(self) -> str:  # the record's text, also in f-strings (Python 3.10 and 3.11+)
        return self.value

    __format__ = str.__format__


#: Every status, in the order of the docs.
STATUSES = tuple(s.value for s in Status)

#: Statuses whose records carry the metrics of a usable mesh (tables show them as numbers;
#: ``target_not_reached`` with a footnote).
VALUE_STATUSES = (Status.OK.value, Status.TARGET_NOT_REACHED.value)
