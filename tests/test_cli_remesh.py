"""`remeshbench remesh`: every method isolated, checks before the run, statuses and exit codes,
the --json record, the variant it ran, and progress on a terminal only."""

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from remeshbench.cli import main
from remeshbench.cli.remesh import parse_params
from remeshbench.datasets import procedural
from remeshbench.errors import InvalidInputError
from remeshbench.io import read_mesh, write_mesh

TESTS = str(Path(__file__).resolve().parent)
RECORD_KEYS = {"status", "error", "vertices", "faces", "seconds", "method_version"}


def _env():
    """The same remeshbench as the tests (not a source tree that happens to be the working
    directory), and tests/ importable for the misbehaving methods."""
    from remeshbench.bench.isolation import child_environment

    env = child_environment()
    env["PYTHONPATH"] = env["PYTHONPATH"] + os.pathsep + TESTS
    return env


def cli(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "remeshbench", *map(str, args)],
                          capture_output=True, text=True, timeout=300, cwd=tempfile.gettempdir(),
                          env=_env(), **kwargs)


def last_record(stdout: str) -> dict:
    """--json promises that the LAST line of stdout is the record."""
    return json.loads(stdout.strip().splitlines()[-1])


@pytest.fixture(autouse=True)
def _methods_importable(monkeypatch):
    # for main(argv) in this process: the method's child process inherits PYTHONPATH
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(
        [TESTS] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))


@pytest.fixture(scope="module")
def knot_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "knot.ply"
    write_mesh(path, *procedural.torus_knot(4000, seed=5))
    return path


@pytest.fixture(scope="module")
def sphere_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "sphere.obj"
    write_mesh(path, *procedural.sphere(200))
    return path


def run_main(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


# --- our methods, isolated like any other ---------------------------------------------------


@pytest.mark.parametrize("out_ext", ["obj", "ply", "off", "stl"])
def test_remesh_writes_every_format(knot_file, tmp_path, out_ext):
    out = tmp_path / f"out.{out_ext}"
    r = cli("remesh", knot_file, out, "--method", "csf", "--target-vertices", 1500, "--json")
    assert r.returncode == 0, r.stderr
    record = last_record(r.stdout)
    assert RECORD_KEYS <= set(record)
    assert record["status"] == "ok" and abs(record["vertices"] - 1500) <= 75
    assert record["seconds"] > 0 and record["faces"] > 0 and record["written"] is True
    assert record["method_version"]
    mesh = read_mesh(out)
    # STL stores triangle soups: the reader merges the corners back into shared vertices
    assert len(mesh.vertices) == record["vertices"] and len(mesh.faces) == record["faces"]


def test_shortcuts_reach_our_engine_and_the_variant_is_printed(knot_file, tmp_path):
    out = tmp_path / "a.obj"
    r = cli("remesh", knot_file, out, "--variant", "authors-code", "--scale", 1.5,
            "--iterations", 2, "--json")
    assert r.returncode == 0, r.stderr
    record = last_record(r.stdout)
    info = record["info"]
    assert info["variant"] == "authors-code" and info["scale"] == 1.5
    assert len(info["iterations"]) == 2
    assert record["variant"] == "authors-code"
    assert record["params"] == {"variant": "authors-code", "scale": 1.5, "iterations": 2}
    # the human line names what ran
    r = cli("remesh", knot_file, out, "--method", "csf-authors-code", "--scale", 2)
    assert r.returncode == 0, r.stderr
    assert "variant authors-code" in r.stdout and "csf-authors-code" in r.stdout
    r = cli("remesh", knot_file, out, "--scale", 2)
    assert "variant paper" in r.stdout


# --- statuses of the one vocabulary, from misbehaving methods ------------------------------


def test_segfaulting_method_is_a_crash_not_a_dead_shell(sphere_file, tmp_path, capsys):
    out = tmp_path / "o.obj"
    code, stdout, stderr = run_main(capsys, "remesh", sphere_file, out,
                                    "--method", "_isolation_methods:Segfault", "--json")
    # this very process survived the segfault and reports it
    assert code == 1
    record = last_record(stdout)
    assert RECORD_KEYS <= set(record)
    assert record["status"] == "crash" and "SIGSEGV" in record["error"]
    assert record["vertices"] is None and record["written"] is False and not out.exists()
    assert "crash" in stderr and "not written" in stderr


def test_hanging_method_is_a_timeout(sphere_file, tmp_path):
    t = time.perf_counter()
    r = cli("remesh", sphere_file, tmp_path / "o.obj", "--method", "_isolation_methods:Hang",
            "--timeout", 2, "--json")
    assert r.returncode == 1 and time.perf_counter() - t < 30
    record = last_record(r.stdout)
    assert record["status"] == "timeout" and "2 s" in record["error"]


def test_raising_method_is_an_exception_with_its_message(sphere_file, tmp_path, capsys):
    code, stdout, _ = run_main(capsys, "remesh", sphere_file, tmp_path / "o.obj",
                               "--method", "_isolation_methods:Raises", "--json")
    record = last_record(stdout)
    assert code == 1 and record["status"] == "exception" and "boom at face 7" in record["error"]


def test_input_the_method_rejects_is_an_exception(tmp_path, capsys):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    path = tmp_path / "fin.off"
    write_mesh(path, v, np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]]))
    code, stdout, _ = run_main(capsys, "remesh", path, tmp_path / "o.off", "--json")
    record = last_record(stdout)
    assert code == 1 and record["status"] == "exception"
    assert "non-manifold edge" in record["error"] and not (tmp_path / "o.off").exists()


