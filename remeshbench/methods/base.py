"""The one interface every remesher is run through, and its metadata.

A method's *metadata* (:class:`MethodInfo`: name, family, version, install extra, paper name,
status) lives apart from the *adapter* that runs it (a :class:`Method` subclass), so the registry
can list every method, with whether it is installed, without importing any of them.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

__all__ = ["MethodInfo", "Method", "RemeshOutput"]


@dataclasses.dataclass(frozen=True)
class MethodInfo:
    """Static description of a method.

    Attributes
    ----------
    name : str
        Registry key, e.g. ``"csf"``.
    entry : str
        ``"module:Class"`` of the adapter, imported only when the method is used.
    family : str
        Method family (``"ours"``, ``"meshlab"``, ...), one module per family.
    description : str
    paper_name : str or None
        The method's column in the paper's tables (``"csf"``, ``"adaptive"``, ...), if any.
    requires : tuple of str
        Importable modules the adapter needs (checked for availability without importing).
    extra : str or None
        The pip extra that installs it (``pip install remeshbench[extra]``).
    adaptive : bool
        Whether the method adapts its sizing to curvature.
    """

    name: str
    entry: str
    family: str
    description: str
    paper_name: str | None = None
    requires: tuple[str, ...] = ()
    extra: str | None = None
    adaptive: bool = False


@dataclasses.dataclass
class RemeshOutput:
    """What a method returns: the mesh and whatever it reports about the run.

    Attributes
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    info : dict
        Method-specific statistics (JSON-serialisable values only).
    """

    vertices: np.ndarray
    faces: np.ndarray
    info: dict[str, Any] = dataclasses.field(default_factory=dict)


class Method:
    """Adapter base class. Subclasses set ``info`` and implement :meth:`remesh`."""

    info: MethodInfo

    def __init__(self, **params):
        self.params = params

    @classmethod
    def version(cls) -> str:
        """Version string of what actually runs (package version of the wrapped library)."""
        from .. import __version__

        return __version__

    def remesh(self, vertices: np.ndarray, faces: np.ndarray, *,
               target_vertices: int | None = None) -> RemeshOutput:
        """Remesh ``(vertices (n, 3) float64, faces (m, 3) int64)`` towards
        ``target_vertices`` vertices (the method's own default size when None)."""
        raise NotImplementedError
