"""The bad-input corpus (tests/bad_inputs.py) through every entry point a user has.

For each case: the reader raises a typed error naming the problem or returns arrays; `remesh`,
`evaluate` (the case as the remeshed mesh and as the original) and `datasets show` exit with a
status and a one-line message, never a traceback, a signal or a hang, and never 0 with NaN
metrics; a `run` over a folder holding the whole corpus records every file (a load failure or a
row); `check-method` on a plug-in returning the case's arrays fails them. The unreadable cases
are real under root too: a FIFO, a directory named like a mesh, a file that vanishes once listed,
a file that shrinks while read (bad_inputs.faults). docs/reliability.md shows the computed table.
"""

import os
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import bad_inputs
from remeshbench.errors import RemeshError
from remeshbench.io import read_mesh, write_mesh

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("corpus")
    cases = bad_inputs.generate(folder)
    yield cases
    bad_inputs.make_readable(folder)


@pytest.fixture(scope="module")
def good_mesh(tmp_path_factory):
    from remeshbench.datasets import procedural

    path = tmp_path_factory.mktemp("good") / "sphere.obj"
    write_mesh(path, *procedural.sphere(500))
    return path


def _ids(cases):
    return [case.name for case, _ in cases]


def test_corpus_covers_the_issue_list():
    names = {case.name for case in bad_inputs.CASES}
    for wanted in ("empty", "truncated-ply", "garbage", "off-wrong-counts", "nan-coords",
                   "inf-coords", "huge-coords", "index-out-of-range", "index-negative-bad",
                   "quads", "polygons", "isolated-vertices", "bowtie", "three-faces-on-edge",
                   "duplicated-faces", "inconsistent-winding", "zero-area-faces",
                   "single-triangle", "disjoint-components", "huge-declared-faces",
                   "sparse-2gb", "directory", "unreadable", "fifo", "vanishing",
                   "truncated-read"):
        assert wanted in names


def test_reader_on_every_case(corpus):
    for case, path in corpus:
        try:
            with bad_inputs.faults(corpus):
                mesh = read_mesh(path)
        except RemeshError as exc:
            assert case.expect in ("error", "either"), f"{case.name}: {exc}"
            message = str(exc).lower()
            if case.words:
                assert any(w in message for w in case.words), f"{case.name}: {exc}"
            assert str(path) in str(exc), f"{case.name}: the error must name the file"
            continue
        assert case.expect in ("loads", "either"), f"{case.name} loaded but should not"
        assert mesh.vertices.shape[1] == 3 and mesh.faces.shape[1] == 3


def test_huge_declared_counts_and_sparse_file_stay_small(corpus):
    """Memory stays bounded: read in a child whose address space is capped at 1.5 GB."""
    paths = [str(p) for c, p in corpus if c.name in ("huge-declared-faces", "huge-declared-ply",
                                                     "sparse-2gb")]
    code = ("import sys, resource\n"
            "resource.setrlimit(resource.RLIMIT_AS, (1536 * 2**20, 1536 * 2**20))\n"
            "from remeshbench.io import read_mesh\n"
            "from remeshbench.errors import MeshFileError\n"
            "for p in sys.argv[1:]:\n"
            "    try:\n"
            "        read_mesh(p)\n"
            "    except MeshFileError as e:\n"
            "        print('ok', e)\n")
    from remeshbench.bench.isolation import child_environment

    res = subprocess.run([sys.executable, "-c", code, *paths], capture_output=True, text=True,
                         timeout=120, env=child_environment())
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.count("ok ") == len(paths), res.stdout


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    """Every entry point on every case (bad_inputs.outcomes): the rows docs/reliability.md shows."""
    return bad_inputs.outcomes(tmp_path_factory.mktemp("table"))


SHELL_ENTRIES = ("remesh", "evaluate-remeshed", "evaluate-original", "datasets-show")


@pytest.mark.slow
def test_no_entry_point_gives_a_traceback(table):
    for row in table:
        for entry in bad_inputs.ENTRY_POINTS:
            code, message = row[entry]
            assert code != "TRACEBACK" and "Traceback" not in message, (row["case"], entry, message)
            assert entry == "reader" or code in ("-", None) or isinstance(code, int), (
                row["case"], entry, code)


@pytest.mark.slow
def test_a_file_that_cannot_be_read_fails_every_entry_point_by_name(table):
    by_name = {case.name: case for case in bad_inputs.CASES}
    for row in table:
        case = by_name.get(row["case"])
        if row["expect"] != "error" or case is None:
            continue
        assert row["reader"][0] == "MeshFileError", row
        assert any(w in row["reader"][1].lower() for w in case.words), row["reader"]
        for entry in SHELL_ENTRIES:
            assert row[entry][0] != 0, f"{entry} on {row['case']} exited 0: {row[entry]}"
        assert row["run"][1].startswith("not loaded: MeshFileError"), row["run"]


@pytest.mark.slow
def test_never_exit_0_with_nan(table):
    """A row of NaN metrics (or some NaN among the measured ones) always comes with a non-zero
    exit; an exit 0 always measured every one of bad_inputs.MEASURED."""
    for row in table:
        for entry in ("evaluate-remeshed", "evaluate-original"):
            code, note = row[entry]
            assert (code == 0) == (note == "measured"), (row["case"], entry, row[entry])
        assert not row["run"][1].startswith("ok (NaN"), (row["case"], row["run"])


@pytest.mark.slow
def test_check_method_fails_every_broken_output(table):
    """A plug-in handing back a case's arrays: the checklist exits 1; arrays that are broken
    (NaN, huge, bad indices, empty) fail its valid-output item, naming the problem."""
    checked = [row for row in table if row["check-method"][0] != "-"]
    assert {"nan-coords", "inf-coords", "huge-coords", "index-out-of-range", "index-zero",
            "empty", "bowtie"} <= {row["case"] for row in checked}
    for row in checked:
        code, verdict = row["check-method"]
        assert code == 1, (row["case"], verdict)
        if row["expect"] == "error" or row["case"] in ("huge-coords", "bowtie",
                                                       "three-faces-on-edge"):
            assert verdict.startswith("fail: "), (row["case"], verdict)


@pytest.mark.slow
def test_run_over_the_corpus_lists_every_file(table):
    """Every case is in the run: a record, or a load failure naming the problem (a FIFO, a
    directory named like a mesh and a file that vanished included: none is silently skipped)."""
    for row in table:
        assert row["run"][0] == 0, row["run"]
        assert row["run"][1] != "NOT IN THE RUN", row["case"]
    notes = {row["case"]: row["run"][1] for row in table}
    assert "is a FIFO" in notes["fifo"] and "is a directory" in notes["directory"]
    assert "vanished" in notes["vanishing"] and "truncated read" in notes["truncated-read"]


@pytest.mark.slow
def test_the_docs_table_is_the_computed_one(table):
    """docs/reliability.md shows what the entry points do now (python scripts/bad-input-table
    --write regenerates it)."""
    page = (HERE.parent / "docs" / "reliability.md").read_text()
    start, end = page.index(bad_inputs.TABLE_START), page.index(bad_inputs.TABLE_END)
    shown = page[start + len(bad_inputs.TABLE_START):end].strip("\n")
    assert shown == bad_inputs.markdown(table).strip("\n"), (
        "docs/reliability.md's bad-input table is out of date: python scripts/bad-input-table --write")
