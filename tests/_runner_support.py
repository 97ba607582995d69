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
    """A runner Plan over ``meshes`` ([(id, (V, F))]) in one group "quality" (or group["name"])."""
    from remeshbench.bench.plan import BenchMesh, build_tasks, resolve_methods
    from remeshbench.bench.runner import Plan
    from remeshbench.bench.spec import parse_spec

    name = group.pop("name", "quality")
    spec = parse_spec({"groups": {name: {"suites": ["hand"], "methods": methods, **group}}}, "test")
    resolved = resolve_methods(spec)
    plan = Plan(spec, resolved, {})
    plan.meshes = {(name, "hand"): [BenchMesh(i, "hand", v, f, {"source": "test"})
                                    for i, (v, f) in meshes]}
    plan.tasks = build_tasks(spec, resolved, plan.meshes)
    return plan
