"""A task's limits, judged so that a status does not depend on the machine's load.

- **Time**: the CPU time (user + system) of the task's process group, children included, is
  judged against the task's ``timeout``; a method that needs 50 CPU seconds is ``ok`` under a
  60 s limit on an idle machine and on one whose cores are shared with other work (there it
  simply takes longer on the wall clock). A wall-clock **backstop** of :data:`WALL_BACKSTOP`
  times the limit ends a task that hangs without using CPU (a sleep, a dead lock, waiting on a
  pipe). Both numbers are recorded (``cpu_seconds``, ``wall_seconds``).
- **Memory**: every process of the task gets an address-space limit (``RLIMIT_AS``, set by the
  process that starts it), and the resident memory of the whole process group is watched here,
  so a method that spreads its memory over child processes is stopped too (status ``oom``).
  Without an explicit cap a task gets :func:`default_memory_mb`, a fraction of the machine's
  memory, so a runaway method cannot take the machine down with it.

One :class:`GroupMonitor` thread per process reads ``/proc`` once per tick for every watched
task (a scan of ~100 processes takes ~8 ms), so watching costs the same for one task or many.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import threading
import time

__all__ = ["WALL_BACKSTOP", "LIMIT_NOISE", "recorded_cpu_limits", "MEMORY_FRACTION",
           "TaskLimits", "default_memory_mb",
           "machine_memory_mb", "GroupMonitor", "monitor", "kill_group"]

#: Wall-clock backstop as a multiple of the CPU-time limit. It must never be what ends a task
#: that computes, or the status would depend on the load again: in the builtin main job on this
#: project's 2-core machine at load average 10-13 (2026-12-17), CPU-bound tasks needed up to
#: 4.8x (median 2.8x) their CPU time on the wall clock. 10x leaves room for twice that load and
#: still ends a task that hangs without using CPU.
WALL_BACKSTOP = 10.0

#: How much the CPU time of the same work may move between two runs on one machine, as a
#: factor. Measured on the 2-core development VM (docs/track-regressions.md, "At the limit"):
#: the builtin main job run twice on an idle machine, 80 tasks ok in both with one try each,
#: rerun / first CPU seconds median 1.20, range 0.83-1.72 (a KVM guest whose host is shared).
#: A task whose ok run used more than limit / LIMIT_NOISE CPU seconds may time out on a rerun,
#: and one that timed out may finish: such a flip is marked ``at the limit`` by ``compare``, and
#: ``run``'s summary counts the tasks in that band.
LIMIT_NOISE = 2.0

def recorded_cpu_limits(meta) -> dict:
    """Group -> CPU-time limit in seconds, as a run's run.json records it
    (``limits.groups.G.cpu_seconds``); groups without one are left out ({} for an older run)."""
    groups = (((meta or {}).get("limits") or {}).get("groups")) or {}
    out = {}
    for name, g in groups.items():
        value = g.get("cpu_seconds") if isinstance(g, dict) else None
        if isinstance(value, (int, float)) and value > 0:
            out[name] = float(value)
    return out


#: Default memory cap of a task as a fraction of the machine's physical memory: a quarter, so two
#: tasks at their caps (the default two jobs on two cores) still leave half of the machine.
MEMORY_FRACTION = 0.25

_TICK = 0.5  # seconds between two scans of /proc (a scan of ~100 processes: ~8 ms)
_CLK_TCK = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
_PAGE_MB = (os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096) / 2**20


def machine_memory_mb() -> int | None:
    """Physical memory of the machine in MB (None when /proc/meminfo cannot be read)."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemTotal:"):
                    return int(line.split()[1]) // 1024
    except OSError:
        pass
    return None


def default_memory_mb(fraction: float = MEMORY_FRACTION) -> int | None:
    """The default memory cap of one task: ``fraction`` of the machine's memory, in MB."""
    total = machine_memory_mb()
    return int(total * fraction) if total else None


