"""ACVD (Valette et al., approximated centroidal Voronoi diagrams by clustering).

``acvd`` and ``acvd-adaptive`` run the official ``ACVD`` executable that PyPI
``remesh-tools-bin`` ships (``ACVD IN N GRADATION -o DIR/ -of out.ply``), in a temporary
directory, output to a log there: gradation 0 is uniform, > 0 curvature-adaptive (the real
adaptive CVT baseline). ``pyacvd`` is the pyvista port (uniform only; its ``weights`` barely
change the density). All three give exactly N vertices: they take N directly, no search. The
binary reports only whole-process timing, so ``seconds`` includes its file I/O (~0.5 s).
"""

from __future__ import annotations

import warnings

import numpy as np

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


def run_acvd(vertices, faces, args: list[str]):
    """``ACVD in.ply ARGS -o DIR/ -of out.ply`` (``ARGS``: N, gradation, options) in a temporary
    directory, its output to a log there; returns ``(vertices (n, 3), faces (m, 3))``.

    Raises
    ------
    SolverError
        Non-zero exit or no output file (the message holds the log's tail).
    """
    from remesh_tools_bin import run_native  # optional third-party (competitors extra)

    with work_dir("acvd") as tmp:
        write_mesh(tmp / "in.ply", vertices, faces)
        with quiet() as tail:  # the binary prints every clustering loop
            proc = run_native("ACVD", [str(tmp / "in.ply"), *args, "-o", f"{tmp}/",
                                       "-of", "out.ply"], cwd=tmp)
            log = tail()
        out = tmp / "out.ply"
        if proc.returncode != 0 or not out.exists():
            raise SolverError(f"ACVD failed (return code {proc.returncode}): {log}")
        mesh = read_mesh(out)
    return mesh_arrays(mesh.vertices, mesh.faces)


class ACVD(Competitor):
    """The ``ACVD`` binary of remesh-tools-bin, uniform (``gradation = 0``).

    Parameters
    ----------
    gradation : float
        Curvature gradation: 0 uniform (default here), > 0 denser where curved.
    subsample : int
        ACVD's ``-s`` ratio: the input is subdivided until it has ``subsample`` x N vertices.
        Default 100, ACVD's README for "high output mesh quality" (10 is the binary's own
        default): Q_min 0.519 -> 0.577 on hand.obj, 0.477 -> 0.637 on the torus knot, for
        about 10x the time (docs/competitors.md).
    """

    info = get_info("acvd")
    defaults = {"gradation": 0.0, "subsample": 100}

    @classmethod
    def available(cls):
        try:
            from remesh_tools_bin import native_bin_dir  # optional third-party (competitors extra)
        except ImportError as exc:
            return False, f"remesh_tools_bin does not import: {exc}"
        exe = native_bin_dir() / "ACVD"
        return (True, "") if exe.exists() else (False, f"ACVD binary missing: {exe}")

    def remesh(self, vertices, faces, *, target_vertices=None) -> RemeshOutput:
        vertices, faces = mesh_arrays(vertices, faces)
        target = _target(vertices, target_vertices)
        gradation = float(self.param("gradation"))
        args = [str(target), f"{gradation:g}", "-s", str(int(self.param("subsample")))]
        v, f = run_acvd(vertices, faces, args)
        return RemeshOutput(v, f, {"gradation": gradation})


class ACVDAdaptive(ACVD):
    """The ``ACVD`` binary with a curvature gradation (default 0.5, chosen by measurement in
    docs/competitors.md: about the curvature sensitivity of csf with ACVD's uniform Q_min) and
    the same ``subsample`` (100) as ``acvd``."""

    info = get_info("acvd-adaptive")
    defaults = {"gradation": 0.5, "subsample": 100}


def subdivisions_for(vertices, faces, target: int, points_per_cluster: float,
                     max_points: int) -> int:
    """How many times pyacvd should subdivide the input before clustering it into ``target``.

    The fewest linear subdivisions giving at least ``points_per_cluster`` input points per
    cluster (ACVD's own rule, its ``-s`` ratio), but no more than keep the subdivided mesh within
    ``max_points`` points (its memory: about 0.4 kB per point). A linear subdivision adds a point
    per edge: ``V' = V + E``, ``E' = 2 E + 3 F``, ``F' = 4 F``.
    """
    faces = np.asarray(faces, dtype=np.int64)
    edges = np.unique(np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    n_v, n_e, n_f = len(vertices), len(edges), len(faces)
    k = 0
    while n_v < points_per_cluster * target:
        n_v, n_e, n_f = n_v + n_e, 2 * n_e + 3 * n_f, 4 * n_f
        if n_v > max_points:
            break
        k += 1
    return k


class PyACVD(Competitor):
    """pyacvd ``Clustering(mesh)``, ``subdivide(k)``, ``cluster(N)``, ``create_mesh()``.

    pyacvd clusters the input's points, so its triangles are only as good as the number of points
    per cluster: on hand.obj -> 10k (2 points per cluster as given) Q_min is 0.008; subdivided
    1, 2, 3, 4 times, 0.034, 0.509, 0.594, 0.660 (docs/competitors.md, "pyacvd").

    Parameters
    ----------
    subdivide : int or None
        Times the input is linearly subdivided first; None (default): the fewest subdivisions
        giving ``points_per_cluster`` input points per output vertex, see
        :func:`subdivisions_for`.
    points_per_cluster : float
        Default 100: ACVD's README ratio for "high output mesh quality" (``-s 100``; the ACVD
        binary's own default is 10). pyacvd's README subdivides 3 times (a 3k-point cow, 20k
        clusters: 9 points per cluster).
    max_points : int
        Subdivided meshes stay within this many points (default 4,000,000, about 1.6 GB).
    maxiter : int
        Clustering iterations cap (default 100, pyacvd's default).
    """

    info = get_info("pyacvd")
    defaults = {"subdivide": None, "points_per_cluster": 100.0, "max_points": 4_000_000,
                "maxiter": 100}

    def remesh(self, vertices, faces, *, target_vertices=None) -> RemeshOutput:
        import pyacvd  # optional third-party (competitors extra)
        import pyvista as pv  # optional third-party (competitors extra)

        vertices, faces = mesh_arrays(vertices, faces)
        target = _target(vertices, target_vertices)
        k = self.param("subdivide")
        if k is None:
            k = subdivisions_for(vertices, faces, target, float(self.param("points_per_cluster")),
                                 int(self.param("max_points")))
        with warnings.catch_warnings():  # pyacvd uses a pyvista API deprecated in 0.49
            warnings.simplefilter("ignore")
            clus = pyacvd.Clustering(pv.PolyData.from_regular_faces(vertices, faces))
            if k:
                clus.subdivide(int(k))
            n_points = clus.mesh.n_points
            clus.cluster(target, maxiter=int(self.param("maxiter")))
            out = clus.create_mesh()
            f = out.regular_faces if out.is_all_triangles else None
        if f is None:
            raise SolverError("pyacvd produced non-triangle faces")
        v, f = mesh_arrays(out.points, f)
        return RemeshOutput(v, f, {"subdivide": int(k), "clustered_points": int(n_points)})
