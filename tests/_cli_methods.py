"""Adapters that return what no mesh file can hold, for `remeshbench remesh`'s output judgement
(loaded as "module:Class" in the method's child process; tests/ must be on PYTHONPATH)."""

import numpy as np

from remeshbench.methods.base import Method, RemeshOutput


class BadIndices(Method):
    """Face indices past the last vertex."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        return RemeshOutput(vertices, faces + len(vertices), {})


class NaNVertices(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        v = np.array(vertices, dtype=float)
        v[3] = np.nan
        return RemeshOutput(v, faces, {})


class EchoParams(Method):
    """Returns its input and reports the parameters it was given."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        return RemeshOutput(vertices, faces, {"params": self.params, "target": target_vertices})


class Marks(Method):
    """Leaves a file at params["marker"] when it runs: a test can tell whether it ran at all."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        from pathlib import Path

        Path(self.params["marker"]).write_text("ran")
        return RemeshOutput(vertices, faces, {})


class SleepsWithPid(Method):
    """Writes its process id to params["pidfile"], then sleeps: a test can look for it later."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        import os
        import time
        from pathlib import Path

        Path(self.params["pidfile"]).write_text(str(os.getpid()))
        time.sleep(120)
