"""The one interface every remesher is run through, and its metadata.

A method's *metadata* (:class:`MethodInfo`: name, family, version, install extra, status) lives apart from the *adapter* that runs it (a :class:`Method` subclass), so the registry
can list every method, with whether it is installed, without importing any of them.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from .. import __version__
from ..errors import InvalidInputError
from ._tools import distribution_version

__all__ = ["MethodInfo", "Method", "RemeshOutput", "Competitor"]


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
    requires : tuple of str
        Importable modules the adapter needs (checked for availability without importing).
    extra : str or None
        The pip extra that installs it (``pip install remeshbench[extra]``).
    adaptive : bool
        Whether the method adapts its sizing to curvature.
    knob : str or None
        The parameter searched to reach the asked size (e.g. ``"targetlen"``), see
        :mod:`remeshbench.methods.size_search`; None when the method takes the vertex count
        directly (exact-count methods and ours, which search internally).
    distribution : str or None
        The installed distribution whose version is reported as ``method_version``
        (None: remeshbench itself).
    install : str or None
        The exact command that installs what the method needs (shown when it is unavailable).
    unavailable : str or None
        A static reason why the method can never run here (it is listed so that its paper values
        still show, e.g. ``delaunay-gpu``).
    reference : str or None
        What the method is in the literature (paper reference, e.g. ``"[28]"`` of the CSF paper).
    """

    name: str
    entry: str
    family: str
    description: str
    requires: tuple[str, ...] = ()
    extra: str | None = None
    adaptive: bool = False
    knob: str | None = None
    distribution: str | None = None
    install: str | None = None
    unavailable: str | None = None
    reference: str | None = None

    def install_command(self) -> str:
        """The exact command that installs the method's requirements ("" if built in)."""
        if self.install:
            return self.install
        return f'pip install "remeshbench[{self.extra}]"' if self.extra else ""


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
        """Version string of what actually runs: the version of ``info.distribution`` (the
        wrapped library), or remeshbench's own for our methods."""
        info = getattr(cls, "info", None)
        distribution = getattr(info, "distribution", None)
        if distribution:
            return distribution_version(distribution)
        return __version__

    @classmethod
    def available(cls) -> tuple[bool, str]:
        """Cheap check that the method can run here beyond its importable modules (e.g. that a
        bundled binary is present); ``(True, "")`` or ``(False, why)``."""
        return True, ""

    def remesh(self, vertices: np.ndarray, faces: np.ndarray, *,
               target_vertices: int | None = None) -> RemeshOutput:
        """Remesh ``(vertices (n, 3) float64, faces (m, 3) int64)`` towards
        ``target_vertices`` vertices (the method's own default size when None)."""
        raise NotImplementedError


class Competitor(Method):
    """Base of the third-party adapters: parameters checked against :attr:`defaults`.

    ``defaults`` maps every parameter the adapter accepts to its default; an unknown name is an
    :class:`~remeshbench.errors.InvalidInputError` (a typo must not silently run the default).
    """

    defaults: dict[str, Any] = {}

    def __init__(self, **params):
        unknown = sorted(set(params) - set(self.defaults) - {"max_tries"})
        if unknown:
            raise InvalidInputError(
                f"{type(self).__name__}: unknown parameter(s) {', '.join(unknown)}; accepted: "
                f"{', '.join(sorted(self.defaults)) or 'none'}")
        super().__init__(**params)

    def param(self, name: str):
        """The parameter's value, or its default."""
        value = self.params.get(name)
        return self.defaults[name] if value is None else value
