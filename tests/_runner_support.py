"""Shared pieces of the runner tests: a slow adapter (loaded in a child as "module:Class") and a
plan built on hand-made meshes, without a dataset suite."""

import os
import time
from pathlib import Path

from remeshbench.methods.base import Method, RemeshOutput


class Slow(Method):
    """Returns its input after ``sleep`` seconds: a task that is surely in flight when killed.
    $REMESHBENCH_TEST_HOLD (seconds), when set, overrides it: a test that interrupts a run sets it
    long, so that on a loaded machine the tasks cannot all finish before its signal lands."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        hold = os.environ.get("REMESHBENCH_TEST_HOLD")
        time.sleep(float(hold) if hold else float(self.params.get("sleep", 1.0)))
        return RemeshOutput(vertices, faces, {"slept": self.params.get("sleep", 1.0)})


class SlowLeavesPid(Slow):
    """Slow, and first writes its process id as a file into $REMESHBENCH_TEST_PIDS (when set): a
    test can then check that no method's process outlived an interrupted run."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        folder = os.environ.get("REMESHBENCH_TEST_PIDS")
        if folder:
            (Path(folder) / str(os.getpid())).touch()
        return super().remesh(vertices, faces, target_vertices=target_vertices)


def make_plan(meshes, methods, **group):
    """A runner Plan over ``meshes`` ([(id, (V, F))]) in one group "quality" of suite "hand"."""
    from remeshbench.bench.runner import plan_for_meshes

    return plan_for_meshes([(i, v, f) for i, (v, f) in meshes], methods, suite="hand", **group)
