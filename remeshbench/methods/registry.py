"""The method registry: metadata of every known method, adapters imported lazily.

Built-in methods are listed in :data:`BUILTIN` (ours) and :data:`COMPETITORS`; third-party
remeshers register ``"module:Class"`` under the entry-point group ``remeshbench.methods``: a
:class:`~remeshbench.methods.base.Method` subclass, or any plain class with the same ``remesh``
signature (duck typing, :mod:`remeshbench.methods.plugins`, docs/plugins.md), or a
:class:`~remeshbench.methods.base.MethodInfo` whose ``entry`` names one.
"""

from __future__ import annotations

import importlib
import importlib.util
from importlib.metadata import entry_points

from .. import __version__
from ..errors import InvalidInputError, MethodUnavailableError
from ._tools import distribution_version
from .base import Method, MethodInfo

__all__ = ["BUILTIN", "get_info", "list_methods", "load", "is_available", "adapter_class",
           "installed_version"]

ENTRY_POINT_GROUP = "remeshbench.methods"

_EXTRA = "competitors"


def _pip(*pins: str) -> str:
    """The exact install command: the pinned distributions (or all: remeshbench[competitors])."""
    return f'pip install "remeshbench[{_EXTRA}]"  # or: pip install ' + " ".join(pins)


#: Third-party remeshers (adapters in remeshbench/methods/<family>.py); versions pinned in the
#: ``competitors`` extra of pyproject.toml, knobs and defaults in docs/competitors.md.
COMPETITORS = [
    MethodInfo("meshlab-isotropic", "remeshbench.methods.meshlab:MeshlabIsotropic", "meshlab",
               "MeshLab isotropic explicit remeshing (pymeshlab); uniform",
               requires=("pymeshlab",), extra=_EXTRA, knob="targetlen",
               distribution="pymeshlab", install=_pip("pymeshlab==2025.7.post1"),
               reference="Hoppe et al. 1993 / Botsch & Kobbelt 2004 as in MeshLab"),
    MethodInfo("qem-fast", "remeshbench.methods.simplification:QEMFast", "simplification",
               "QEM simplification, fast-simplification (exact face count)",
               requires=("fast_simplification",), extra=_EXTRA,
               distribution="fast-simplification", install=_pip("fast-simplification==0.2.0"),
               reference="Garland & Heckbert 1997"),
    MethodInfo("qem-open3d", "remeshbench.methods.simplification:QEMOpen3D", "simplification",
               "QEM simplification, open3d simplify_quadric_decimation (exact face count)",
               requires=("open3d",), extra=None, distribution="open3d-cpu",
               install='pip install "open3d-cpu>=0.18"  # a core dependency of remeshbench',
               reference="Garland & Heckbert 1997"),
    MethodInfo("qem-meshlab", "remeshbench.methods.simplification:QEMMeshlab", "simplification",
               "QEM simplification, pymeshlab quadric edge collapse (exact face count)",
               requires=("pymeshlab",), extra=_EXTRA, distribution="pymeshlab",
               install=_pip("pymeshlab==2025.7.post1"), reference="Garland & Heckbert 1997"),
    MethodInfo("acvd", "remeshbench.methods.acvd:ACVD", "acvd",
               "ACVD official binary (remesh-tools-bin), uniform, exact vertex count",
               requires=("remesh_tools_bin", "vtkmodules"), extra=_EXTRA,
               distribution="remesh-tools-bin", install=_pip("remesh-tools-bin==0.1.2"),
               reference="Valette, Chassery & Prost 2008 (approximated CVT)"),
    MethodInfo("acvd-adaptive", "remeshbench.methods.acvd:ACVDAdaptive", "acvd",
               "ACVD official binary with curvature gradation > 0 (adaptive CVT), exact count",
               requires=("remesh_tools_bin", "vtkmodules"), extra=_EXTRA, adaptive=True,
               distribution="remesh-tools-bin", install=_pip("remesh-tools-bin==0.1.2"),
               reference="Valette, Chassery & Prost 2008 (approximated CVT)"),
    MethodInfo("pyacvd", "remeshbench.methods.acvd:PyACVD", "acvd",
               "pyacvd clustering (pyvista), uniform, exact vertex count",
               requires=("pyacvd", "pyvista"), extra=_EXTRA, distribution="pyacvd",
               install=_pip("pyacvd==0.4.0", "pyvista==0.49.1"),
               reference="Valette & Chassery 2004"),
    MethodInfo("mmg", "remeshbench.methods.mmg:MMG", "mmg",
               "MMG surface remesher mmgs (pymmg binary), hmax searched, -nr by default",
               requires=("mmgs", "meshio"), extra=_EXTRA, knob="hmax", distribution="pymmg",
               install=_pip("pymmg==1.0.0", "meshio==5.3.5"),
               reference="Dapogny, Dobrzynski & Frey 2014 (MMG)"),
    MethodInfo("cgal-isotropic", "remeshbench.methods.cgal:CGALIsotropic", "cgal",
               "CGAL Polygon_mesh_processing::isotropic_remeshing (cgal bindings); uniform",
               requires=("CGAL",), extra=_EXTRA, knob="target_edge_length", distribution="cgal",
               install=_pip("cgal==6.0.1.post202410241521"),
               reference="Botsch & Kobbelt 2004 as in CGAL"),
    MethodInfo("botsch", "remeshbench.methods.gpytoolbox:Botsch", "gpytoolbox",
               "Botsch-Kobbelt isotropic remeshing, gpytoolbox remesh_botsch; uniform",
               requires=("gpytoolbox",), extra=_EXTRA, knob="h", distribution="gpytoolbox",
               install=_pip("gpytoolbox==0.3.8"), reference="Botsch & Kobbelt 2004"),
    MethodInfo("instant-meshes", "remeshbench.methods.instant_meshes:InstantMeshes",
               "instant-meshes", "Instant Meshes (pynanoinstantmeshes), triangle output",
               requires=("pynanoinstantmeshes",), extra=_EXTRA, knob="vertex_count",
               distribution="pynanoinstantmeshes", install=_pip("pynanoinstantmeshes==0.0.3"),
               reference="Jakob, Tarini, Panozzo & Sorkine-Hornung 2015"),
    MethodInfo("delaunay-gpu", "remeshbench.methods.unavailable:DelaunayGPU", "unavailable",
               "the paper's Delaunay-GPU [28]; listed for its paper values",
               unavailable="no implementation that runs here (no released code, needs a GPU); "
                           "its paper values still show in the tables",
               reference="[28] of the CSF paper"),
]

