"""The bad-input corpus: files that break a mesh reader or a remesher in every way we know of.

Generated, never downloaded: ``python tests/bad_inputs.py DIR`` writes the corpus into DIR, and
the tests call :func:`generate`. Each case names what it is and what a user must get: a typed
error naming the problem (``error``), or a mesh that loads and that a remesher must either handle
or reject with a typed error (``loads``). docs/reliability.md tables what every command does.

Files found by fuzzing are added to ``tests/corpus/`` (small text files) and picked up here too.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import stat
import struct
import sys
from pathlib import Path

import numpy as np

__all__ = ["Case", "generate", "CASES"]

CORPUS_DIR = Path(__file__).resolve().parent / "corpus"


@dataclasses.dataclass(frozen=True)
class Case:
    """One corpus entry.

    Attributes
    ----------
    name : str
        Short id, also the file's stem.
    filename : str
        File name inside the corpus folder (its extension picks the reader).
    expect : str
        ``"error"``: reading must raise a typed error; ``"loads"``: reading gives arrays (the
        problem is in the mesh itself: a remesher must reject it with a typed error or handle it);
        ``"either"``: a typed error or a mesh, never anything else.
    words : tuple of str
        Lower-case words of which at least one must appear in the error message (names the
        problem), for ``error`` cases.
    """

    name: str
    filename: str
    expect: str
    words: tuple = ()


def _tetra():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, f


def _obj(v, f, extra: str = "") -> str:
    lines = [f"v {x!r} {y!r} {z!r}" if isinstance(x, str) else f"v {x} {y} {z}" for x, y, z in v]
    lines += ["f " + " ".join(str(i + 1) for i in face) for face in f]
    return "\n".join(lines) + "\n" + extra


def _grid(n=6):
    xs, ys = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    v = np.c_[xs.ravel(), ys.ravel(), np.zeros(n * n)]
    f = []
    for i in range(n - 1):
        for j in range(n - 1):
            a = i * n + j
            f += [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]
    return v, np.array(f)


def _text_cases() -> dict:
    """name -> (filename, expect, words, content: str | bytes)."""
    v, f = _tetra()
    gv, gf = _grid()
    cases = {}
    cases["empty"] = ("empty.obj", "error", ("empty", "no vertices", "no faces"), "")
    cases["garbage"] = ("garbage.ply", "error", ("ply", "header", "magic", "format"),
                        bytes(range(256)) * 8)
    cases["garbage-obj"] = ("garbage-obj.obj", "error", ("binary", "text", "line", "malformed"),
                            "\x00\x01hello world\nthis is not a mesh\n")
    cases["off-wrong-counts"] = ("off-wrong-counts.off", "error", ("count", "expected", "declares",
                                                                   "truncated", "lines"),
                                 "OFF\n10 20 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    cases["nan-coords"] = ("nan-coords.obj", "error", ("nan", "finite"),
                           _obj([[0, 0, 0], [1, 0, 0], [float("nan"), 1, 0], [0, 0, 1]], f))
    cases["inf-coords"] = ("inf-coords.obj", "error", ("inf", "finite"),
                           _obj([[0, 0, 0], [1, 0, 0], [float("inf"), 1, 0], [0, 0, 1]], f))
    cases["huge-coords"] = ("huge-coords.obj", "either", ("huge", "finite", "large", "overflow"),
                            _obj([[0, 0, 0], [1e300, 0, 0], [0, 1e300, 0], [0, 0, 1e300]], f))
    cases["index-out-of-range"] = ("index-out-of-range.obj", "error", ("range", "index", "refers"),
                                   _obj(v, [[0, 1, 2], [0, 1, 9]]))
    cases["index-negative-bad"] = ("index-negative-bad.obj", "error", ("range", "index", "refers"),
                                   _obj(v, []) + "f -1 -2 -9\n")
    cases["index-zero"] = ("index-zero.obj", "error", ("range", "index", "0", "1-based"),
                           _obj(v, []) + "f 0 1 2\n")
    cube = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
    cases["quads"] = ("quads.obj", "loads", (), _obj(cube, []) + "".join(
        "f " + " ".join(str(i) for i in q) + "\n" for q in
        ([1, 4, 3, 2], [5, 6, 7, 8], [1, 2, 6, 5], [2, 3, 7, 6], [3, 4, 8, 7], [4, 1, 5, 8])))
    cases["polygons"] = ("polygons.off", "loads", (),
                         "OFF\n6 1 0\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 2 0\n-1 1 0\n6 0 1 2 3 4 5\n")
    cases["isolated-vertices"] = ("isolated-vertices.obj", "loads", (),
                                  _obj(np.r_[v, [[5, 5, 5], [6, 6, 6]]], f))
    # bowtie: two triangles sharing only a vertex
    cases["bowtie"] = ("bowtie.obj", "loads", (), _obj(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], [[0, 1, 2], [0, 3, 4]]))
    cases["three-faces-on-edge"] = ("three-faces-on-edge.obj", "loads", (), _obj(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]],
        [[0, 1, 2], [1, 0, 3], [0, 1, 4]]))
    cases["duplicated-faces"] = ("duplicated-faces.obj", "loads", (),
                                 _obj(v, np.r_[f, f[:2]]))
    flipped = f.copy()
    flipped[1] = flipped[1][::-1]
    cases["inconsistent-winding"] = ("inconsistent-winding.obj", "loads", (), _obj(v, flipped))
    cases["zero-area-faces"] = ("zero-area-faces.obj", "loads", (), _obj(
        np.r_[gv, [[0.5, 0.0, 0.0]]], np.r_[gf, [[0, 1, len(gv)]]]))
    cases["single-triangle"] = ("single-triangle.obj", "loads", (), _obj(v[:3], [[0, 1, 2]]))
    cases["disjoint-components"] = ("disjoint-components.obj", "loads", (), _obj(
        np.r_[v, v + 3.0], np.r_[f, f + 4]))
    cases["huge-declared-faces"] = ("huge-declared-faces.off", "error",
                                    ("count", "declares", "truncated", "expected", "lines"),
                                    "OFF\n4 1000000000 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n")
    cases["huge-declared-ply"] = ("huge-declared-ply.ply", "error",
                                  ("count", "truncated", "declares", "expected", "short", "bytes"),
                                  b"ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
                                  b"property float x\nproperty float y\nproperty float z\n"
                                  b"element face 1000000000\nproperty list uchar int vertex_indices\n"
                                  b"end_header\n" + struct.pack("<12f", *np.eye(4, 3).ravel())
                                  + struct.pack("<B3i", 3, 0, 1, 2))
    body = struct.pack("<12f", *np.r_[np.eye(3), [[0, 0, 0]]].ravel()) + struct.pack("<B3i", 3, 0, 1, 2)
    cases["truncated-ply"] = ("truncated-ply.ply", "error", ("truncated", "short", "bytes", "expected"),
                              b"ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
                              b"property float x\nproperty float y\nproperty float z\n"
                              b"element face 4\nproperty list uchar int vertex_indices\n"
                              b"end_header\n" + body[:-7])
    return cases


#: The generated cases (a special file -- sparse, directory, unreadable -- comes from generate()).
CASES: list[Case] = [Case(name, fn, expect, words)
                     for name, (fn, expect, words, _) in _text_cases().items()]
CASES += [
    Case("sparse-2gb", "sparse-2gb.obj", "error", ("limit", "gib")),
    Case("directory", "directory.obj", "error", ("directory", "not a file", "is a dir")),
    Case("unreadable", "unreadable.obj", "error", ("permission", "readable", "cannot read")),
    # unreadable in ways that hold under root too (CI runs as root, which reads a mode-000 file)
    Case("fifo", "fifo.obj", "error", ("fifo", "named pipe")),
    Case("vanishing", "vanishing.obj", "error", ("vanished", "does not exist")),
    Case("truncated-read", "truncated-read.obj", "error", ("truncated read", "shrank")),
]

#: Cases whose file changes while a reader reads it: see :func:`faults`.
RACES = ("vanishing", "truncated-read")


def generate(folder) -> list[tuple[Case, Path]]:
    """Write every case into ``folder``; returns ``(case, path)`` pairs (corpus files included).

    The sparse file takes no disk space (a hole of 2 GB); the unreadable file is mode 000 (root
    can still read it, so that case reads as 'either' when run as root).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for case in CASES:
        path = folder / case.filename
        if case.name == "sparse-2gb":
            with open(path, "wb") as fh:
                fh.truncate(2 * 1024**3)
        elif case.name == "directory":
            path.mkdir(exist_ok=True)
        elif case.name == "unreadable":
            path.write_text(_obj(*_tetra()))
            os.chmod(path, 0)
            if os.access(path, os.R_OK):  # root reads anything: then it is an ordinary mesh
                case = dataclasses.replace(case, expect="either")
        elif case.name == "fifo":
            if not path.exists():
                os.mkfifo(path)
        elif case.name in RACES:
            path.write_text(_obj(*_grid()))
        else:
            _, _, _, content = _text_cases()[case.name]
            path.write_bytes(content if isinstance(content, bytes) else content.encode())
        out.append((case, path))
    if CORPUS_DIR.is_dir():
        for path in sorted(CORPUS_DIR.iterdir()):
            if path.is_file():
                target = folder / path.name
                target.write_bytes(path.read_bytes())
                out.append((Case(f"corpus-{path.stem}", path.name, "either"), target))
    return out


