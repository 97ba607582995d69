"""Faults of a method cost only its own row: heavy output, leftover processes, a hang with
children, memory; and a bad output folder fails before any work is done."""

import os
import resource
import time
from pathlib import Path

import pytest

from remeshbench.bench.isolation import run_isolated
from remeshbench.datasets import procedural



pytestmark = pytest.mark.usefixtures("child_sees_test_methods")


@pytest.fixture(scope="module")
def mesh():
    return procedural.sphere(300)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie is dead for our purpose
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


def test_heavy_output_does_not_grow_the_parent(mesh):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    run = run_isolated("_isolation_methods:Chatty", *mesh, timeout=120)
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert run.status == "ok", run.error
    # 128 MB were written; the parent keeps only a bounded tail of it
    assert grown_mb < 40, f"parent grew by {grown_mb:.0f} MB"


def test_leftover_children_are_killed(mesh, tmp_path):
    pidfile = tmp_path / "pid"
    run = run_isolated("_isolation_methods:LeavesChild", *mesh,
                       params={"pidfile": str(pidfile)}, timeout=120)
    assert run.status == "ok", run.error
    pid = int(pidfile.read_text())
    for _ in range(50):
        if not _alive(pid):
            break
        time.sleep(0.1)
    assert not _alive(pid), "the method's child process outlived the run"


def test_timeout_kills_the_method_and_its_children(mesh, tmp_path):
    pidfile = tmp_path / "pid"
    run = run_isolated("_isolation_methods:HangsWithChild", *mesh,
                       params={"pidfile": str(pidfile)}, timeout=1)
    assert run.status == "timeout"
    pid = int(pidfile.read_text())
    for _ in range(50):
        if not _alive(pid):
            break
        time.sleep(0.1)
    assert not _alive(pid)


def test_memory_hog_is_oom_under_a_cap(mesh):
    run = run_isolated("_isolation_methods:Hog", *mesh, timeout=120, memory_mb=1500)
    assert run.status == "oom", (run.status, run.error)


def test_workers_die_with_a_killed_runner(mesh, tmp_path):
    """A runner killed with SIGKILL cannot clean up: its worker (and what the worker started)
    notices the parent is gone and ends its process group."""
    import signal
    import subprocess
    import sys

    from remeshbench.bench.isolation import child_environment

    pidfile = tmp_path / "pid"
    code = ("import sys\n"
            "from remeshbench.bench.isolation import run_isolated\n"
            "from remeshbench.datasets import procedural\n"
            "run_isolated('_isolation_methods:HangsWithChild', *procedural.sphere(200),\n"
            "             params={'pidfile': sys.argv[1]}, timeout=600)\n")
    runner = subprocess.Popen([sys.executable, "-c", code, str(pidfile)], env=child_environment())
    deadline = time.time() + 60
    while time.time() < deadline and not (pidfile.exists() and pidfile.read_text()):
        time.sleep(0.1)
    grandchild = int(pidfile.read_text())
    runner.send_signal(signal.SIGKILL)
    runner.wait()
    for _ in range(100):
        if not _alive(grandchild):
            break
        time.sleep(0.1)
    assert not _alive(grandchild), "the method's process outlived its killed runner"


def _processes_with(marker: str) -> list:
    """Live processes whose environment holds ``marker`` (every descendant of a run inherits it,
    also the ones reparented after their parent ended)."""
    found = []
    for environ in Path("/proc").glob("[0-9]*/environ"):
        try:
            if marker.encode() in environ.read_bytes() and _alive(int(environ.parent.name)):
                found.append(int(environ.parent.name))
        except (OSError, ValueError):
            continue
    return found


def test_ctrl_c_stops_a_run_at_once_leaving_no_process_and_resume_completes(tmp_path):
    """SIGINT (what Ctrl-C sends) to `remeshbench run` with two slow tasks in flight: the run
    stops within seconds with a message naming --resume, its fork servers, evaluators and task
    processes are all gone, and --resume completes it."""
    import signal
    import subprocess
    import sys
    import uuid

    from remeshbench.bench.isolation import child_environment
    from remeshbench.io import write_mesh

    folder = tmp_path / "meshes"
    folder.mkdir()
    for i in range(3):
        write_mesh(folder / f"s{i}.obj", *procedural.sphere(300 + 50 * i))
    marker = f"rb-test-{uuid.uuid4().hex}"
    env = child_environment()
    env["PYTHONPATH"] = str(Path(__file__).resolve().parent) + os.pathsep + env["PYTHONPATH"]
    env["REMESHBENCH_TEST_MARK"] = marker
    held = dict(env, REMESHBENCH_TEST_HOLD="60")  # the Slow tasks are in flight at the signal
    argv = [sys.executable, "-m", "remeshbench", "run", "--suite", "folder", "--root",
            str(folder), "--methods", "_runner_support:Slow,csf", "--target-vertices", "150",
            "--samples", "1000", "--jobs", "2", "--no-report", "--out", str(tmp_path / "run")]
    proc = subprocess.Popen(argv, env=held, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    records = tmp_path / "run" / "records.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (records.exists()
                                               and len(records.read_text().splitlines()) >= 2):
        time.sleep(0.05)
    time.sleep(0.5)  # the next tasks (Slow, held) are in flight
    proc.send_signal(signal.SIGINT)
    start = time.monotonic()
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "--resume" in stderr, stderr[-800:]
    assert time.monotonic() - start < 20
    for _ in range(50):
        if not _processes_with(marker):
            break
        time.sleep(0.1)
    assert not _processes_with(marker), "processes of the interrupted run are still running"
    done = len(records.read_text().splitlines()) - 1
    assert done < 6
    resumed = subprocess.run(argv + ["--resume"], env=env, capture_output=True, text=True,
                             timeout=300)
    assert resumed.returncode == 0, resumed.stderr[-800:]
    assert len(records.read_text().splitlines()) - 1 == 6
