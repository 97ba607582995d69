"""Warm, still isolated task processes: one fork server per method, one fresh fork per task.

Starting a Python interpreter and importing numpy, open3d and a method's library costs 0.5-1.5 s,
more than many remeshes of a 10k mesh. A **fork server** is a small process that imports those
once (:func:`preloads`: numpy, the worker, the method's adapter module and the modules it
``requires``) and then only forks: every task runs in its own fresh child of that clean process,
so

- a crash, a hang or a memory blow-up ends only that child (its status is recorded; the server
  is untouched and forks the next task);
- a task never sees another task's state: the server runs no method code itself, and each child
  starts from the server's state right after its imports (numpy's global random state is
  reseeded from the OS, as in a fresh interpreter);
- limits are the same as for a fresh process: each child calls ``setsid`` (its own process group,
  killed as a whole) and sets its address-space limit before the method runs.

A server serves one (method's preloads, environment) pair: a task whose environment differs
(e.g. another ``PYTHONPATH``) gets its own server, so a task sees exactly what a fresh
interpreter started with that environment would see. The server is started with
``start_new_session`` (a terminal's Ctrl-C reaches the runner only) and exits when its control
pipe closes, i.e. when the runner that started it ends in any way, SIGKILL included; its tasks
then see their parent gone and end their process groups (worker's ``_die_with_parent``).

Protocol (one JSON object per line): the runner writes ``{"id", "job", "memory_mb"}`` to the
server's stdin; the server answers on a separate pipe (a preloaded library printing to stdout
cannot garble it) ``{"id", "pid"}`` once forked and ``{"id", "status", "cpu", "maxrss_kb"}``
once the child is reaped (``status`` as :func:`os.waitstatus_to_exitcode`, negative for a
signal; ``cpu`` from the child's rusage, its waited-for children included).

    python -m remeshbench.bench.forkserver RESPONSE_FD LOG MODULE [MODULE ...]

(LOG: the server's own output, removed when it ends cleanly, with its folder once empty, so
that a runner killed with SIGKILL leaves nothing behind either.)

:class:`ForkServerPool` is the runner's side: one server per key, started on first use, kept
for the pool's life (at most ``max_servers``, least recently used idle ones retired first).
"""

from __future__ import annotations

import importlib
import json
import os
import sys
import threading
import time

from ..methods import get_info
from . import tempdirs

__all__ = ["SHARED_PRELOADS", "preloads", "ForkServer", "ForkServerPool", "Spawned",
           "default_pool", "ForkServerError"]

#: Imported by every server: what every task needs before its method runs.
SHARED_PRELOADS = ("numpy", "remeshbench.methods", "remeshbench.methods.plugins",
                   "remeshbench.methods.size_search", "remeshbench.bench.worker")

#: Method families whose adapters import our engine's Python face when they run.
_ENGINE_FAMILIES = ("ours", "cvt", "particle")


class ForkServerError(RuntimeError):
    """A fork server could not be started or died (the task is then run the cold way)."""


def preloads(method: str) -> tuple:
    """Modules a fork server for ``method`` imports before forking: the shared ones, the
    adapter's module and the modules the method ``requires`` (in that order).

    ``module:Class`` references (plug-ins under development, tests) preload their module too: a
    module that fails to import is skipped by the server, and the task's own import then
    reports the error as it would in a fresh interpreter.
    """
    try:
        info = get_info(method)
    except Exception:  # noqa: BLE001 -- an unknown name fails in the task, with its message
        return SHARED_PRELOADS
    extra = [info.entry.partition(":")[0], *info.requires]
    if info.family in _ENGINE_FAMILIES:
        extra.append("remeshbench.methods.csf")
    return SHARED_PRELOADS + tuple(m for m in extra if m and m not in SHARED_PRELOADS)


# --- the server process ---------------------------------------------------------------------

def _send(fd: int, message: dict) -> None:
    data = (json.dumps(message) + "\n").encode()
    while data:
        data = data[os.write(fd, data):]


