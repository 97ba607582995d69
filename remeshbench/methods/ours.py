"""Adapters for the remeshers of our own C++ engine (remeshbench.methods.csf)."""

from __future__ import annotations

from .._json import jsonable
from .base import Method, RemeshOutput
from .csf import remesh
from .registry import get_info


class _OurEngine(Method):
    """Runs :func:`remeshbench.methods.csf.remesh` with a fixed variant and sizing."""

    variant = "paper"
    sizing = None
    smoothing = True

    def remesh(self, vertices, faces, *, target_vertices=None) -> RemeshOutput:
        params = {"variant": self.variant, "sizing": self.sizing, **self.params}
        if not self.smoothing:  # only passed when off, so other sizings never see the flag
            params.setdefault("smoothing", False)
        v, f, info = remesh(vertices, faces, target_vertices=target_vertices, **params)
        return RemeshOutput(v, f, jsonable(info))


class CSF(_OurEngine):
    info = get_info("csf")


class CSFAuthorsCode(_OurEngine):
    info = get_info("csf-authors-code")
    variant = "authors-code"


class IsotropicOurs(_OurEngine):
    info = get_info("isotropic-ours")
    sizing = "uniform"


class AdaptiveDunyach(_OurEngine):
    info = get_info("adaptive-dunyach")
    sizing = "dunyach"


class CSFNoSmooth(_OurEngine):
    """The paper variant's classes taken on the raw Eq. 1 field: the smoothing ablation."""

    info = get_info("csf-nosmooth")
    smoothing = False
