"""Synthetic knob methods for the size-search tests (loaded as "module:Class" in a child).

``Monotone``: a sphere whose vertex count falls as 1 / knob^2 (an edge-length knob) with a
factor the area estimate does not know. ``Stuck``: a count that ignores the knob (3 N always),
so the window cannot be reached.
"""

from remeshbench.datasets import procedural
from remeshbench.methods.size_search import KnobMethod


class Monotone(KnobMethod):
    knob = "length"
    slope = -2.0
    defaults = {"length": None}

    def start(self, vertices, faces, target):
        return 1.0

    def run_once(self, vertices, faces, value):
        n = max(20, int(round(1700.0 / value**2.2)))
        v, f = procedural.sphere(n)
        return v, f, {"length": value}


class Stuck(Monotone):
    def run_once(self, vertices, faces, value):
        v, f = procedural.sphere(3 * 300)
        return v, f, {"length": value}


class SlowMonotone(Monotone):
    """Monotone, burning 0.8 s of CPU per try: a search that its time limit cuts short."""

    def run_once(self, vertices, faces, value):
        import time

        end = time.process_time() + 0.8
        while time.process_time() < end:
            pass
        return super().run_once(vertices, faces, value)
