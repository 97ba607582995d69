"""A report drawn by several processes (reports.jobs): the same files as one process, pieces
really run elsewhere, each with its own renderer, and a piece's error still reaches the caller."""

from __future__ import annotations

import hashlib
import os

import pytest

from _report_runs import pictures_run
from remeshbench.cli.report import csf_field_of
from remeshbench.reports import write_report
from remeshbench.reports.jobs import RENDERER, ReportJobs, default_jobs
from remeshbench.reports.render import vtk_missing


def _renderer_kind(renderer):
    return os.getpid(), type(renderer).__name__, tuple(renderer.size)


def _fails(message):
    raise ValueError(message)


def _digests(folder):
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_one_process_runs_pieces_here_and_raises_their_errors():
    with ReportJobs(1, renderer="mine") as jobs:
        assert jobs.submit(os.getpid).result() == os.getpid()
        assert jobs.submit(lambda r: r, RENDERER).result() == "mine"
        with pytest.raises(ValueError, match="broken piece"):
            jobs.submit(_fails, "broken piece").result()
    assert 1 <= default_jobs() <= 4


@pytest.mark.skipif(bool(vtk_missing()), reason="VTK is not installed")
def test_workers_are_other_processes_each_with_its_own_renderer():
    with ReportJobs(2, size=(64, 48)) as jobs:
        pid, kind, size = jobs.submit(_renderer_kind, RENDERER).result()
        assert pid != os.getpid() and kind == "Renderer" and size == (64, 48)
        with pytest.raises(ValueError, match="broken piece"):
            jobs.submit(_fails, "broken piece").result()


@pytest.mark.skipif(bool(vtk_missing()), reason="VTK is not installed")
def test_two_processes_write_the_same_report_as_one(tmp_path):
    run = pictures_run()
    one = write_report(run, tmp_path / "one", field=csf_field_of, jobs=1)
    two = write_report(run, tmp_path / "two", field=csf_field_of, jobs=2)
    assert [p.name for p in one] == [p.name for p in two]  # same files, same order
    a, b = _digests(tmp_path / "one"), _digests(tmp_path / "two")
    assert len([k for k in a if k.startswith("pictures/")]) == 2 * 4 * 4
    assert {"fig4.png", "fig12.png", "fig12.svg", "fig13.png", "fig17.png",
            "leaderboard.png", "index.html"} <= set(a)
    assert a == b  # byte for byte: pixels, SVGs and the page