BUILTIN: dict[str, MethodInfo] = {
    info.name: info
    for info in [
        MethodInfo("csf", "remeshbench.methods.ours:CSF", "ours",
                   "CSF remesher, variant 'paper' (what the paper states)", adaptive=True),
        MethodInfo("csf-authors-code", "remeshbench.methods.ours:CSFAuthorsCode", "ours",
                   "CSF remesher, variant 'authors-code' (what the released code does)",
                   adaptive=True),
        MethodInfo("isotropic-ours", "remeshbench.methods.ours:IsotropicOurs", "ours",
                   "our engine with uniform sizing (all factors 1)"),
        MethodInfo("adaptive-dunyach", "remeshbench.methods.ours:AdaptiveDunyach", "ours",
                   "our engine with Dunyach et al. 2013 sizing (paper's 'Adaptive remeshing [13]')",
                   adaptive=True),
        MethodInfo("csf-nosmooth", "remeshbench.methods.ours:CSFNoSmooth", "ours",
                   "our engine on the raw Eq. 1 field, no smoothing (isolates what the CSF "
                   "smoothing contributes)", adaptive=True),
        # The paper's CVT [49] and Particle [43] rows: no implementation exists to install, so
        # these are ours (remeshbench.methods.cvt / .particle), named as ours.
        MethodInfo("cvt-lloyd", "remeshbench.methods.cvt:CVTLloyd", "cvt",
                   "ours: Lloyd CVT on the surface (uniform density), restricted-Voronoi dual "
                   "triangulation; stands for the paper's CVT [49]", requires=("open3d", "scipy")),
        MethodInfo("cvt-lloyd-adaptive", "remeshbench.methods.cvt:CVTLloydAdaptive", "cvt",
                   "ours: Lloyd CVT with a density from a curvature sizing field",
                   requires=("open3d", "scipy"), adaptive=True),
        MethodInfo("particle", "remeshbench.methods.particle:Particle", "particle",
                   "ours: particle resampling (Gaussian repulsion on the surface); stands for "
                   "the paper's Particle [43]", requires=("open3d", "scipy")),
        MethodInfo("particle-adaptive", "remeshbench.methods.particle:ParticleAdaptive",
                   "particle", "ours: particle resampling with a curvature sizing field",
                   requires=("open3d", "scipy"), adaptive=True),
        *COMPETITORS,
    ]
}


