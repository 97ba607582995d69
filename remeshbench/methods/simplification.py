"""Quadric-error (QEM) simplification baselines, each run at an exact face count.

``qem-fast`` (fast-simplification), ``qem-open3d`` (open3d ``simplify_quadric_decimation``),
``qem-meshlab`` (pymeshlab ``meshing_decimation_quadric_edge_collapse``). They take the vertex
count N directly: the face budget is ``F = 2 (N - chi) - B`` (Euler, with the boundary edge count
``B`` scaled from the input's), which lands on N within a few vertices. They can only coarsen:
N at or above the input's count returns the input unchanged (recorded in ``info``).
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ._tools import face_budget, mesh_arrays, quiet
from .base import Competitor, RemeshOutput
from .registry import get_info


class _QEM(Competitor):
    def _decimate(self, vertices, faces, n_faces):
        raise NotImplementedError

    def remesh(self, vertices, faces, *, target_vertices=None) -> RemeshOutput:
        vertices, faces = mesh_arrays(vertices, faces)
        target = int(target_vertices) if target_vertices else len(vertices)
        if target < 4:
            raise InvalidInputError(f"target of {target} vertices: at least 4 are needed")
        n_faces = face_budget(vertices, faces, target)
        info = {"target_faces": n_faces}
        if n_faces >= len(faces):
            info["unchanged"] = "target at or above the input size: simplification cannot refine"
            return RemeshOutput(vertices, faces, info)
        v, f = self._decimate(vertices, faces, n_faces)
        v, f = mesh_arrays(v, f)
        return RemeshOutput(v, f, info)


class QEMFast(_QEM):
    """fast-simplification ``simplify(V, F, target_count=F_N, agg=agg)``.

    Parameters
    ----------
    agg : float
        Aggressiveness (default 7, the library's default).
    """

    info = get_info("qem-fast")
    defaults = {"agg": 7.0}

    def _decimate(self, vertices, faces, n_faces):
        import fast_simplification  # optional third-party (competitors extra)

        return fast_simplification.simplify(vertices, faces.astype(np.int32),
                                            target_count=int(n_faces),
                                            agg=float(self.param("agg")))


class QEMOpen3D(_QEM):
    """open3d ``TriangleMesh.simplify_quadric_decimation(target_number_of_triangles=F_N)``."""

    info = get_info("qem-open3d")
    defaults = {}

    def _decimate(self, vertices, faces, n_faces):
        import open3d as o3d  # start-up cost (~1.5 s): only this adapter needs it

        mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices),
                                         o3d.utility.Vector3iVector(faces.astype(np.int32)))
        out = mesh.simplify_quadric_decimation(target_number_of_triangles=int(n_faces))
        return np.asarray(out.vertices), np.asarray(out.triangles)


class QEMMeshlab(_QEM):
    """pymeshlab ``meshing_decimation_quadric_edge_collapse(targetfacenum=F_N, ...)``.

    Parameters
    ----------
    qualitythr : float
        Quality threshold of the collapses (default 0.3, MeshLab's default).
    preservetopology : bool
        Forbid topology changes (default True, so the genus is kept).
    optimalplacement : bool
        Place the new vertex at the quadric optimum (default True).
    """

    info = get_info("qem-meshlab")
    defaults = {"qualitythr": 0.3, "preservetopology": True, "optimalplacement": True}

    def _decimate(self, vertices, faces, n_faces):
        import pymeshlab  # optional third-party (competitors extra)

        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(vertices, faces))
        with quiet():
            ms.meshing_decimation_quadric_edge_collapse(
                targetfacenum=int(n_faces), qualitythr=float(self.param("qualitythr")),
                preservetopology=bool(self.param("preservetopology")),
                optimalplacement=bool(self.param("optimalplacement")))
        m = ms.current_mesh()
        return m.vertex_matrix(), m.face_matrix()
