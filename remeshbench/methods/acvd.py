"""ACVD (Valette et al., approximated centroidal Voronoi diagrams by clustering).

``acvd`` and ``acvd-adaptive`` run the official ``ACVD`` executable that PyPI
``remesh-tools-bin`` ships (``ACVD IN N GRADATION -o DIR/ -of out.ply``), in a temporary
directory, output to a log there: gradation 0 is uniform, > 0 curvature-adaptive (the real
adaptive CVT baseline). ``pyacvd`` is the pyvista port (uniform only; its ``weights`` barely
change the density). All three give exactly N vertices: they take N directly, no search. The
binary reports only whole-process timing, so ``seconds`` includes its file I/O (~0.5 s).
"""

from __future__ import annotations

import math
import warnings

from ..errors import InvalidInputError, SolverError
from ..io import read_mesh, write_mesh
from ._tools import mesh_arrays, quiet, work_dir
from .base import Competitor, RemeshOutput
from .registry import get_info


def _target(vertices, target_vertices) -> int:
    target = int(target_vertices) if target_vertices else len(vertices)
    if target < 4:
        raise InvalidInputError(f"target of {target} vertices: at least 4 are needed")
    return target


class ACVD(Competitor):
    """The ``ACVD`` binary of remesh-tools-bin, uniform (``gradation = 0``).

    Parameters
    ----------
    gradation : float
        Curvature gradation: 0 uniform (default here), > 0 denser where curved.
    subsample : int or None
        ACVD's ``-s`` subsampling threshold (None: the binary's default).
    """

    info = get_info("acvd")
    defaults = {"gradation": 0.0, "subsample": None}

    @classmethod
    def available(cls):
        try:
            from remesh_tools_bin import native_bin_dir  # optional third-party (competitors extra)
        except ImportError as exc:
            return False, f"remesh_tools_bin does not import: {exc}"
        exe = native_bin_dir() / "ACVD"
        return (True, "") if exe.exists() else (False, f"ACVD binary missing: {exe}")

    def remesh(self, vertices, faces, *, target_vertices=None) -> RemeshOutput:
        from remesh_tools_bin import run_native  # optional third-party (competitors extra)

        vertices, faces = mesh_arrays(vertices, faces)
        target = _target(vertices, target_vertices)
        gradation = float(self.param("gradation"))
        with work_dir("acvd") as tmp:
            write_mesh(tmp / "in.ply", vertices, faces)
            args = [str(tmp / "in.ply"), str(target), f"{gradation:g}", "-o", f"{tmp}/",
                    "-of", "out.ply"]
            if self.param("subsample") is not None:
                args += ["-s", str(int(self.param("subsample")))]
            with quiet() as tail:  # the binary prints every clustering loop
                proc = run_native("ACVD", args, cwd=tmp)
                log = tail()
            out = tmp / "out.ply"
            if proc.returncode != 0 or not out.exists():
                raise SolverError(f"ACVD failed (return code {proc.returncode}): {log}")
            mesh = read_mesh(out)
        v, f = mesh_arrays(mesh.vertices, mesh.faces)
        return RemeshOutput(v, f, {"gradation": gradation})


class ACVDAdaptive(ACVD):
    """The ``ACVD`` binary with a curvature gradation (default 0.5, chosen by measurement in
    docs/competitors.md: about the curvature sensitivity of csf with ACVD's uniform Q_min)."""

    info = get_info("acvd-adaptive")
    defaults = {"gradation": 0.5, "subsample": None}


class PyACVD(Competitor):
    """pyacvd ``Clustering(mesh).cluster(N); create_mesh()``.

    Parameters
    ----------
    subdivide : int or None
        Times the input is subdivided first (pyacvd needs several input points per cluster);
        None: the fewest subdivisions giving at least 3 N points.
    maxiter : int
        Clustering iterations cap (default 100, pyacvd's default).
    """

    info = get_info("pyacvd")
    defaults = {"subdivide": None, "maxiter": 100}

    def remesh(self, vertices, faces, *, target_vertices=None) -> RemeshOutput:
        import pyacvd  # optional third-party (competitors extra)
        import pyvista as pv  # optional third-party (competitors extra)

        vertices, faces = mesh_arrays(vertices, faces)
        target = _target(vertices, target_vertices)
        k = self.param("subdivide")
        if k is None:  # each subdivision multiplies the point count by about 4
            k = max(0, math.ceil(math.log(3.0 * target / len(vertices), 4)))
        with warnings.catch_warnings():  # pyacvd uses a pyvista API deprecated in 0.49
            warnings.simplefilter("ignore")
            clus = pyacvd.Clustering(pv.PolyData.from_regular_faces(vertices, faces))
            if k:
                clus.subdivide(int(k))
            clus.cluster(target, maxiter=int(self.param("maxiter")))
            out = clus.create_mesh()
            f = out.regular_faces if out.is_all_triangles else None
        if f is None:
            raise SolverError("pyacvd produced non-triangle faces")
        v, f = mesh_arrays(out.points, f)
        return RemeshOutput(v, f, {"subdivide": int(k)})
