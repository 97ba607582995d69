"""``remeshbench run`` as a user runs it: checks before the first task, plain progress lines when
not on a terminal, and a run killed with SIGKILL then resumed equals an uninterrupted one."""

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from remeshbench.bench.isolation import child_environment
from remeshbench.datasets import procedural
from remeshbench.io import write_mesh

HERE = str(Path(__file__).resolve().parent)


def _env():
    env = child_environment()
    env["PYTHONPATH"] = HERE + os.pathsep + env["PYTHONPATH"]
    env.pop("REMESHBENCH_SHREC", None)
    return env


def _cli(*argv, cwd, timeout=300):
    return subprocess.run([sys.executable, "-m", "remeshbench", "run", *argv], capture_output=True,
                          text=True, timeout=timeout, cwd=cwd, env=_env())


@pytest.fixture(scope="module")
def mesh_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("meshes")
    write_mesh(folder / "sphere.obj", *procedural.sphere(600))
    write_mesh(folder / "torus.obj", *procedural.torus(700))
    return folder


def _records(out):
    return list(csv.DictReader(open(out / "records.csv")))


def test_unknown_method_stops_at_once_writing_nothing(tmp_path):
    r = _cli("--suite", "quick", "--methods", "csf,no-such-method", "--out", "res", cwd=tmp_path)
    assert r.returncode == 2
    assert "unknown method 'no-such-method'" in r.stderr and "csf-authors-code" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "res").exists()