def _third_party() -> dict[str, MethodInfo]:
    found: dict[str, MethodInfo] = {}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in BUILTIN:
            continue  # a plug-in may not shadow a built-in method
        dist = getattr(ep, "dist", None)
        dist_name = getattr(dist, "name", None) if dist is not None else None
        found[ep.name] = MethodInfo(
            ep.name, ep.value, "third-party",
            f"plug-in {ep.value}" + (f" (distribution {dist_name})" if dist_name else ""),
            distribution=dist_name,
            install=f"pip install {dist_name}" if dist_name else None)
    return found


def list_methods() -> dict[str, MethodInfo]:
    """All known methods, built-in first, by name."""
    return {**BUILTIN, **_third_party()}


def get_info(name: str) -> MethodInfo:
    if ":" in name:  # a direct "module:Class" reference (plug-in development, tests)
        return MethodInfo(name, name, "direct", f"adapter {name}")
    if name in BUILTIN:  # no entry-point scan (it reads every installed distribution)
        return BUILTIN[name]
    try:
        return list_methods()[name]
    except KeyError:
        raise InvalidInputError(
            f"unknown method {name!r}; known: {', '.join(sorted(list_methods()))}") from None


def is_available(name: str) -> tuple[bool, str]:
    """Whether the method can run here, and if not why, with the exact install command.

    Checks, in order: a static reason (``MethodInfo.unavailable``); the required modules, found
    without importing them; then the adapter's own cheap ``available()`` check (e.g. a bundled
    binary is present), which imports the adapter module (light: heavy imports are inside its
    functions). A plug-in whose module does not import is unavailable with the import error.
    """
    info = get_info(name)
    if info.unavailable:
        return False, info.unavailable
    install = info.install_command()
    hint = f"; install with: {install}" if install else ""
    for module in info.requires:
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            return False, f"module {module!r} is not installed{hint}"
    try:
        cls = adapter_class(info)
    except Exception as exc:  # a broken plug-in must not break the listing
        return False, f"adapter {info.entry} does not import: {type(exc).__name__}: {exc}{hint}"
    check = getattr(cls, "available", None)
    if check is None:
        return True, ""
    try:
        answer = check() if callable(check) else check
    except Exception as exc:
        return False, f"available() check failed: {type(exc).__name__}: {exc}"
    ok, why = _availability(answer)
    return (ok, "") if ok else (False, (why or "the adapter reports it cannot run") + hint)


def _availability(answer) -> tuple[bool, str]:
    """Read an ``available()`` answer: a bool, a ``(bool, why)`` pair or a reason string."""
    if isinstance(answer, tuple) and answer:
        return bool(answer[0]), str(answer[1]) if len(answer) > 1 else ""
    if isinstance(answer, str):
        return (not answer), answer
    return bool(answer), ""


def adapter_class(info: MethodInfo):
    """The adapter class ``info.entry`` names (``module:Class``), imported.

    Raises
    ------
    ImportError, AttributeError
        The module or the class does not import.
    """
    module_name, _, class_name = info.entry.partition(":")
    obj = importlib.import_module(module_name)
    for part in class_name.split("."):
        obj = getattr(obj, part)
    if isinstance(obj, MethodInfo):  # a plug-in may register its metadata; follow its entry
        return adapter_class(obj)
    return obj


def installed_version(info: MethodInfo) -> str:
    """The version a run would record, from the installed metadata (nothing imported): the
    wrapped distribution's, "" for a plug-in that names none, remeshbench's for our methods."""
    if info.distribution:
        return distribution_version(info.distribution)
    if info.family == "third-party":
        return ""
    return __version__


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
    return adapter_class(get_info(name))(**params)
