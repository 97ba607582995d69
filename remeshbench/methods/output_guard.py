"""The output-size guard of our engine: the vertex count a run will settle on, estimated from the
sizing before the run, a typed refusal past a cap, and the same cap held by the engine during
the run.

- **Before the run**: an isotropic mesh of target lengths ``L`` settles on
  ``c * sum(area_v / L_v^2) / scale^2`` vertices (``c``: the engine's equilibrium density,
  methods/csf.py ``_EQUILIBRIUM_DENSITY``), for every sizing (csf, uniform, dunyach, a user's
  array). Past the cap ``max_vertices`` the run is refused with :class:`OutputSizeError`, which
  states the estimate and the cap; a ``target_vertices`` past the cap likewise.
- **During the run**: the estimate is of where the loop settles, not of the way there. On inputs
  of long slivers the first split stage overshoots by far: the fuzz campaign's 62-vertex open CAD
  box at Dunyach sizing and scale 0.2 is estimated at ~46,000 vertices (authors-code), but its
  first split stage made 1.15 million and the run took minutes (docs/reliability.md, "Output size"). So the engine holds
  the same cap (``Remesher(max_vertices=...)``, checked at every split) and stops the run the
  moment it is passed; that error too states the estimate and the cap.

The default cap grows with the input: max(:data:`DEFAULT_FLOOR`, :data:`DEFAULT_GROWTH` x the
input's vertices), so that no benchmark task (targets at most the input's size) is refused while
a few-hundred-vertex input asked for a thousand times its density is.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError, OutputSizeError
from ..mesh.geometry import vertex_areas

__all__ = ["OutputGuard", "DEFAULT_FLOOR", "DEFAULT_GROWTH", "default_cap", "checked_cap"]

#: The smallest default cap (vertices).
DEFAULT_FLOOR = 200_000
#: The default cap per input vertex.
DEFAULT_GROWTH = 50


def default_cap(input_vertices: int) -> int:
    """The default ``max_vertices`` for an input of that many (cleaned) vertices."""
    return max(DEFAULT_FLOOR, DEFAULT_GROWTH * int(input_vertices))


def checked_cap(cap, input_vertices: int) -> int:
    """The cap a guard of ``max_vertices=cap`` holds (:func:`default_cap` when None), known
    before the sizing is (csf builds the engine with it while the sizing is computed).

    Raises
    ------
    InvalidInputError
        ``cap`` is not a positive integer.
    """
    if cap is not None and (isinstance(cap, bool) or not isinstance(cap, int) or cap < 1):
        raise InvalidInputError(f"max_vertices must be a positive integer, got {cap!r}")
    return int(cap) if cap is not None else default_cap(input_vertices)


def _vertex_areas(vertices, faces):
    """:func:`~remeshbench.mesh.geometry.vertex_areas`, from the core when the arrays are the
    engine's (float64 / int32, C-contiguous): the same bits (tests/test_sizing.py) in a fraction
    of the time and without numpy's temporaries (~300 MB at 1M vertices)."""
    v, f = np.asarray(vertices), np.asarray(faces)
    if (v.dtype == np.float64 and f.dtype == np.int32 and v.flags.c_contiguous
            and f.flags.c_contiguous and v.ndim == 2 and f.ndim == 2):
        try:
            from .. import _core  # optional: the compiled core may not be built
        except ImportError:
            pass
        else:
            return _core.vertex_areas(v, f)
    return vertex_areas(v, f)


class OutputGuard:
    """The cap of one call of the engine, and the estimate it is checked against.

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int
        The mesh the remesher runs on (after cleaning and sub-remeshing).
    lengths : (n,) float64
        Target length per vertex at scale 1.
    density : float
        Vertices per unit of area / L^2 at equilibrium (the variant's constant).
    cap : int or None
        ``max_vertices``; None: :func:`default_cap` of ``input_vertices``.
    input_vertices : int
        The cleaned input's vertex count (what the default cap grows with).

    Raises
    ------
    InvalidInputError
        ``cap`` is not a positive integer.
    """

    def __init__(self, vertices, faces, lengths, density: float, cap, input_vertices: int):
        self.cap = checked_cap(cap, input_vertices)
        #: sum(area_v / L_v^2) at scale 1, kept for the caller's first scale (csf's
        #: _initial_scale), so the vertex areas are computed once per call
        self.area_density = float((_vertex_areas(vertices, faces) / lengths**2).sum())
        self.per_unit_scale = float(density) * self.area_density
        self.input_vertices = int(input_vertices)
        self.default = cap is None

    def settled(self, scale: float) -> int:
        """The estimated vertex count of a run at ``scale``, once it settles."""
        return int(round(self.per_unit_scale / float(scale) ** 2))

    def check(self, scale: float) -> dict:
        """``{"settled", "scale", "cap"}`` of a run at ``scale`` (for ``info``).

        Raises
        ------
        OutputSizeError
            The estimate exceeds the cap; the message states both.
        """
        est = self.settled(scale)
        if est > self.cap:
            raise OutputSizeError(
                f"estimated output of {est:,} vertices at scale {scale:.4g} exceeds the cap of "
                f"{self.cap:,} (max_vertices{self._cap_origin()}); pass a larger scale or a "
                "smaller target, or raise max_vertices", estimate=est, cap=self.cap)
        return {"settled": est, "scale": float(scale), "cap": self.cap}

    def check_target(self, target: int) -> None:
        """Raises OutputSizeError when the asked vertex count itself exceeds the cap."""
        if target > self.cap:
            raise OutputSizeError(
                f"target of {target:,} vertices exceeds the cap of {self.cap:,} "
                f"(max_vertices{self._cap_origin()}); raise max_vertices", estimate=int(target),
                cap=self.cap)

    def stopped(self, err: OutputSizeError, scale: float) -> OutputSizeError:
        """The engine's own refusal (it passed the cap during the run), with the estimate."""
        est = self.settled(scale)
        return OutputSizeError(
            f"{err} (max_vertices{self._cap_origin()}): the sizing at scale {scale:.4g} was "
            f"estimated to settle on {est:,} vertices, but the first split stage overshoots on "
            "this input; pass a larger scale or a smaller target, or raise max_vertices",
            estimate=est, cap=self.cap)

    def _cap_origin(self) -> str:
        if not self.default:
            return ""
        return (f"; default max({DEFAULT_FLOOR:,}, {DEFAULT_GROWTH} x the "
                f"{self.input_vertices:,} input vertices)")
