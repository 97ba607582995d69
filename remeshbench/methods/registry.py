"""The method registry: metadata of every known method, adapters imported lazily.

Built-in methods are listed in :data:`BUILTIN`; third-party remeshers register a
:class:`~remeshbench.methods.base.MethodInfo` (or a ``"module:Class"`` string of a
:class:`~remeshbench.methods.base.Method` subclass) under the entry-point group
``remeshbench.methods``.
"""

from __future__ import annotations

import importlib
import importlib.util
from importlib.metadata import entry_points

from ..errors import InvalidInputError, MethodUnavailableError
from .base import Method, MethodInfo

__all__ = ["BUILTIN", "get_info", "list_methods", "load", "is_available"]

ENTRY_POINT_GROUP = "remeshbench.methods"

BUILTIN: dict[str, MethodInfo] = {
    info.name: info
    for info in [
        MethodInfo("csf", "remeshbench.methods.ours:CSF", "ours",
                   "CSF remesher, variant 'paper' (what the paper states)", paper_name="csf",
                   adaptive=True),
        MethodInfo("csf-authors-code", "remeshbench.methods.ours:CSFAuthorsCode", "ours",
                   "CSF remesher, variant 'authors-code' (what the released code does)",
                   adaptive=True),
        MethodInfo("isotropic-ours", "remeshbench.methods.ours:IsotropicOurs", "ours",
                   "our engine with uniform sizing (all factors 1)"),
        MethodInfo("adaptive-dunyach", "remeshbench.methods.ours:AdaptiveDunyach", "ours",
                   "our engine with Dunyach et al. 2013 sizing (paper's 'Adaptive remeshing [13]')",
                   paper_name="adaptive", adaptive=True),
        MethodInfo("csf-nosmooth", "remeshbench.methods.ours:CSFNoSmooth", "ours",
                   "our engine on the raw Eq. 1 field, no smoothing (isolates what the CSF "
                   "smoothing contributes)", adaptive=True),
        # The paper's CVT [49] and Particle [43] rows: no implementation exists to install, so
        # these are ours (remeshbench.methods.cvt / .particle), named as ours.
        MethodInfo("cvt-lloyd", "remeshbench.methods.cvt:CVTLloyd", "cvt",
                   "ours: Lloyd CVT on the surface (uniform density), restricted-Voronoi dual "
                   "triangulation; stands for the paper's CVT [49]", paper_name="cvt",
                   requires=("open3d", "scipy")),
        MethodInfo("cvt-lloyd-adaptive", "remeshbench.methods.cvt:CVTLloydAdaptive", "cvt",
                   "ours: Lloyd CVT with a density from a curvature sizing field",
                   requires=("open3d", "scipy"), adaptive=True),
        MethodInfo("particle", "remeshbench.methods.particle:Particle", "particle",
                   "ours: particle resampling (Gaussian repulsion on the surface); stands for "
                   "the paper's Particle [43]", paper_name="particle",
                   requires=("open3d", "scipy")),
        MethodInfo("particle-adaptive", "remeshbench.methods.particle:ParticleAdaptive",
                   "particle", "ours: particle resampling with a curvature sizing field",
                   requires=("open3d", "scipy"), adaptive=True),
    ]
}


def _third_party() -> dict[str, MethodInfo]:
    found: dict[str, MethodInfo] = {}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in BUILTIN:
            continue  # a plug-in may not shadow a built-in method
        found[ep.name] = MethodInfo(ep.name, ep.value, "third-party", f"plug-in from {ep.value}")
    return found


def list_methods() -> dict[str, MethodInfo]:
    """All known methods, built-in first, by name."""
    return {**BUILTIN, **_third_party()}


def get_info(name: str) -> MethodInfo:
    if ":" in name:  # a direct "module:Class" reference (plug-in development, tests)
        return MethodInfo(name, name, "direct", f"adapter {name}")
    try:
        return list_methods()[name]
    except KeyError:
        raise InvalidInputError(
            f"unknown method {name!r}; known: {', '.join(sorted(list_methods()))}") from None


def is_available(name: str) -> tuple[bool, str]:
    """Whether the method's requirements import, without importing them; and why not."""
    info = get_info(name)
    for module in info.requires:
        if importlib.util.find_spec(module) is None:
            hint = f" (pip install remeshbench[{info.extra}])" if info.extra else ""
            return False, f"module {module!r} is not installed{hint}"
    return True, ""


def load(name: str, **params) -> Method:
    """Instantiate the adapter of ``name`` with its parameters.

    Raises
    ------
    InvalidInputError
        Unknown method.
    MethodUnavailableError
        A requirement is not installed.
    """
    ok, why = is_available(name)
    if not ok:
        raise MethodUnavailableError(f"method {name!r} is unavailable: {why}")
    module_name, _, class_name = get_info(name).entry.partition(":")
    cls = getattr(importlib.import_module(module_name), class_name)
    return cls(**params)