def test_invalid_output_is_reported_and_written_unrepaired(sphere_file, tmp_path, capsys):
    out = tmp_path / "dup.obj"
    code, stdout, _ = run_main(capsys, "remesh", sphere_file, out,
                               "--method", "_isolation_methods:Duplicates", "--json")
    record = last_record(stdout)
    assert code == 1 and record["status"] == "invalid_output"
    assert "5 duplicate faces" in record["error"] and record["written"] is True
    n_in = len(read_mesh(sphere_file).faces)
    assert len(read_mesh(out).faces) == n_in + 5  # as the method returned it, not cleaned


@pytest.mark.parametrize("method, why", [("_cli_methods:BadIndices", "out of range"),
                                         ("_cli_methods:NaNVertices", "NaN or infinite")])
def test_output_no_file_can_hold_is_invalid_and_not_written(sphere_file, tmp_path, capsys,
                                                              method, why):
    out = tmp_path / "bad.obj"
    code, stdout, _ = run_main(capsys, "remesh", sphere_file, out, "--method", method, "--json")
    record = last_record(stdout)
    assert code == 1 and record["status"] == "invalid_output" and why in record["error"]
    assert record["written"] is False and not out.exists()


def test_target_not_reached_keeps_the_mesh_and_exits_3(sphere_file, tmp_path, capsys):
    out = tmp_path / "miss.obj"
    code, stdout, _ = run_main(capsys, "remesh", sphere_file, out, "--method",
                               "_isolation_methods:MissesTarget", "--target-vertices", 10, "--json")
    record = last_record(stdout)
    assert code == 3 and record["status"] == "target_not_reached" and record["written"] is True
    assert "not reached" in record["error"] and out.exists()


def test_unavailable_method_names_the_install_command_before_reading(tmp_path, capsys,
                                                                      monkeypatch):
    import remeshbench.methods as methods

    why = "module 'pymeshlab' is not installed (pip install remeshbench[competitors])"
    monkeypatch.setattr(methods, "is_available", lambda name: (False, why))
    code, stdout, stderr = run_main(capsys, "remesh", tmp_path / "absent.obj",
                                    tmp_path / "o.obj", "--method", "csf", "--json")
    record = last_record(stdout)
    assert code == 4 and record["status"] == "unavailable"
    assert "pip install remeshbench[competitors]" in record["error"]
    assert "unavailable" in stderr


