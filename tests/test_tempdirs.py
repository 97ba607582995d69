"""A killed runner's temporary folders are removed by the next runner, and nothing else is."""

import os
import signal
import socket
import subprocess
import sys
import time

import pytest

from remeshbench.bench import tempdirs

HOST = socket.gethostname()


def _dead_pid():
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def _folder(root, name, owner=None):
    path = root / name
    path.mkdir()
    (path / "in.npy").write_bytes(b"x")
    if owner is not None:
        (path / tempdirs.OWNER_FILE).write_text(owner)
    return path


def test_only_folders_of_a_gone_owner_on_this_host_are_removed(tmp_path):
    me = os.getpid()
    started = tempdirs._start_time(me) or "-"
    dead = _folder(tmp_path, "remeshbench-job-dead", f"{_dead_pid()} - {HOST}\n")
    dead_pool = _folder(tmp_path, "remeshbench-forkservers-dead", f"{_dead_pid()} - {HOST}\n")
    reused = _folder(tmp_path, "remeshbench-job-reused", f"{me} 1 {HOST}\n")  # pid reused since
    mine = _folder(tmp_path, "remeshbench-job-mine", f"{me} {started} {HOST}\n")
    other_host = _folder(tmp_path, "remeshbench-job-host", f"{_dead_pid()} - not-{HOST}\n")
    legacy = _folder(tmp_path, "remeshbench-job-legacy")  # no owner file
    foreign = _folder(tmp_path, "someone-job-dead", f"{_dead_pid()} - {HOST}\n")

    removed = tempdirs.sweep_stale(tmp_path)

    assert sorted(removed) == sorted([dead, dead_pool] + ([reused] if started != "-" else []))
    assert not dead.exists() and not dead_pool.exists()
    for kept in (mine, other_host, legacy, foreign):
        assert kept.exists(), kept.name


def test_a_marked_folder_names_this_process(tmp_path):
    tempdirs.mark_owned(tmp_path)
    pid, started, host = (tmp_path / tempdirs.OWNER_FILE).read_text().split()
    assert int(pid) == os.getpid() and host == HOST
    assert tempdirs._owner_alive(f"{pid} {started} {host}")


@pytest.mark.usefixtures("child_sees_test_methods")
def test_the_next_runner_removes_what_a_killed_runner_left(tmp_path):
    root = tmp_path / "tmp"
    pids = tmp_path / "pids"
    root.mkdir()
    pids.mkdir()
    env = dict(os.environ, TMPDIR=str(root), REMESHBENCH_TEST_HOLD="60",
               REMESHBENCH_TEST_PIDS=str(pids))
    runner = subprocess.Popen(
        [sys.executable, "-c",
         "from remeshbench.bench.isolation import run_isolated\n"
         "from remeshbench.datasets import procedural\n"
         "run_isolated('_runner_support:SlowLeavesPid', *procedural.sphere(100), timeout=120)\n"],
        env=env, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while not any(pids.iterdir()) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert any(pids.iterdir()), "the task never started"
        left = sorted(p.name.rsplit("-", 1)[0] for p in root.iterdir())
        assert left == ["remeshbench-forkservers", "remeshbench-job"], left
    finally:
        os.killpg(runner.pid, signal.SIGKILL)  # the runner, as an OOM killer would
        runner.wait()
        for task in pids.iterdir():  # the task's process, which no limit watches any more
            try:
                os.kill(int(task.name), signal.SIGKILL)
            except ProcessLookupError:
                pass
    assert len(list(root.iterdir())) == 2, "the killed runner removed its folders itself"

    subprocess.run([sys.executable, "-c",
                    "from remeshbench.bench.forkserver import ForkServerPool\n"
                    "ForkServerPool().close()\n"], env=env, check=True, timeout=120)

    assert list(root.iterdir()) == [], "the next runner left the killed runner's folders"


def test_an_owner_that_has_begun_to_exit_counts_as_gone(monkeypatch):
    # The kernel flags a process PF_EXITING before it closes its files: a fork server that sees
    # its pipe close may still see the killed runner running, and must not keep its folder then.
    # Faked stat fields (the window is too short to hit on purpose); red without the flag test.
    pid = os.getpid()
    owner = f"{pid} {tempdirs._start_time(pid) or '-'} {HOST}"
    fields = tempdirs._stat(pid)
    assert tempdirs._owner_alive(owner)
    exiting = list(fields)
    exiting[6] = str(int(fields[6]) | tempdirs._PF_EXITING)
    monkeypatch.setattr(tempdirs, "_stat", lambda p: exiting if p == pid else fields)
    assert not tempdirs._owner_alive(owner)


def test_a_killed_owner_not_yet_reaped_counts_as_gone():
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        owner = f"{proc.pid} {tempdirs._start_time(proc.pid) or '-'} {HOST}"
        assert tempdirs._owner_alive(owner)
        proc.kill()
        for _ in range(100):  # a zombie until waited for
            if (tempdirs._stat(proc.pid) or ["?"])[0] == "Z":
                break
            time.sleep(0.05)
        assert not tempdirs._owner_alive(owner)
    finally:
        proc.kill()
        proc.wait()
