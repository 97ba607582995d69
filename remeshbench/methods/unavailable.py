"""Methods of the paper that cannot run here; listed so that their paper values still show.

``delaunay-gpu`` (the paper's [28]): no implementation is published that runs here (it needs a
GPU and its code is not released), so the registry marks it unavailable with that reason and its
adapter always raises :class:`~remeshbench.errors.MethodUnavailableError`.
"""

from __future__ import annotations

from ..errors import MethodUnavailableError
from .base import Method
from .registry import get_info


class DelaunayGPU(Method):
    """Placeholder of the paper's Delaunay-GPU [28]: always unavailable."""

    info = get_info("delaunay-gpu")

    @classmethod
    def available(cls):
        return False, cls.info.unavailable

    def remesh(self, vertices, faces, *, target_vertices=None):
        raise MethodUnavailableError(f"delaunay-gpu is unavailable: {self.info.unavailable}")
