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


class SeesState(Method):
    """Leaves state behind (a module global, an environment variable, numpy's global random
    state) and reports what it found: a task that sees another task's state would say so."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        import sys

        module = sys.modules[__name__]
        found = {"global": getattr(module, "_LEFT_BEHIND", None),
                 "env": os.environ.get("REMESHBENCH_TEST_LEFT_BEHIND"),
                 "seen_env": os.environ.get("REMESHBENCH_TEST_VISIBLE"),
                 "random": float(np.random.random()), "pid": os.getpid(), "ppid": os.getppid()}
        module._LEFT_BEHIND = "set by an earlier task"
        os.environ["REMESHBENCH_TEST_LEFT_BEHIND"] = "set by an earlier task"
        return RemeshOutput(vertices, faces, found)


class BurnCPU(Method):
    """Burns ``cpu`` seconds of CPU time (not wall time) in this process, or with
    ``child=True`` in a child process it waits for, then returns its input."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        seconds = float(self.params.get("cpu", 2.0))
        if self.params.get("child"):
            import subprocess
            import sys

            code = ("import time\nend = time.process_time() + %r\n"
                    "while time.process_time() < end: pass\n" % seconds)
            subprocess.run([sys.executable, "-c", code], check=True)
        else:
            end = time.process_time() + seconds
            while time.process_time() < end:
                pass
        return RemeshOutput(vertices, faces, {"cpu": seconds})


class HogInChildren(Method):
    """Starts ``children`` processes that each hold ``mb`` MB of touched memory: each stays
    under a per-process address-space cap, their sum does not."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        import subprocess
        import sys

        mb, n = int(self.params.get("mb", 400)), int(self.params.get("children", 3))
        code = ("import time\nb = bytearray(%d * 2**20)\nfor i in range(0, len(b), 4096): "
                "b[i] = 1\ntime.sleep(60)\n" % mb)
        procs = [subprocess.Popen([sys.executable, "-c", code]) for _ in range(n)]
        for p in procs:
            p.wait()
        return RemeshOutput(vertices, faces, {})



class HangsWithTempFiles(Method):
    """Makes a temporary folder as the competitors' adapters do (and a binary it runs would,
    through $TMPDIR), names both in params["pathfile"], then hangs: killed by its limit, it
    cannot remove them itself."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        import subprocess
        import sys
        import tempfile

        ours = tempfile.mkdtemp(prefix="remeshbench-test-")
        theirs = subprocess.run([sys.executable, "-c", "import tempfile; "
                                 "print(tempfile.mkdtemp(prefix='binary-'))"],
                                capture_output=True, text=True, check=True).stdout.strip()
        with open(self.params["pathfile"], "w") as fh:
            fh.write(f"{ours}\n{theirs}")
        time.sleep(60)