def test_unknown_method_lists_the_known_ones(sphere_file, tmp_path, capsys):
    code, _, stderr = run_main(capsys, "remesh", sphere_file, tmp_path / "o.obj",
                               "--method", "no-such")
    assert code == 2 and "unknown method 'no-such'" in stderr and "csf" in stderr
    assert "Traceback" not in stderr


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")  # a killed, not yet reaped process is not running


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_ctrl_c_stops_the_methods_process_too(sphere_file, tmp_path):
    import signal

    pidfile = tmp_path / "pid"
    proc = subprocess.Popen([sys.executable, "-m", "remeshbench", "remesh", str(sphere_file),
                             str(tmp_path / "o.obj"), "--method", "_cli_methods:SleepsWithPid",
                             "--param", f"pidfile={pidfile}"], env=_env(),
                            cwd=tempfile.gettempdir(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not pidfile.exists() or not pidfile.read_text():
        assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()
        time.sleep(0.1)
    child = int(pidfile.read_text())
    assert _alive(child)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err
    deadline = time.monotonic() + 10
    while _alive(child) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(child), "the method's process outlived the interrupted command"


# --- --param ---------------------------------------------------------------------------------


def test_param_values_are_json_when_they_parse_else_strings():
    got = parse_params(["a=3", "b=0.5", "c=true", "d=[1, 2]", 'e="q"', "f=hello", "g=x=y",
                        "h=", "i=null"])
    assert got == {"a": 3, "b": 0.5, "c": True, "d": [1, 2], "e": "q", "f": "hello",
                   "g": "x=y", "h": "", "i": None}
    with pytest.raises(InvalidInputError, match="KEY=VALUE"):
        parse_params(["novalue"])
    with pytest.raises(InvalidInputError, match="given twice"):
        parse_params(["a=1", "a=2"])


def test_params_reach_the_method_in_its_process(sphere_file, tmp_path, capsys):
    code, stdout, _ = run_main(capsys, "remesh", sphere_file, tmp_path / "o.obj",
                               "--method", "_cli_methods:EchoParams", "--param", "k=[1, 2]",
                               "--param", "mode=fast", "--target-vertices", 77, "--json")
    record = last_record(stdout)
    assert code == 0, record
    assert record["info"] == {"params": {"k": [1, 2], "mode": "fast"}, "target": 77}


def test_what_reading_changed_is_reported(tmp_path, capsys):
    quads = tmp_path / "quads.obj"
    quads.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\n"
                     "f 1 4 3 2\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n")  # outward
    code, stdout, _ = run_main(capsys, "remesh", quads, tmp_path / "o.obj",
                               "--method", "_isolation_methods:Identity", "--json")
    record = last_record(stdout)
    assert code == 0 and any("fan-triangulated" in n for n in record["input_notes"])
    code, _, stderr = run_main(capsys, "remesh", quads, tmp_path / "o.obj",
                               "--method", "_isolation_methods:Identity")
    assert code == 0 and "1 polygon(s) with more than 3 corners fan-triangulated" in stderr


def test_shortcuts_are_for_our_engine_only(sphere_file, tmp_path, capsys):
    code, _, stderr = run_main(capsys, "remesh", sphere_file, tmp_path / "o.obj",
                               "--method", "_cli_methods:EchoParams", "--variant", "paper")
    assert code == 2 and "--param variant=VALUE" in stderr
    code, _, stderr = run_main(capsys, "remesh", sphere_file, tmp_path / "o.obj",
                               "--scale", 1, "--param", "scale=2")
    assert code == 2 and "both as --scale and as --param" in stderr


# --- checks before the method runs -------------------------------------------------------------
# The method of these tests leaves a marker file when it runs: a check made after it would not
# keep it from running.


def _refused(capsys, tmp_path, input_file, out, *extra):
    marker = tmp_path / "ran.marker"
    code, stdout, stderr = run_main(capsys, "remesh", input_file, out, "--method",
                                    "_cli_methods:Marks", "--param", f"marker={marker}", "--json",
                                    *extra)
    assert not marker.exists(), "the method ran before the checks refused"
    return code, last_record(stdout), stderr


def test_missing_output_folder_is_an_error_not_created(sphere_file, tmp_path, capsys):
    out = tmp_path / "new" / "sub" / "o.obj"
    code, record, stderr = _refused(capsys, tmp_path, sphere_file, out)
    assert code == 2 and record["status"] == "exception"
    assert record["error_type"] == "MeshFileError" and "--mkdir" in record["error"]
    assert "does not exist" in record["error"] and not (tmp_path / "new").exists()


def test_mkdir_creates_the_folder(sphere_file, tmp_path, capsys):
    out = tmp_path / "new" / "sub" / "o.obj"
    marker = tmp_path / "ran.marker"
    code, stdout, _ = run_main(capsys, "remesh", sphere_file, out, "--method",
                               "_cli_methods:Marks", "--param", f"marker={marker}", "--mkdir")
    assert code == 0 and out.exists() and str(out) in stdout and marker.exists()


@pytest.mark.parametrize("name, problem", [("o.vtk", "unknown mesh format '.vtk'"),
                                           ("o", "unknown mesh format"),
                                           ("afile.txt/o.obj", "is not a folder"),
                                           ("adir.obj", "is a folder")])
def test_unusable_output_path_is_refused_before_the_run(sphere_file, tmp_path, capsys,
                                                         name, problem):
    (tmp_path / "afile.txt").write_text("x")
    (tmp_path / "adir.obj").mkdir()
    code, record, _ = _refused(capsys, tmp_path, sphere_file, tmp_path / name)
    assert code == 2 and record["status"] == "exception" and problem in record["error"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into any folder")
def test_unwritable_folder_is_refused(sphere_file, tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        code, record, _ = _refused(capsys, tmp_path, sphere_file, folder / "o.obj")
    finally:
        folder.chmod(0o755)
    assert code == 2 and "cannot write into folder" in record["error"]


def test_unreadable_input_names_the_files_own_line(tmp_path, capsys):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 3\n")
    code, record, _ = _refused(capsys, tmp_path, bad, tmp_path / "o.obj")
    assert code == 2 and record["error_type"] == "MeshFileError"
    assert "line 3: face 1 has vertex index 3 out of range 1..2" in record["error"]
    assert not (tmp_path / "o.obj").exists()


# --- progress on a terminal only ---------------------------------------------------------------


def test_progress_line_on_a_terminal_only(sphere_file, tmp_path):
    import pty

    args = [sys.executable, "-m", "remeshbench", "remesh", str(sphere_file),
            str(tmp_path / "o.obj"), "--method", "_isolation_methods:Hang", "--timeout", "2.5"]
    master, slave = pty.openpty()
    try:
        proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=slave, env=_env(),
                                cwd=tempfile.gettempdir())
        os.close(slave)
        seen = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # the child closed the terminal
                break
            if not chunk:
                break
            seen += chunk
        proc.wait(timeout=60)
    finally:
        os.close(master)
    text = seen.decode(errors="replace")
    assert "remeshing sphere.obj with _isolation_methods:Hang" in text and "s elapsed" in text
    assert "timeout" in text
    # not a terminal: no progress line
    r = cli(*args[3:])
    assert r.returncode == 1 and "elapsed" not in r.stderr and "\r" not in r.stderr


def test_methods_lists_ours_as_available():
    r = cli("methods", "--json")
    assert r.returncode == 0
    rows = {row["name"]: row for row in json.loads(r.stdout)}
    assert rows["csf"]["available"] and rows["csf"]["paper_name"] == "csf"
    assert rows["adaptive-dunyach"]["paper_name"] == "adaptive"