def test_a_suite_without_meshes_says_where_to_put_them(tmp_path):
    r = _cli("--suite", "shrec", "--methods", "csf", "--out", "res", cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "REMESHBENCH_SHREC" in r.stderr and "--root DIR" in r.stderr and "root=" not in r.stderr
    assert not (tmp_path / "res").exists()
    r = _cli("--suite", "folder", "--root", str(tmp_path / "empty"), "--methods", "csf",
             "--out", "res", cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr and not (tmp_path / "res").exists()


def test_an_unwritable_out_stops_before_loading(tmp_path):
    (tmp_path / "f").write_text("a file, not a folder")
    r = _cli("--suite", "quick", "--methods", "csf", "--out", "f/res", cwd=tmp_path)
    assert r.returncode == 2 and "--out f/res" in r.stderr and "loading" not in r.stderr


def test_a_run_prints_plain_progress_and_a_summary(tmp_path, mesh_folder):
    r = _cli("--suite", "folder", "--root", str(mesh_folder), "--methods",
             "csf,_isolation_methods:Raises", "--target-vertices", "300", "--samples", "2000",
             "--jobs", "2", "--out", "res", "--no-repair", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    progress = [line for line in r.stderr.splitlines() if line.startswith("[")]
    assert [line[:5] for line in progress] == ["[1/4]", "[2/4]", "[3/4]", "[4/4]"]
    assert "eta" in progress[0] and "\x1b[" not in r.stderr  # no terminal codes into a pipe
    assert "failures 2 (exception 2)" in progress[-1]
    summary = r.stdout.splitlines()
    assert any(line.split()[:3] == ["quality", "csf", "2/2"] for line in summary)
    assert any("_isolation_methods:Raises" in line and "0/2" in line for line in summary)
    assert "run directory: res" in r.stdout
    assert {row["status"] for row in _records(tmp_path / "res")} == {"ok", "exception"}
    again = _cli("--suite", "folder", "--root", str(mesh_folder), "--methods", "csf",
                 "--out", "res", cwd=tmp_path)
    assert again.returncode == 2 and "--resume" in again.stderr


def test_sigkill_then_resume_equals_an_uninterrupted_run(tmp_path, mesh_folder):
    argv = ["--suite", "folder", "--root", str(mesh_folder), "--methods",
            "csf,_isolation_methods:Identity,_runner_support:Slow", "--target-vertices", "300",
            "--samples", "2000", "--jobs", "1", "--max-target-ratio", "1.0", "--no-report"]
    whole = _cli(*argv, "--out", "whole", cwd=tmp_path)
    assert whole.returncode == 0, whole.stderr
    proc = subprocess.Popen([sys.executable, "-m", "remeshbench", "run", *argv, "--out", "cut"],
                            cwd=tmp_path, env=_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    records = tmp_path / "cut" / "records.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if records.exists() and len(records.read_text().splitlines()) >= 3:  # header + 2 tasks
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    cut = _records(tmp_path / "cut")
    assert 2 <= len(cut) < 6
    resumed = _cli(*argv, "--out", "cut", "--resume", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{len(cut)} of 6 tasks already recorded" in resumed.stderr
    a = {r["task_key"]: r for r in _records(tmp_path / "whole")}
    rows = _records(tmp_path / "cut")
    b = {r["task_key"]: r for r in rows}
    assert len(rows) == len(b) == 6 and set(a) == set(b)
    for key, row in a.items():
        for column in ("mesh", "method", "method_version", "status", "target_vertices", "vertices",
                       "faces", "Q_min", "Q_avg", "Hd", "Md", "Hd_vertex", "euler"):
            assert row[column] == b[key][column], (row["mesh"], row["method"], column)


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")  # killed, not yet reaped: not running


def _descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (walking /proc's parent links), whatever its session."""
    parents = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parents.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = set(), [pid]
    while todo:
        for child in parents.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_ctrl_c_stops_a_run_naming_resume_and_resume_completes_it(tmp_path, mesh_folder):
    """Ctrl-C as a terminal sends it (SIGINT to the run's whole process group) with tasks in
    flight: exit 130 naming --resume, no process of the run (pool workers, methods' processes
    in their own sessions) left behind, and --resume ends with the uninterrupted run's records."""
    argv = ["--suite", "folder", "--root", str(mesh_folder), "--methods",
            "_isolation_methods:Identity,_runner_support:SlowLeavesPid", "--target-vertices",
            "300", "--samples", "2000", "--jobs", "2", "--max-target-ratio", "1.0",
            "--no-report"]
    pids = tmp_path / "pids"
    pids.mkdir()
    env = _env()
    env["REMESHBENCH_TEST_PIDS"] = str(pids)
    env["REMESHBENCH_TEST_HOLD"] = "60"  # no task can finish before the signal, however loaded
    proc = subprocess.Popen([sys.executable, "-m", "remeshbench", "run", *argv, "--out", "cut"],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None and not any(pids.iterdir()):
        time.sleep(0.05)  # a SlowLeavesPid task is in flight
    assert proc.poll() is None, "the run finished before it could be interrupted"
    time.sleep(0.3)
    below = _descendants(proc.pid)
    assert below, "no worker or method process seen under the run"
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err[-2000:]
    assert "interrupted" in err and "--resume --out cut" in err and "Traceback" not in err, err
    methods = {int(p.name) for p in pids.iterdir()}
    deadline = time.monotonic() + 10
    while any(_alive(p) for p in below | methods) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [p for p in below | methods if _alive(p)]
    assert not left, f"processes outlived the interrupted run: {left}"
    cut = _records(tmp_path / "cut") if (tmp_path / "cut" / "records.csv").exists() else []
    assert len(cut) < 4
    resumed = _cli(*argv, "--out", "cut", "--resume", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert not cut or f"{len(cut)} of 4 tasks already recorded" in resumed.stderr
    whole = _cli(*argv, "--out", "whole", cwd=tmp_path)
    assert whole.returncode == 0, whole.stderr
    a = {r["task_key"]: r for r in _records(tmp_path / "whole")}
    rows = _records(tmp_path / "cut")
    b = {r["task_key"]: r for r in rows}
    assert len(rows) == len(b) == 4 and set(a) == set(b)
    for key, row in a.items():
        for column in ("mesh", "method", "status", "vertices", "faces", "Q_min", "Hd"):
            assert row[column] == b[key][column], (row["mesh"], row["method"], column)


def test_an_unavailable_method_is_named_with_its_install_command_and_recorded(
        tmp_path, mesh_folder, monkeypatch, capsys):
    from remeshbench.cli import main
    from remeshbench.methods import registry
    from remeshbench.methods.base import MethodInfo

    monkeypatch.setitem(registry.BUILTIN, "fake-missing", MethodInfo(
        "fake-missing", "no_such_module_xyz:Nope", "test", "needs a module that is not here",
        requires=("no_such_module_xyz",), extra="fake"))
    rc = main(["run", "--suite", "folder", "--root", str(mesh_folder), "--methods",
               "fake-missing,csf", "--target-vertices", "300", "--samples", "2000",
               "--out", str(tmp_path / "res"), "--no-report"])
    err = capsys.readouterr().err
    assert rc == 0, err
    line = next(x for x in err.splitlines() if "'fake-missing'" in x)
    assert "unavailable" in line and "remeshbench[fake]" in line and "not run" in line
    assert err.index(line) < err.index("loading suite")
    rows = _records(tmp_path / "res")
    assert sorted((r["method"], r["status"]) for r in rows) == [
        ("csf", "ok"), ("csf", "ok"), ("fake-missing", "unavailable"), ("fake-missing", "unavailable")]


def test_the_paper_preset_lists_delaunay_gpu_as_unavailable(monkeypatch):
    from remeshbench.bench.plan import resolve_methods
    from remeshbench.bench.spec import load_preset
    from remeshbench.methods import registry
    from remeshbench.methods.base import MethodInfo

    if "delaunay-gpu" not in registry.list_methods():  # registered by the competitors' branch
        monkeypatch.setitem(registry.BUILTIN, "delaunay-gpu", MethodInfo(
            "delaunay-gpu", "no_such_module_xyz:Nope", "test", "no implementation runs here",
            requires=("no_such_gpu_module",)))
    methods = resolve_methods(load_preset("paper"))
    quality = {m.spec.name: m for m in methods["quality"]}
    assert not quality["delaunay-gpu"].available and quality["delaunay-gpu"].why
    assert quality["csf"].available and quality["csf"].version
    assert [m.spec.label for m in methods["timing-grid"]] == ["csf", "csf-1thread"]
    timing = {m.spec.label: m for m in methods["timing"]}  # Figure 16: the paper's methods too
    assert list(timing) == ["adaptive-dunyach", "cvt-lloyd", "particle", "delaunay-gpu", "csf",
                            "csf-1thread"] and not timing["delaunay-gpu"].available


def test_help_names_every_shipped_preset(tmp_path):
    from remeshbench.bench.spec import list_presets

    result = _cli("--help", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    text = " ".join(result.stdout.split())  # argparse wraps the help
    assert "paper-small" in list_presets()
    for name in list_presets():
        assert name in text, name


def test_dry_run_prints_the_tasks_and_writes_nothing(tmp_path, mesh_folder):
    r = _cli("--suite", "folder", "--root", str(mesh_folder), "--methods", "csf,delaunay-gpu",
             "--target-vertices", "300,400", "--max-target-ratio", "none", "--repeats", "2",
             "--out", "res", "--dry-run",
             cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    rows = {tuple(line.split()[:4]) for line in r.stdout.splitlines()}
    # 2 meshes x 2 targets x 2 repeats per method; delaunay-gpu planned but not runnable
    assert ("quality", "csf", "8", "8") in rows and ("quality", "delaunay-gpu", "8", "0") in rows
    assert "16 tasks, 8 runnable, 8 unavailable" in r.stdout and "300, 400; 2; 2" in r.stdout
    assert not (tmp_path / "res").exists() and "[1/" not in r.stderr  # nothing run or written
