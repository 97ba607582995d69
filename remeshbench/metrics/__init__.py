"""Metrics of a remeshed mesh against its original (paper Sec. 5.1-5.3, made exact).

One module per family:

- :mod:`.distance` -- Hausdorff and mean distances, vertex-only (Eqs. 7-8) and sampled;
- :mod:`.quality` -- triangle quality Q (Eq. 9), angles, valence;
- :mod:`.curvature` -- curvature sensitivity (Figure 12) on the original's Eq. 1 field;
- :mod:`.validity` -- manifoldness, duplicates, boundaries, components, flips, counts;
- :mod:`.cost` -- wall time and peak memory of a call.

:func:`evaluate` computes everything as one flat row; :data:`METRICS` (the results layer's
catalogue of metric columns) says, for each key, which direction is better and its unit.
:func:`mesh_problems` and :func:`validity_problems` are the judgement behind ``invalid_output``.
Definitions and choices: docs/metrics.md.
"""

from __future__ import annotations

from ..results.metric_catalogue import METRICS, MetricInfo
from ._mesh import problems as mesh_problems
from .cost import Cost, measure
from .evaluation import Reference, evaluate
from .validity import validity, validity_problems

__all__ = ["evaluate", "Reference", "METRICS", "MetricInfo", "measure", "Cost", "mesh_problems",
           "validity", "validity_problems"]
