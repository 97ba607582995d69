"""Instant Meshes (Jakob et al. 2015) through PyPI ``pynanoinstantmeshes`` (``instant-meshes``).

Triangle output (``rosy=6, posy=3``). Its ``vertex_count`` is a budget it meets only roughly,
so it is the knob, searched from N itself (slope +1 on log-log). The library prints every stage
from C++; that output goes to a temporary log.
"""

from __future__ import annotations

import numpy as np

from ._tools import mesh_arrays, quiet
from .registry import get_info
from .size_search import KnobMethod


class InstantMeshes(KnobMethod):
    """pynanoinstantmeshes ``remesh(V, F, vertex_count, rosy=6, posy=3, ...)``.

    Parameters
    ----------
    vertex_count : int, optional
        The vertex budget; given, it runs once (no size search).
    crease_angle : float
        Crease angle in degrees (default 0: none).
    smooth_iter : int
        Smoothing iterations (default 0, the library's default).
    deterministic : bool
        Deterministic (single-threaded) solver (default True, for repeatable results).
    max_tries : int
        Cap of the size search (default 6).
    """

    info = get_info("instant-meshes")
    knob = "vertex_count"
    slope = 1.0
    integer_knob = True
    defaults = {"vertex_count": None, "crease_angle": 0.0, "smooth_iter": 0,
                "deterministic": True}

    def start(self, vertices, faces, target):
        return float(target)

    def run_once(self, vertices, faces, value):
        import pynanoinstantmeshes  # optional third-party (competitors extra)

        with quiet():
            v, f = pynanoinstantmeshes.remesh(
                vertices.astype(np.float32), faces.astype(np.uint32), int(value), rosy=6,
                posy=3, creaseAngle=float(self.param("crease_angle")),
                smooth_iter=int(self.param("smooth_iter")),
                deterministic=bool(self.param("deterministic")))
        v, f = mesh_arrays(v, f)
        return v, f, {"vertex_count": int(value)}
