"""Third-party methods through the entry-point group ``remeshbench.methods``.

A throw-away distribution (a package plus a ``*.dist-info`` with ``entry_points.txt``) is put on
``sys.path`` and ``PYTHONPATH`` -- installed without pip. Its methods are plain classes that never
import remeshbench; some misbehave on purpose. Each must give its status through
``run_isolated`` and through the runner, and the run must go on.
"""

import os
import textwrap

import numpy as np
import pytest

from remeshbench.bench.isolation import run_isolated
from remeshbench.bench import runner
from remeshbench.results import load_run
from remeshbench.datasets import procedural
from remeshbench.methods import get_info, is_available, list_methods

PLUGIN = textwrap.dedent('''
    """A remeshbench plug-in made of plain classes (no remeshbench import)."""
    import os
    import signal
    import time

    import numpy as np


    class Identity:
        version = "1.2.3"

        def __init__(self, **params):
            self.params = params

        def remesh(self, vertices, faces, target_vertices=None):
            return vertices, faces, {"target": target_vertices, **self.params}


    class AsObject:
        """Returns an object with attributes and has no version: the distribution's is used."""

        class Out:
            def __init__(self, v, f):
                self.vertices, self.faces = v, f

        def remesh(self, vertices, faces, target_vertices=None):
            return self.Out(vertices, faces)


    class Segfault:
        def remesh(self, vertices, faces, target_vertices=None):
            os.kill(os.getpid(), signal.SIGSEGV)


    class Hang:
        def remesh(self, vertices, faces, target_vertices=None):
            time.sleep(120)


    class NaNVertices:
        def remesh(self, vertices, faces, target_vertices=None):
            v = np.array(vertices, dtype=float)
            v[3] = np.nan
            return v, faces, {}


    class BadIndex:
        def remesh(self, vertices, faces, target_vertices=None):
            f = np.array(faces)
            f[0, 0] = len(vertices) + 5
            return vertices, f, {}


    class Raises:
        def remesh(self, vertices, faces, target_vertices=None):
            raise ValueError("plug-in failed at face 3")


    class Garbage:
        def remesh(self, vertices, faces, target_vertices=None):
            return "not a mesh"


    class NotHere:
        @classmethod
        def available(cls):
            return False, "needs the vendor's licence server"

        def remesh(self, vertices, faces, target_vertices=None):
            raise AssertionError("never called")
''')

#: entry-point name -> (class, expected status)
METHODS = {
    "tp-identity": ("Identity", "ok"),
    "tp-object": ("AsObject", "ok"),
    "tp-segfault": ("Segfault", "crash"),
    "tp-hang": ("Hang", "timeout"),
    "tp-nan": ("NaNVertices", "invalid_output"),
    "tp-badindex": ("BadIndex", "invalid_output"),
    "tp-raises": ("Raises", "exception"),
    "tp-garbage": ("Garbage", "invalid_output"),
    "tp-nothere": ("NotHere", "unavailable"),
}

MESSAGES = {"crash": "SIGSEGV", "timeout": "killed", "tp-nan": "NaN",
            "tp-badindex": "out of range", "exception": "face 3", "tp-garbage": "str",
            "unavailable": "licence server"}


@pytest.fixture(scope="module")
def plugin_dir(tmp_path_factory):
    root = tmp_path_factory.mktemp("site")
    (root / "rb_testplugin").mkdir()
    (root / "rb_testplugin" / "__init__.py").write_text(PLUGIN)
    info = root / "rb_testplugin-0.7.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: rb-testplugin\nVersion: 0.7\n")
    (info / "entry_points.txt").write_text(
        "[remeshbench.methods]\n"
        + "".join(f"{name} = rb_testplugin:{cls}\n" for name, (cls, _) in METHODS.items()))
    return str(root)


@pytest.fixture(autouse=True)
def _installed(plugin_dir, monkeypatch):
    monkeypatch.syspath_prepend(plugin_dir)
    monkeypatch.setenv("PYTHONPATH", plugin_dir + os.pathsep + os.environ.get("PYTHONPATH", ""))


@pytest.fixture(scope="module")
def mesh():
    return procedural.sphere(200)


def test_entry_points_are_listed_with_their_distribution():
    methods = list_methods()
    assert set(METHODS) <= set(methods)
    info = get_info("tp-identity")
    assert info.family == "third-party" and info.distribution == "rb-testplugin"
    assert is_available("tp-identity") == (True, "")
    ok, why = is_available("tp-nothere")
    assert not ok and "licence server" in why


@pytest.mark.parametrize("name", sorted(METHODS))
def test_each_plugin_gives_its_status_through_run_isolated(name, mesh):
    expected = METHODS[name][1]
    r = run_isolated(name, *mesh, target_vertices=100, timeout=4)
    assert r.status == expected, r.error
    if expected == "ok":
        assert np.array_equal(r.vertices, mesh[0]) and r.faces.dtype == np.int64
        assert r.method_version == ("1.2.3" if name == "tp-identity" else "0.7")
        assert r.seconds >= 0 and r.search_seconds >= r.seconds
    else:
        assert r.vertices is None  # no mesh kept from a failed or garbage run
        needle = MESSAGES.get(name, MESSAGES.get(expected))
        assert needle in r.error, r.error


def test_the_runner_records_every_plugin_and_goes_on(tmp_path, mesh):
    names = sorted(METHODS)
    plan = runner.plan_for_meshes([("sphere-200", *mesh)], names, targets=[100], timeout=4,
                                  samples=2000, window=[])
    out = runner.execute(plan, tmp_path / "run", tty=False)
    rows = {r["method"]: r for r in load_run(out).records.to_dict("records")}
    assert set(rows) == set(names)
    for name in names:
        assert rows[name]["status"] == METHODS[name][1], (name, rows[name]["error"])
    assert rows["tp-identity"]["vertices"] == len(mesh[0])