@contextlib.contextmanager
def faults(cases):
    """While inside, the race cases happen for real to whatever reads them in this process: the
    ``vanishing`` file is deleted at the moment a reader opens it (after a listing found it), the
    ``truncated-read`` file is cut to half its size once a reader has opened it and taken its size
    (a file shrinking under the reader). Both files are put back on exit, for the next entry point.
    """
    paths = {case.name: Path(path) for case, path in cases if case.name in RACES}
    if not paths:
        yield
        return
    contents = {name: p.read_bytes() for name, p in paths.items()}
    vanish = os.fspath(paths.get("vanishing", ""))
    shrink = os.fspath(paths.get("truncated-read", ""))
    real_open, real_read, armed = os.open, os.read, {}

    def open_(path, flags, *args, **kwargs):
        where = os.fspath(path)
        if where == vanish and os.path.exists(where):
            os.unlink(where)
        fd = real_open(path, flags, *args, **kwargs)
        if where == shrink:
            armed[fd] = where
        return fd

    def read(fd, n):
        where = armed.pop(fd, None)
        if where is not None:
            os.truncate(where, os.path.getsize(where) // 2)
        return real_read(fd, n)

    os.open, os.read = open_, read
    try:
        yield
    finally:
        os.open, os.read = real_open, real_read
        for name, p in paths.items():
            p.write_bytes(contents[name])


def make_readable(folder) -> None:
    """Undo the mode 000 of the unreadable case, so the folder can be deleted."""
    for path in Path(folder).iterdir():
        if path.is_file() and not os.access(path, os.R_OK):
            os.chmod(path, stat.S_IRUSR | stat.S_IWUSR)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python tests/bad_inputs.py DIR")
    for case, path in generate(sys.argv[1]):
        print(f"{case.name:24s} {case.expect:6s} {path}")


# ----------------------------------------------------------------------------------------------
# the table of docs/reliability.md: every entry point on every case, computed (scripts/
# bad-input-table prints it, tests/test_bad_inputs.py checks it and that the page shows it)

#: Metrics that every measured row has (a mesh with faces); the others can be undefined for a
#: mesh and are NaN by design (docs/metrics.md): genus of a non-manifold mesh, the Spearman
#: correlation or the valence-6 share without interior vertices, vertex_ratio with no target.
MEASURED = ("Hd", "Md", "Md_sym", "RMS_sym", "Q_avg", "Q_min", "min_angle_deg", "max_angle_deg")

#: The docs/reliability.md lines around the table scripts/bad-input-table --write replaces.
TABLE_START = "<!-- bad-input-table: python scripts/bad-input-table --write -->"
TABLE_END = "<!-- /bad-input-table -->"

ENTRY_POINTS = ("reader", "remesh", "evaluate-remeshed", "evaluate-original", "datasets-show",
                "run", "check-method")


def cli(argv):
    """``remeshbench ARGV`` in this process: (exit code, stdout, stderr); an exception escaping
    main() is the exit code ``"TRACEBACK"`` with the exception as stderr."""
    import io

    from remeshbench.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = exc.code
        except Exception as exc:  # noqa: BLE001 -- the table must show it, not die
            return "TRACEBACK", out.getvalue(), f"Traceback: {type(exc).__name__}: {exc}"
    return code, out.getvalue(), err.getvalue()


def lenient_arrays(path):
    """The arrays a careless method could hand back from ``path``: a mesh that loads, or an OBJ's
    ``v`` / ``f`` lines taken as they are (NaN, 0 and out-of-range indices kept); None when the
    file holds no arrays to return (not a regular file, not text, a broken header)."""
    import numpy as np
    from remeshbench.errors import RemeshError
    from remeshbench.io import read_mesh

    try:
        mesh = read_mesh(path)
        return mesh.vertices, mesh.faces
    except RemeshError:
        pass
    path = Path(path)
    if path.suffix != ".obj" or not path.is_file() or path.stat().st_size > 1 << 20:
        return None
    vertices, faces = [], []
    try:
        for line in path.read_text().splitlines():
            parts = line.split()
            if parts and parts[0] == "v":
                vertices.append([float(x) for x in parts[1:4]])
            elif parts and parts[0] == "f":
                faces.append([int(x.split("/")[0]) - 1 for x in parts[1:4]])
            elif parts:
                return None
    except (ValueError, UnicodeDecodeError):
        return None
    return (np.array(vertices, float).reshape(-1, 3), np.array(faces, np.int64).reshape(-1, 3))


def _line(text: str) -> str:
    lines = [x for x in text.strip().splitlines() if x.strip() and "Warning" not in x
             and not x.startswith(" ")]
    return lines[-1] if lines else ""


def _short(message: str, path, work) -> str:
    import re

    message = message.replace(str(path), "FILE").replace(str(work), "TMP").replace("|", "/")
    message = re.sub(r"remeshbench [a-z-]+( [a-z]+)?: ", "", message, count=1)
    message = re.sub(r"\b\d+\.\d+ s\b", "N s", message)
    return message if len(message) <= 80 else message[:77] + "..."


def _evaluation(code, out: str) -> tuple:
    """(exit, NaN note) of an `evaluate --json`: how many of :data:`MEASURED` are NaN."""
    import json

    try:
        row = json.loads(out) if out.strip() else None
    except ValueError:
        row = None
    if row is None:
        return code, "no row"
    nan = [k for k in MEASURED if row.get(k) is None]
    return code, ("NaN row" if len(nan) == len(MEASURED) else
                  f"NaN {', '.join(nan)}" if nan else "measured")


def outcomes(work) -> list[dict]:
    """Every entry point on every case of a corpus generated in ``work``; one dict per case:
    ``case``, ``expect`` and, per entry point, ``(exit code, message or note)`` (the reader's
    "exit" is ``"loads"`` or the error's type). Runs the CLI in this process (each call inside
    :func:`faults`), a `run` of the ``folder`` suite over the whole corpus, and `check-method`
    on the plug-in tests/_bad_output_methods.py returning each case's arrays."""
    import numpy as np
    from remeshbench.datasets import procedural
    from remeshbench.errors import RemeshError
    from remeshbench.io import read_mesh, write_mesh

    work = Path(work)
    good = work / "good.obj"
    write_mesh(good, *procedural.sphere(500))
    folder = work / "corpus"
    from remeshbench.io import SUPPORTED_FORMATS

    # the fuzz corpus also holds the core's .npz cases, which are not reader input
    cases = [(c, p) for c, p in generate(folder)
             if p.suffix.lower().lstrip(".") in SUPPORTED_FORMATS]
    tests = str(Path(__file__).resolve().parent)
    old_path = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join(x for x in (tests, old_path) if x)
    try:
        rows = []
        for case, path in cases:
            row = {"case": case.name, "expect": case.expect}
            with faults(cases):
                try:
                    mesh = read_mesh(path)
                    row["reader"] = ("loads", f"{len(mesh.vertices)} v, {len(mesh.faces)} f")
                except RemeshError as exc:
                    row["reader"] = (type(exc).__name__, _short(str(exc), path, work))
            argv = {"remesh": ["remesh", str(path), str(work / "out.obj"), "--target-vertices", "40"],
                    "evaluate-remeshed": ["evaluate", str(good), str(path), "--samples", "2000", "--json"],
                    "evaluate-original": ["evaluate", str(path), str(good), "--samples", "2000", "--json"],
                    "datasets-show": ["datasets", "show", str(path)]}
            for entry, args in argv.items():
                with faults(cases):
                    code, out, err = cli(args)
                if entry.startswith("evaluate") and code != "TRACEBACK":
                    row[entry] = _evaluation(code, out)
                else:
                    row[entry] = (code, _short(_line(err) or _line(out), path, work))
            arrays = None
            if case.name not in RACES:
                arrays = lenient_arrays(path)
            if arrays is None:
                row["check-method"] = ("-", "no arrays to return")
            else:
                npz = work / f"{case.name}.npz"
                np.savez(npz, vertices=arrays[0], faces=arrays[1])
                code, out, err = cli(["check-method", "_bad_output_methods:ReturnsSaved",
                                      "--params", f'{{"npz": "{npz}"}}', "--mesh", "sphere",
                                      "--json"])
                row["check-method"] = (code, _short(_first_failure(out), path, work)
                                       if code != "TRACEBACK" else err)
            rows.append(row)
        with faults(cases):
            code, out, err = cli(["run", "--suite", "folder", "--root", str(folder), "--methods",
                                  "csf", "--samples", "2000", "--out", str(work / "run"),
                                  "--no-report"])
        _run_statuses(rows, cases, code, err, work)
    finally:
        if old_path is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = old_path
        make_readable(folder)
    return rows


def _first_failure(out: str) -> str:
    """The checklist's verdict on the output itself: its "valid output" item (the plug-in
    returns the same arrays whatever it is asked, so the target window fails for every case)."""
    import json

    try:
        report = json.loads(out)
    except ValueError:
        return "no checklist printed"
    for item in report["items"]:
        if item["name"].startswith("valid output"):
            return f"{item['status']}: {item['detail']}"
    return "no valid-output item"


def _run_statuses(rows, cases, code, err, work) -> None:
    """Each case's fate in the one `run` over the corpus folder: its load failure or its record's
    status (with the run's exit code)."""
    import re

    from remeshbench.results import load_run

    if code == "TRACEBACK" or not (work / "run" / "run.json").exists():
        for row in rows:
            row["run"] = (code, _short(_line(err), "", work))
        return
    run = load_run(work / "run")
    failures = {f.get("id"): f for f in run.meta.get("mesh_failures", [])}
    records = run.records
    for row, (case, path) in zip(rows, cases):
        mesh_id = f"folder/{Path(case.filename).stem}"
        if mesh_id in failures:
            failure = failures[mesh_id]
            reason = f"{failure.get('error', '')}: {failure.get('reason', '')}"
            row["run"] = (code, "not loaded: " + _short(reason, path, work))
            continue
        mine = records[records["mesh"] == mesh_id]
        if mine.empty:
            row["run"] = (code, "NOT IN THE RUN")
            continue
        first = mine.iloc[0]
        detail = str(first.get("error") or "")
        note = first["status"] + (": " + _short(detail, path, work) if detail else "")
        nan = [k for k in ("Hd", "Q_min") if k in mine and mine[k].isna().any()]
        if nan and first["status"] == "ok":
            note += f" (NaN {', '.join(nan)})"
        row["run"] = (code, re.sub(r"\s+", " ", note))


def markdown(rows) -> str:
    """The Markdown table of docs/reliability.md for :func:`outcomes` rows."""
    head = ("| case | reader | `remesh` | `evaluate` as remeshed | `evaluate` as original | "
            "`datasets show` | in a `run` of the folder | `check-method` on it as output |")
    lines = [head, "|" + "---|" * 8]
    for row in rows:
        def cell(entry, with_message=True):
            code, message = row[entry]
            return f"{code}: {message}" if with_message and message else f"{code}"
        lines.append("| " + " | ".join([
            row["case"], cell("reader"), cell("remesh"), cell("evaluate-remeshed"),
            cell("evaluate-original"), cell("datasets-show", False), row["run"][1],
            cell("check-method")]) + " |")
    return "\n".join(lines) + "\n"
