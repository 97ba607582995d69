"""Temporary folders of the runner that outlive a killed runner, and their removal.

A runner keeps two kinds of folder in the system's temp directory: one per task
(``remeshbench-job-*``: the input arrays, the task's own ``TMPDIR``) and one per fork-server pool
(``remeshbench-forkservers-*``: the servers' logs). Both are removed when the task or the pool
ends, which a runner that is SIGKILLed (or OOM-killed) never reaches. Each folder therefore holds
an ``owner`` file naming the process that made it (pid; on Linux that process's start time, so a
reused pid is not taken for the owner; and the host name, so that a folder shared with another
container or machine, whose pids mean something else, is never judged here), and a runner sweeps,
once when its first pool starts, the folders whose owner is gone.

Only folders with an ``owner`` file are ever removed: a folder of another tool, or of an older
version that wrote none, is left alone.
"""

from __future__ import annotations

import os
import shutil
import socket
import tempfile
from pathlib import Path

PREFIXES = ("remeshbench-job-", "remeshbench-forkservers-")
OWNER_FILE = "owner"


# PF_EXITING in the flags of /proc/<pid>/stat (field 9): set when the process begins to exit
_PF_EXITING = 0x4


def _stat(pid: int) -> list[str] | None:
    """Fields 3... of /proc/<pid>/stat (state first), ``None`` where unknown (not Linux, gone)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    # the command name (field 2) may hold spaces and parentheses: split after its last ')'
    return stat[stat.rfind(")") + 2:].split()


def _start_time(pid: int) -> str | None:
    """Start time of ``pid`` in clock ticks since boot (Linux), ``None`` where unknown."""
    fields = _stat(pid)
    return fields[19] if fields and len(fields) > 19 else None  # field 22 of the whole line


def mark_owned(folder: str | os.PathLike) -> None:
    """Write the ``owner`` file of ``folder``: this process's pid, start time and host name."""
    pid = os.getpid()
    Path(folder, OWNER_FILE).write_text(f"{pid} {_start_time(pid) or '-'} {socket.gethostname()}\n")


def _owner_alive(text: str) -> bool:
    parts = text.split()
    try:
        pid = int(parts[0])
    except (IndexError, ValueError):
        return True  # unreadable: not ours to judge
    if len(parts) < 3 or parts[2] != socket.gethostname():
        return True  # another host's (or container's) pid: not ours to judge
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # exists, owned by another user
    fields = _stat(pid)
    if fields is None or len(fields) <= 19:
        return True  # exists, and nothing more is known (not Linux)
    if fields[0] in ("Z", "X"):
        return False  # killed, not yet reaped by its parent
    if int(fields[6]) & _PF_EXITING:
        # exiting: the kernel sets the flag before it closes the process's files, so a fork
        # server that saw its pipe close because the runner was killed may see the runner still
        # running for a moment; it left the folder in place then (test_forkserver's killed
        # runner, under load)
        return False
    return parts[1] in ("-", fields[19])  # another start time: the pid was reused


def remove_if_orphaned(folder: str | os.PathLike) -> bool:
    """Remove ``folder`` if it holds nothing but its ``owner`` file and that owner is gone (a
    fork server's last act after its runner was killed). Returns whether it was removed."""
    folder = Path(folder)
    try:
        if [p.name for p in folder.iterdir()] != [OWNER_FILE]:
            return False
        if _owner_alive((folder / OWNER_FILE).read_text()):
            return False
        (folder / OWNER_FILE).unlink()
        folder.rmdir()
    except OSError:
        return False  # another server got there first, or a new log appeared
    return True


def sweep_stale(root: str | os.PathLike | None = None) -> list[Path]:
    """Remove the runner folders in ``root`` (default: the temp directory) whose owner is gone.

    Returns
    -------
    removed : list of Path
        The folders removed (a folder that vanishes meanwhile, or cannot be removed, is skipped).
    """
    root = Path(root or tempfile.gettempdir())
    removed = []
    try:
        entries = list(root.iterdir())
    except OSError:
        return removed
    for folder in entries:
        if not folder.name.startswith(PREFIXES) or not folder.is_dir():
            continue
        try:
            owner = (folder / OWNER_FILE).read_text()
        except OSError:
            continue  # no owner file: not known to be ours
        if _owner_alive(owner):
            continue
        shutil.rmtree(folder, ignore_errors=True)
        if not folder.exists():
            removed.append(folder)
    return removed
