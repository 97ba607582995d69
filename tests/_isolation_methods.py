"""Misbehaving adapters for the isolation tests (loaded as "module:Class" in a child process)."""

import os
import signal
import time

import numpy as np

from remeshbench.methods.base import Method, RemeshOutput


class Identity(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        return RemeshOutput(vertices, faces, {"echo": self.params.get("echo")})


class Segfault(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        os.kill(os.getpid(), signal.SIGSEGV)


class Hang(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        time.sleep(60)


class Raises(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        raise RuntimeError("boom at face 7")


class Hog(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        blocks = [np.ones(2**27) for _ in range(64)]  # 64 GiB: far over any test limit
        return RemeshOutput(vertices, faces, {"n": len(blocks)})


class Duplicates(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        return RemeshOutput(vertices, np.vstack([faces, faces[:5]]), {})


class MissesTarget(Method):
    def remesh(self, vertices, faces, *, target_vertices=None):
        from remeshbench.errors import SolverError

        err = SolverError("target of 10 vertices not reached")
        err.result = (vertices, faces, {"scale": 2.0})
        raise err


class Chatty(Method):
    """Writes 64 MB to stdout and to stderr (a verbose C++ competitor), then succeeds."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        import sys

        line = "x" * 1023 + "\n"
        for _ in range(64 * 1024):
            sys.stdout.write(line)
            sys.stderr.write(line)
        sys.stdout.flush()
        return RemeshOutput(vertices, faces, {})


class LeavesChild(Method):
    """Starts a grandchild that would outlive the run (writes its pid to params['pidfile'])."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        import subprocess
        import sys

        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
        with open(self.params["pidfile"], "w") as fh:
            fh.write(str(child.pid))
        return RemeshOutput(vertices, faces, {})


class HangsWithChild(Method):
    """Starts a grandchild, then hangs: a timeout must kill both."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        import subprocess
        import sys

        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
        with open(self.params["pidfile"], "w") as fh:
            fh.write(str(child.pid))
        time.sleep(600)
