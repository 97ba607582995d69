"""Every way a method can fail becomes a recorded status, never a dead run."""

import os

import numpy as np
import pytest

from remeshbench.bench.isolation import run_isolated
from remeshbench.datasets import procedural



pytestmark = pytest.mark.usefixtures("child_sees_test_methods")


@pytest.fixture(scope="module")
def mesh():
    return procedural.sphere(200)


def test_ok_run_returns_the_mesh_and_timing(mesh):
    r = run_isolated("_isolation_methods:Identity", *mesh, params={"echo": 5})
    assert r.status == "ok" and r.info == {"echo": 5}
    assert np.array_equal(r.vertices, mesh[0]) and np.array_equal(r.faces, mesh[1])
    assert 0 <= r.seconds < r.wall_seconds and r.peak_rss_mb > 0


def test_segfault_is_a_crash_with_its_signal(mesh):
    r = run_isolated("_isolation_methods:Segfault", *mesh)
    assert r.status == "crash" and "SIGSEGV" in r.error and r.vertices is None


def test_hang_is_a_timeout(mesh):
    r = run_isolated("_isolation_methods:Hang", *mesh, timeout=1)  # no CPU: the wall backstop
    assert r.status == "timeout" and r.wall_seconds < 30


def test_a_killed_methods_temporary_files_go_with_its_task(mesh, tmp_path):
    pathfile = tmp_path / "paths"
    r = run_isolated("_isolation_methods:HangsWithTempFiles", *mesh, timeout=1,
                     params={"pathfile": str(pathfile)})
    assert r.status == "timeout"
    paths = pathfile.read_text().split()
    assert len(paths) == 2 and all("remeshbench-job-" in p for p in paths), paths
    assert not any(os.path.exists(p) for p in paths), "a killed task left files behind"


def test_exception_is_recorded_with_its_message(mesh):
    r = run_isolated("_isolation_methods:Raises", *mesh)
    assert r.status == "exception" and "boom at face 7" in r.error


def test_memory_limit_gives_oom(mesh):
    r = run_isolated("_isolation_methods:Hog", *mesh, memory_mb=3000)
    assert r.status == "oom"


def test_unknown_and_unavailable_methods_are_recorded(mesh):
    r = run_isolated("no-such-method", *mesh)
    assert r.status == "exception" and "unknown method" in r.error


def test_missed_target_keeps_the_closest_mesh(mesh):
    r = run_isolated("_isolation_methods:MissesTarget", *mesh, target_vertices=10)
    assert r.status == "target_not_reached" and "not reached" in r.error
    assert np.array_equal(r.faces, mesh[1]) and r.info == {"scale": 2.0}
