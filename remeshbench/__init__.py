"""remeshbench: a benchmark and evaluation harness for surface remeshing.

Subpackages (imported lazily, so that a missing optional dependency never breaks ``import
remeshbench``):

- :mod:`remeshbench.methods` -- one interface to every remesher: our CSF engine (variants
  ``paper`` and ``authors-code``; uniform, Dunyach and no-smoothing sizings) and adapters for
  third-party remeshers, each listed by ``remeshbench methods`` with whether it is installed here
  (one that is not runs as ``unavailable``, never with invented numbers);
- :mod:`remeshbench.metrics` -- distances, triangle quality, curvature sensitivity, validity, cost;
- :mod:`remeshbench.datasets` -- built-in and procedural meshes, loaders for user collections;
- :mod:`remeshbench.bench` -- runner, process isolation, result store;
- :mod:`remeshbench.reports` -- tables and figures from a run directory (the paper's Tables 1-5
  and Figures 12, 13, 15, 16: see :func:`remeshbench.reports.write_report`).
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version as _version

from .errors import (  # noqa: F401
    ChecksumError,
    InvalidInputError,
    MeshFileError,
    MethodUnavailableError,
    RemeshError,
    SolverError,
    TopologyError,
)

try:
    __version__ = _version("remeshbench")
except PackageNotFoundError:  # running from a work tree without installing
    __version__ = "0.0.0+dev"
