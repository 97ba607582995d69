"""Shared pieces of the runner tests: a slow adapter (loaded in a child as "module:Class") and a
plan built on hand-made meshes, without a dataset suite."""

import time

from remeshbench.methods.base import Method, RemeshOutput


class Slow(Method):
    """Returns its input after ``sleep`` seconds: a task that is surely in flight when killed."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        time.sleep(float(self.params.get("sleep", 1.0)))
        return RemeshOutput(vertices, faces, {"slept": self.params.get("sleep", 1.0)})


def make_plan(meshes, methods, **group):
    """A runner Plan over ``meshes`` ([(id, (V, F))]) in one group "quality" of suite "hand"."""
    from remeshbench.bench.runner import plan_for_meshes

    return plan_for_meshes([(i, v, f) for i, (v, f) in meshes], methods, suite="hand", **group)