def _child(job: str, memory_mb, keep: set) -> None:
    """In the fresh fork: isolate, then run the worker on ``job``; never returns."""
    code = 70
    try:
        os.setsid()  # own process group: a timeout kills the method's children too
        import signal

        signal.set_wakeup_fd(-1)
        for sig in (signal.SIGCHLD, signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_DFL)
        if memory_mb:
            import resource

            limit = int(memory_mb) * 2**20
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        os.chdir(job)
        null = os.open(os.devnull, os.O_RDONLY)
        out = os.open("stdout.log", os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        err = os.open("stderr.log", os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        for src, dst in ((null, 0), (out, 1), (err, 2)):
            os.dup2(src, dst)
        for fd in {null, out, err} | keep:
            if fd > 2:
                os.close(fd)
        if "numpy" in sys.modules:  # a fresh interpreter's global random state, not the server's
            sys.modules["numpy"].random.seed()
        from remeshbench.bench import worker

        code = worker.main(job)
    except BaseException:  # noqa: BLE001 -- whatever happens, this process ends here
        import traceback

        traceback.print_exc()
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def serve(response_fd: int, log: str, modules) -> int:
    """The server's loop: preload ``modules``, answer ``ready``, then fork one child per request
    read on stdin until stdin closes; then kill what is still running, remove ``log`` (and the
    pool's folder, when its runner is gone and no other server's log is left) and exit."""
    server = _Server(response_fd)
    server.ready(_preload(modules))
    while server.open or server.closing_children():
        server.step()
    try:
        os.unlink(log)
    except OSError:
        pass
    tempdirs.remove_if_orphaned(os.path.dirname(log))
    return 0


def _preload(modules) -> dict:
    """Import ``modules``; {module: error} of those that fail (their tasks report it as a fresh
    interpreter would)."""
    failed = {}
    for name in modules:
        try:
            importlib.import_module(name)
        except BaseException as exc:  # noqa: BLE001 -- a preload must not end the server
            failed[name] = f"{type(exc).__name__}: {exc}"[:200]
    return failed


class _Server:
    """The fork server's state: its pipes, its children (pid -> request id), the unread bytes."""

    def __init__(self, response_fd: int):
        import selectors
        import signal

        self.response_fd = response_fd
        self.wake_r, wake_w = os.pipe()
        os.set_blocking(wake_w, False)
        signal.set_wakeup_fd(wake_w)  # a SIGCHLD wakes the select below
        signal.signal(signal.SIGCHLD, lambda *_: None)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        self.sel = selectors.DefaultSelector()
        self.sel.register(0, selectors.EVENT_READ, "request")
        self.sel.register(self.wake_r, selectors.EVENT_READ, "child")
        self.keep = {response_fd, self.wake_r, wake_w, self.sel.fileno()}  # closed in children
        self.children: dict = {}
        self.buffer = b""
        self.open = True
        self.closed_at = 0.0

    def ready(self, failed: dict) -> None:
        # a preload that started a Python thread: a fork keeps only the forking thread, so such
        # a server cannot give its tasks what a fresh interpreter would; the runner then starts
        # them fresh instead
        threads = sorted(t.name for t in threading.enumerate() if t is not threading.main_thread())
        _send(self.response_fd, {"ready": os.getpid(), "failed": failed, "threads": threads})

    def closing_children(self) -> bool:
        """After the pipe closed: children still to reap, for at most 10 s."""
        return bool(self.children) and time.monotonic() - self.closed_at < 10.0

    def step(self) -> None:
        for key, _ in self.sel.select(timeout=1.0 if self.open else 0.2):
            if key.data == "child":
                try:
                    os.read(self.wake_r, 4096)
                except BlockingIOError:
                    pass
            else:
                self._requests()
        self._reap()

    def _requests(self) -> None:
        chunk = os.read(0, 65536)
        if not chunk:  # the runner is gone, or done: end every task still running
            self._close()
            return
        self.buffer += chunk
        while b"\n" in self.buffer:
            line, self.buffer = self.buffer.split(b"\n", 1)
            self._fork(json.loads(line))

    def _fork(self, request: dict) -> None:
        sys.stdout.flush()
        sys.stderr.flush()
        try:
            pid = os.fork()
        except OSError as exc:
            _send(self.response_fd, {"id": request["id"], "error": f"fork failed: {exc}"})
            return
        if pid == 0:
            _child(request["job"], request.get("memory_mb"), self.keep)
        self.children[pid] = request["id"]
        _send(self.response_fd, {"id": request["id"], "pid": pid})

    def _close(self) -> None:
        import signal

        self.open, self.closed_at = False, time.monotonic()
        self.sel.unregister(0)
        for pid in self.children:
            for kill in (os.killpg, os.kill):  # the group, or a child not yet its leader
                try:
                    kill(pid, signal.SIGKILL)
                except OSError:
                    pass

    def _reap(self) -> None:
        while self.children:  # every child that ended (SIGCHLD may coalesce)
            try:
                pid, status, usage = os.wait4(-1, os.WNOHANG)
            except ChildProcessError:
                return
            if pid == 0:
                return
            rid = self.children.pop(pid, None)
            if rid is not None:
                _send(self.response_fd, {"id": rid, "status": os.waitstatus_to_exitcode(status),
                                         "cpu": usage.ru_utime + usage.ru_stime,
                                         "maxrss_kb": usage.ru_maxrss})


# --- the runner's side ------------------------------------------------------------------------

class Spawned:
    """One task's process in a fork server: its pid, then its exit status and CPU time."""

    def __init__(self, rid: int):
        self.rid = rid
        self.pid: int | None = None
        self.status: int | None = None  # as os.waitstatus_to_exitcode; None until reaped
        self.cpu = float("nan")
        self.maxrss_kb = 0
        self.error = ""
        self.lost = False  # the server died before reporting the exit
        self.forked = threading.Event()
        self.ended = threading.Event()

    def wait(self, timeout: float | None = None) -> bool:
        """Whether the process ended (or the server was lost) within ``timeout`` seconds."""
        return self.ended.wait(timeout)


class ForkServer:
    """A running fork server with its preloads (see the module docstring)."""

    def __init__(self, modules: tuple, env: dict, workdir: str, start_timeout: float = 120.0):
        import subprocess

        self.modules, self.env = modules, env
        self.last_used = time.monotonic()
        self._lock = threading.Lock()
        self._pending: dict = {}
        self._next = 0
        self.alive = True
        read_fd, write_fd = os.pipe()
        self.log = os.path.join(workdir, f"forkserver-{os.getpid()}-{id(self)}.log")
        with open(self.log, "wb") as log:
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "remeshbench.bench.forkserver", str(write_fd), self.log,
                 *modules],
                stdin=subprocess.PIPE, stdout=log, stderr=log, pass_fds=(write_fd,),
                cwd=workdir, env=env, start_new_session=True)
        os.close(write_fd)
        self._responses = os.fdopen(read_fd, "rb")
        self._ready = threading.Event()
        self.failed: dict = {}
        self.threads: list = []
        self._reader = threading.Thread(target=self._read, name="remeshbench-forkserver",
                                        daemon=True)
        self._reader.start()
        if not self._ready.wait(start_timeout) or not self.alive:
            self.close()
            raise ForkServerError(f"fork server for {modules[-1]} did not start: "
                                  f"{self._log_tail()}")
        if self.threads:
            self.close()
            raise ForkServerError(f"importing {modules[-1]} started Python threads "
                                  f"({', '.join(self.threads)}): its tasks run fresh")

    def _log_tail(self) -> str:
        try:
            with open(self.log, "rb") as fh:
                return fh.read()[-600:].decode(errors="replace").strip() or "no output"
        except OSError:
            return "no log"

    def _read(self) -> None:
        for line in self._responses:
            try:
                message = json.loads(line)
            except ValueError:
                continue
            if "ready" in message:
                self.failed = message.get("failed", {})
                self.threads = message.get("threads", [])
                self._ready.set()
                continue
            with self._lock:
                spawned = self._pending.get(message.get("id"))
            if spawned is None:
                continue
            if "pid" in message:
                spawned.pid = message["pid"]
                spawned.forked.set()
            elif "error" in message:
                spawned.error, spawned.lost = message["error"], True
                spawned.forked.set()
                spawned.ended.set()
            else:
                spawned.status, spawned.cpu = message["status"], message["cpu"]
                spawned.maxrss_kb = message.get("maxrss_kb", 0)
                with self._lock:
                    self._pending.pop(spawned.rid, None)
                spawned.ended.set()
        # the server is gone: every task still pending lost its parent
        self.alive = False
        self._ready.set()
        with self._lock:
            pending, self._pending = list(self._pending.values()), {}
        for spawned in pending:
            spawned.lost = True
            spawned.error = spawned.error or "the fork server ended before the task did"
            spawned.forked.set()
            spawned.ended.set()

    def busy(self) -> int:
        with self._lock:
            return len(self._pending)

    def spawn(self, job: str, memory_mb=None) -> Spawned:
        """Fork a task process for the job folder ``job``; returns once it has a pid.

        Raises
        ------
        ForkServerError
            The server is gone or could not fork.
        """
        with self._lock:
            if not self.alive:
                raise ForkServerError("fork server is not running")
            self._next += 1
            spawned = Spawned(self._next)
            self._pending[spawned.rid] = spawned
            self.last_used = time.monotonic()
            try:
                self.proc.stdin.write((json.dumps({"id": spawned.rid, "job": str(job),
                                                   "memory_mb": memory_mb}) + "\n").encode())
                self.proc.stdin.flush()
            except (OSError, ValueError) as exc:
                self._pending.pop(spawned.rid, None)
                raise ForkServerError(f"fork server is not running: {exc}") from None
        spawned.forked.wait()
        if spawned.pid is None:
            raise ForkServerError(spawned.error or "fork server did not fork")
        return spawned

    def close(self, timeout: float = 5.0) -> None:
        """Close the control pipe (the server ends what still runs and exits), then reap it."""
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout)
        except Exception:  # noqa: BLE001 -- subprocess.TimeoutExpired: make sure it is gone
            self.proc.kill()
            self.proc.wait()
        self._reader.join(timeout)
        self.alive = False


