"""remeshbench: a benchmark and evaluation harness for surface remeshing.

Subpackages (imported lazily, so that a missing optional dependency never breaks ``import
remeshbench``):

- :mod:`remeshbench.methods` -- our CSF remesher and adapters for competitors;
- :mod:`remeshbench.metrics` -- distances, triangle quality, curvature sensitivity, validity, cost;
- :mod:`remeshbench.datasets` -- built-in and procedural meshes, loaders for user collections;
- :mod:`remeshbench.bench` -- runner, isolation, result store, comparisons;
- :mod:`remeshbench.reports` -- the paper's tables and figures.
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
