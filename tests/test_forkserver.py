"""Warm task processes keep every guarantee of a fresh interpreter: each task is its own fork of
a server that only imported, so a crash costs only that task, no task sees another's state, the
environment is the caller's, and a dead server is replaced."""

import os
import signal
import time

import numpy as np
import pytest

from remeshbench.bench.forkserver import ForkServerPool, preloads
from remeshbench.bench.isolation import run_isolated
from remeshbench.datasets import procedural

pytestmark = pytest.mark.usefixtures("child_sees_test_methods")


@pytest.fixture(scope="module")
def mesh():
    return procedural.sphere(200)


@pytest.fixture
def pool():
    p = ForkServerPool()
    yield p
    p.close()


def test_tasks_run_in_fresh_forks_of_one_server(mesh, pool):
    runs = [run_isolated("_isolation_methods:SeesState", *mesh, pool=pool) for _ in range(3)]
    assert all(r.status == "ok" and r.start == "fork-server" for r in runs), runs[0].error
    assert pool.started == 1
    pids = {r.info["pid"] for r in runs}
    parents = {r.info["ppid"] for r in runs}
    assert len(pids) == 3 and len(parents) == 1  # a new process per task, one server
    # what a task left behind (a module global, an environment variable) is not seen by the next
    assert all(r.info["global"] is None and r.info["env"] is None for r in runs)
    # numpy's global random state is reseeded per task, as in a fresh interpreter
    assert len({r.info["random"] for r in runs}) == 3


def test_a_crash_costs_only_its_task(mesh, pool):
    before = run_isolated("_isolation_methods:SeesState", *mesh, pool=pool)
    crash = run_isolated("_isolation_methods:Segfault", *mesh, pool=pool)
    after = run_isolated("_isolation_methods:SeesState", *mesh, pool=pool)
    assert crash.status == "crash" and "SIGSEGV" in crash.error
    assert before.status == after.status == "ok"
    assert before.info["ppid"] == after.info["ppid"], "the server survived the crash"


def test_a_changed_environment_gets_its_own_server(mesh, pool, monkeypatch):
    first = run_isolated("_isolation_methods:SeesState", *mesh, pool=pool)
    monkeypatch.setenv("REMESHBENCH_TEST_VISIBLE", "yes")
    second = run_isolated("_isolation_methods:SeesState", *mesh, pool=pool)
    assert first.info["seen_env"] is None and second.info["seen_env"] == "yes"
    assert first.info["ppid"] != second.info["ppid"] and pool.started == 2


def test_a_killed_server_is_a_crash_of_its_task_then_replaced(mesh, pool, tmp_path):
    import threading

    result = {}
    pidfile = tmp_path / "pid"

    def hang():
        result["run"] = run_isolated("_isolation_methods:HangsWithChild", *mesh, pool=pool,
                                     params={"pidfile": str(pidfile)}, timeout=60)

    thread = threading.Thread(target=hang)
    thread.start()
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (pidfile.exists() and pidfile.read_text()):
        time.sleep(0.05)
    [server] = pool._servers.values()
    os.kill(server.proc.pid, signal.SIGKILL)
    thread.join(60)
    assert result["run"].status == "crash" and "fork server" in result["run"].error
    again = run_isolated("_isolation_methods:Identity", *mesh, pool=pool)
    assert again.status == "ok" and pool.started == 2


def test_without_a_server_the_task_runs_in_a_fresh_interpreter(mesh, monkeypatch):
    monkeypatch.setenv("REMESHBENCH_FORKSERVER", "0")
    r = run_isolated("_isolation_methods:Identity", *mesh)
    assert r.status == "ok" and r.start == "fresh-process"
    assert np.array_equal(r.vertices, mesh[0]) and r.cpu_seconds > 0


def test_servers_preload_the_method_and_what_it_requires():
    mods = preloads("meshlab-isotropic")
    assert "numpy" in mods and "pymeshlab" in mods and "remeshbench.methods.meshlab" in mods
    assert "remeshbench.methods.csf" in preloads("csf")
    assert preloads("no-such-method")[-1] == "remeshbench.bench.worker"


def test_closing_the_pool_ends_its_servers(mesh):
    pool = ForkServerPool()
    run_isolated("_isolation_methods:Identity", *mesh, pool=pool)
    [server] = pool._servers.values()
    pool.close()
    assert server.proc.poll() is not None and not os.path.exists(pool.workdir)


def test_a_module_that_starts_a_thread_at_import_runs_its_tasks_fresh(mesh, pool):
    r = run_isolated("_thread_at_import:ThreadAtImport", *mesh, pool=pool)
    assert r.status == "ok" and r.start == "fresh-process" and r.info["thread_alive"]
    again = run_isolated("_thread_at_import:ThreadAtImport", *mesh, pool=pool)
    assert again.start == "fresh-process" and pool.started == 0  # refused once, not retried


def test_a_killed_runner_leaves_no_server_and_no_folder(tmp_path):
    """SIGKILL of a process that holds a pool: its servers see their pipe close, end, and
    remove their logs and the pool's folder."""
    import subprocess
    import sys

    from remeshbench.bench.isolation import child_environment

    code = ("import sys, time\n"
            "from remeshbench.bench.forkserver import ForkServerPool\n"
            "from remeshbench.bench.isolation import run_isolated, child_environment\n"
            "from remeshbench.datasets import procedural\n"
            "pool = ForkServerPool()\n"
            "r = run_isolated('_isolation_methods:Identity', *procedural.sphere(100), pool=pool)\n"
            "[s] = pool._servers.values()\n"
            "print(pool.workdir, s.proc.pid, r.status, flush=True)\n"
            "time.sleep(600)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], env=child_environment(),
                            stdout=subprocess.PIPE, text=True)
    workdir, server, status = proc.stdout.readline().split()
    assert status == "ok" and os.path.isdir(workdir)
    proc.kill()
    proc.wait()
    for _ in range(100):
        if not os.path.exists(workdir) and not os.path.exists(f"/proc/{server}"):
            break
        time.sleep(0.1)
    assert not os.path.exists(f"/proc/{server}") and not os.path.exists(workdir)