def _env_key(env: dict) -> tuple:
    return tuple(sorted(env.items()))


_SWEPT = False


def _sweep_once() -> None:
    global _SWEPT
    if not _SWEPT:
        _SWEPT = True
        tempdirs.sweep_stale()


class ForkServerPool:
    """Fork servers keyed by (preloads, environment), started on first use.

    Parameters
    ----------
    max_servers : int
        Servers kept at once; past it the least recently used idle one is closed.
    """

    def __init__(self, max_servers: int = 24):
        import tempfile

        self.max_servers = max_servers
        self._servers: dict = {}
        self._starting: dict = {}
        self._refused: dict = {}  # key -> why no server can serve it (tasks then run fresh)
        self._lock = threading.Lock()
        self._pid = os.getpid()
        _sweep_once()  # folders of runners that were killed before they could remove them
        self.workdir = tempfile.mkdtemp(prefix="remeshbench-forkservers-")
        tempdirs.mark_owned(self.workdir)
        self.started = 0  # servers started over the pool's life (for the benchmark)

    def server(self, method: str, env: dict) -> ForkServer:
        """The live server for ``method`` under ``env`` (started, or restarted if it died).

        Raises
        ------
        ForkServerError
        """
        modules = preloads(method)
        key = (modules, _env_key(env))
        while True:
            with self._lock:
                if key in self._refused:
                    raise ForkServerError(self._refused[key])
                server = self._servers.get(key)
                if server is not None and server.alive:
                    server.last_used = time.monotonic()
                    return server
                gate = self._starting.get(key)
                if gate is None:
                    gate = self._starting[key] = threading.Event()
                    break
            gate.wait()  # another thread is starting this server
        try:
            self._retire_idle()
            try:
                server = ForkServer(modules, env, self.workdir)
            except ForkServerError as exc:
                with self._lock:  # not tried again for every task of the method
                    self._refused[key] = str(exc)
                raise
            with self._lock:
                self._servers[key] = server
                self.started += 1
            return server
        finally:
            with self._lock:
                self._starting.pop(key, None)
            gate.set()

    def _retire_idle(self) -> None:
        with self._lock:
            dead = [k for k, s in self._servers.items() if not s.alive]
            for k in dead:
                del self._servers[k]
            idle = sorted((s.last_used, k) for k, s in self._servers.items() if not s.busy())
            retire = []
            while len(self._servers) >= self.max_servers and idle:
                _, k = idle.pop(0)
                retire.append(self._servers.pop(k))
        for s in retire:
            s.close()

    def close(self) -> None:
        """Close every server (their running tasks are ended) and remove the work folder."""
        import shutil

        if os.getpid() != self._pid:  # a forked copy of the pool owns nothing
            return
        with self._lock:
            servers, self._servers = list(self._servers.values()), {}
        for s in servers:
            s.close()
        shutil.rmtree(self.workdir, ignore_errors=True)


_DEFAULT: ForkServerPool | None = None
_DEFAULT_LOCK = threading.Lock()


def default_pool() -> ForkServerPool:
    """This process's pool, for callers that do not bring one (``remesh``, the Python API);
    closed at exit."""
    global _DEFAULT
    with _DEFAULT_LOCK:
        if _DEFAULT is None or _DEFAULT._pid != os.getpid():
            import atexit

            _DEFAULT = ForkServerPool()
            atexit.register(_DEFAULT.close)
        return _DEFAULT


if __name__ == "__main__":
    sys.exit(serve(int(sys.argv[1]), sys.argv[2], sys.argv[3:]))
