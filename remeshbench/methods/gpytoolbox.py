"""Botsch-Kobbelt isotropic remeshing, gpytoolbox's ``remesh_botsch`` (``botsch``).

Knob: ``h``, the (scalar) target edge length, searched from the area estimate.
"""

from __future__ import annotations

import numpy as np

from ._tools import edge_length_for, mesh_arrays
from .registry import get_info
from .size_search import KnobMethod


class Botsch(KnobMethod):
    """gpytoolbox ``remesh_botsch(V, F, iterations, h, project)``.

    Parameters
    ----------
    h : float, optional
        Target edge length; given, it runs once (no size search).
    iterations : int
        Split/collapse/flip/smooth rounds (default 10, gpytoolbox's default).
    project : bool
        Project the vertices back onto the input (default True, gpytoolbox's default).
    max_tries : int
        Cap of the size search (default 6).
    """

    info = get_info("botsch")
    knob = "h"
    slope = -2.0
    defaults = {"h": None, "iterations": 10, "project": True}

    def start(self, vertices, faces, target):
        return edge_length_for(vertices, faces, target)

    def run_once(self, vertices, faces, value):
        from gpytoolbox import remesh_botsch  # optional third-party (competitors extra)

        v, f = remesh_botsch(vertices, faces.astype(np.int32), int(self.param("iterations")),
                             float(value), bool(self.param("project")))
        v, f = mesh_arrays(v, f)
        return v, f, {"h": float(value), "iterations": int(self.param("iterations"))}
