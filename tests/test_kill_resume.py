"""SIGKILL of the runner at random points, each followed by --resume: the records equal an
uninterrupted run's (no lost, no duplicated rows), also when a run is killed twice and with two
jobs in flight. (test_run_cli.py kills at one fixed point, after two records.)"""

import random
import signal
import subprocess
import sys
import time

from test_run_cli import _cli, _env, _records, mesh_folder  # noqa: F401 -- fixture reused

ARGV = ["--suite", "folder", "--methods", "csf,_isolation_methods:Identity,_runner_support:Slow",
        "--target-vertices", "300", "--samples", "2000", "--jobs", "2",
        "--max-target-ratio", "1.0", "--no-report"]
COMPARED = ("mesh", "method", "method_version", "status", "target_vertices", "vertices", "faces",
            "Q_min", "Q_avg", "Hd", "Md", "Hd_vertex", "euler")


def _kill_after(argv, out, cwd, seconds):
    proc = subprocess.Popen([sys.executable, "-m", "remeshbench", "run", *argv, "--out", out],
                            cwd=cwd, env=_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    finished = proc.poll() is not None
    if not finished:
        proc.send_signal(signal.SIGKILL)
    proc.wait()
    return finished


def test_random_kills_then_resume_equal_an_uninterrupted_run(tmp_path, mesh_folder):
    argv = ARGV[:2] + ["--root", str(mesh_folder)] + ARGV[2:]
    start = time.monotonic()
    whole = _cli(*argv, "--out", "whole", cwd=tmp_path)
    duration = time.monotonic() - start
    assert whole.returncode == 0, whole.stderr
    reference = {r["task_key"]: r for r in _records(tmp_path / "whole")}
    rng = random.Random(12)  # seeded: the same kill points every CI run
    for attempt in range(3):
        out = f"cut{attempt}"
        # one or two kills at random points of the run's duration (start-up included)
        for kill in range(1 + attempt % 2):
            if _kill_after(argv + (["--resume"] if kill else []), out, tmp_path,
                           rng.uniform(0.3, 0.9) * duration):
                break
        resumed = _cli(*argv, "--out", out, "--resume", cwd=tmp_path)
        assert resumed.returncode == 0, resumed.stderr
        rows = _records(tmp_path / out)
        got = {r["task_key"]: r for r in rows}
        assert len(rows) == len(got), f"attempt {attempt}: duplicated rows"
        assert set(got) == set(reference), f"attempt {attempt}: lost or extra rows"
        for key, row in reference.items():
            for column in COMPARED:
                assert row[column] == got[key][column], (attempt, row["mesh"], row["method"],
                                                         column)
