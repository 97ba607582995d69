"""Synthetic knob methods for the size-search tests (loaded as "module:Class" in a child).

``Monotone``: a sphere whose vertex count falls as 1 / knob^2 (an edge-length knob) with a
factor the area estimate does not know. ``Stuck``: a count that ignores the knob (3 N always),
so the window cannot be reached. ``CSFBiased``: csf landing at about +8 % of N in one run.
"""

from remeshbench.datasets import procedural
from remeshbench.methods.ours import CSF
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


def bias_estimate(vertices, faces, target, ratio, **params):
    """Bias csf's area estimate (in this process) so that a plain run from it lands within 1 %
    of ``ratio`` x ``target``; returns the ratio reached."""
    from remeshbench.methods import csf

    variant = params.get("variant", "paper")
    for _ in range(8):
        out = csf.remesh(vertices, faces, target_vertices=target,
                         **{**params, "target_strategy": "search", "max_scale_runs": 1,
                            "window": (0.1, 10.0)})
        reached = len(out[0]) / target
        if abs(reached / ratio - 1) < 0.01:
            break
        csf._EQUILIBRIUM_DENSITY[variant] *= reached / ratio  # count ~ 1 / density, roughly
    return reached


class CSFBiased(CSF):
    """csf whose area estimate is biased so that its aimed first run lands near +8 % of N
    (with ``iterations=1`` the in-loop run has no iteration to correct it in): the protocol's
    case of a csf result inside the window but outside the search's ±5 % aim."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        bias_estimate(vertices, faces, target_vertices, 1.08, **self.params)
        return super().remesh(vertices, faces, target_vertices=target_vertices)


class SlowMonotone(Monotone):
    """Monotone, burning 0.8 s of CPU per try: a search that its time limit cuts short."""

    def run_once(self, vertices, faces, value):
        import time

        end = time.process_time() + 0.8
        while time.process_time() < end:
            pass
        return super().run_once(vertices, faces, value)