@dataclasses.dataclass(frozen=True)
class TaskLimits:
    """The limits of one task.

    Attributes
    ----------
    cpu_seconds : float
        CPU time (user + system) of the task's process group before it is ended (``timeout``).
    wall_seconds : float
        Wall-clock backstop (``timeout``): by default ``WALL_BACKSTOP * cpu_seconds``.
    memory_mb : int or None
        Address-space limit of each process and resident-memory limit of the group (``oom``);
        None: no cap.
    """

    cpu_seconds: float
    wall_seconds: float
    memory_mb: int | None = None

    @classmethod
    def of(cls, timeout: float, memory_mb: int | None = None, *,
           backstop: float = WALL_BACKSTOP) -> "TaskLimits":
        return cls(float(timeout), float(timeout) * float(backstop), memory_mb or None)

    def describe(self) -> dict:
        return {"cpu_seconds": self.cpu_seconds, "wall_seconds": self.wall_seconds,
                "memory_mb": self.memory_mb}


def kill_group(pgid: int) -> None:
    """SIGKILL a process group (a task's process called setsid, so pgid == its pid)."""
    try:
        os.killpg(pgid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError, OSError):
        pass


def _scan() -> dict:
    """{pgid: (cpu seconds, rss MB)} over every process of the machine, from /proc/*/stat.

    CPU of a process is its own user + system time plus that of its children it has waited for
    (``cutime + cstime``), so work done by a finished helper binary is counted once, by the
    process that ran it.
    """
    out: dict = {}
    try:
        names = os.listdir("/proc")
    except OSError:
        return out
    for name in names:
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat", "rb") as fh:
                data = fh.read()
        except OSError:
            continue
        fields = data[data.rfind(b")") + 2:].split()
        try:
            pgid = int(fields[2])
            ticks = int(fields[11]) + int(fields[12]) + int(fields[13]) + int(fields[14])
            rss = int(fields[21]) * _PAGE_MB
        except (IndexError, ValueError):
            continue
        cpu, mem = out.get(pgid, (0.0, 0.0))
        out[pgid] = (cpu + ticks / _CLK_TCK, mem + rss)
    return out


@dataclasses.dataclass
class _Watch:
    pgid: int
    limits: TaskLimits
    started: float
    cpu: float = 0.0
    rss_peak_mb: float = 0.0
    verdict: str = ""  # "" | "cpu" | "wall" | "memory"
    done: threading.Event = dataclasses.field(default_factory=threading.Event)


class GroupMonitor:
    """Watches process groups: CPU time, resident memory and wall time against their limits.

    :meth:`watch` registers a group; when a limit is passed the whole group is killed with
    SIGKILL and the watch's ``verdict`` says which limit (``"cpu"``, ``"wall"``, ``"memory"``).
    """

    def __init__(self, tick: float = _TICK):
        self.tick = tick
        self._watches: dict = {}
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._thread = None

    def watch(self, pgid: int, limits: TaskLimits) -> _Watch:
        w = _Watch(pgid, limits, time.monotonic())
        with self._lock:
            self._watches[pgid] = w
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._loop, name="remeshbench-limits",
                                                daemon=True)
                self._thread.start()
        self._wake.set()
        return w

    def unwatch(self, w: _Watch) -> None:
        with self._lock:
            if self._watches.get(w.pgid) is w:
                del self._watches[w.pgid]
        w.done.set()

    def _loop(self) -> None:
        while True:
            with self._lock:
                watches = list(self._watches.values())
            if not watches:  # nothing to watch: sleep until the next watch
                self._wake.wait()
                self._wake.clear()
                continue
            usage = _scan()
            now = time.monotonic()
            for w in watches:
                cpu, rss = usage.get(w.pgid, (0.0, 0.0))
                w.cpu, w.rss_peak_mb = max(w.cpu, cpu), max(w.rss_peak_mb, rss)
                if not w.verdict:
                    w.verdict = self._verdict(w, rss, now)
                    if w.verdict:
                        kill_group(w.pgid)
            time.sleep(self.tick)

    @staticmethod
    def _verdict(w: _Watch, rss: float, now: float) -> str:
        lim = w.limits
        if w.cpu > lim.cpu_seconds:
            return "cpu"
        if now - w.started > lim.wall_seconds:
            return "wall"
        if lim.memory_mb and rss > lim.memory_mb:
            return "memory"
        return ""


_MONITOR: GroupMonitor | None = None
_MONITOR_LOCK = threading.Lock()


def monitor() -> GroupMonitor:
    """This process's monitor (one thread, started at the first watch)."""
    global _MONITOR
    with _MONITOR_LOCK:
        if _MONITOR is None:
            _MONITOR = GroupMonitor()
        return _MONITOR
