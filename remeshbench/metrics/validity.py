"""Validity of a mesh: manifoldness, duplicates, degenerate faces, boundaries, components, Euler
characteristic, orientation against the original, vertex count against the target.

The topology counts are the mesh layer's one summary (:func:`remeshbench.mesh.topology.summary`:
vectorised over edges and corners); this module adds what only a judgement of an output needs
(zero-area faces, flips against the original, the vertex count against the target).
"""

from __future__ import annotations

import numpy as np

from ..mesh.edges import unique_edges
from ..mesh.geometry import bbox_diagonal, face_areas, face_normals
from ..mesh.topology import summary, vertex_fans

__all__ = ["validity", "validity_problems", "defects", "DEFAULT_AREA_TOL"]

#: A face is degenerate if it repeats a vertex index or its area is <= DEFAULT_AREA_TOL * d**2,
#: d the mesh's bounding-box diagonal.
DEFAULT_AREA_TOL = 1e-12

#: The validity fields read as they are from the topology summary (its definitions).
_FROM_SUMMARY = ("vertices", "faces", "unreferenced_vertices", "edges", "nonmanifold_edges",
                 "edge_manifold", "nonmanifold_vertices", "vertex_manifold", "boundary_edges",
                 "boundary_loops", "watertight", "orientation_errors", "duplicate_faces",
                 "components", "euler")


def validity(vertices, faces, *, reference_normals=None, target_vertices=None,
             area_tol: float = DEFAULT_AREA_TOL) -> dict:
    """Validity counts of a mesh whose indices are in range (see ``_mesh.problems``).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    reference_normals : (m, 3) float, optional
        The original's unit face normal at each face's centroid's closest point; a face whose
        own normal has a negative dot product with it counts in ``flipped_faces``.
    target_vertices : int, optional
        Vertex count that was asked for (``vertex_ratio`` = vertices / target).
    area_tol : float
        Relative area threshold of ``degenerate_faces``.

    Returns
    -------
    dict
        The topology summary's (:func:`remeshbench.mesh.topology.summary`) ``vertices``,
        ``faces``, ``unreferenced_vertices``, ``edges``, ``nonmanifold_edges``,
        ``edge_manifold``, ``nonmanifold_vertices``, ``vertex_manifold``, ``boundary_edges``,
        ``boundary_loops``, ``watertight`` (every edge has exactly two faces),
        ``orientation_errors`` (two-face edges traversed in the same direction by both),
        ``duplicate_faces`` (faces with the same vertex set as an earlier face),
        ``components``, ``euler`` (V - E + F over referenced vertices); and
        ``degenerate_faces`` (a repeated index or area <= ``area_tol`` x diagonal^2),
        ``genus`` (closed manifold only, else NaN), ``flipped_faces``, ``share_flipped``,
        ``target_vertices``, ``vertex_ratio``.
    """
    n, m = len(vertices), len(faces)
    topo = summary(vertices, faces)
    out = {key: topo[key] for key in _FROM_SUMMARY}
    degenerate = _degenerate(vertices, faces, area_tol)
    closed_manifold = topo["watertight"] and topo["vertex_manifold"]
    out.update({
        "degenerate_faces": int(degenerate.sum()),
        "genus": float((2 * topo["components"] - topo["euler"]) / 2) if closed_manifold
        else float("nan"),
        "flipped_faces": float("nan"),
        "share_flipped": float("nan"),
        "target_vertices": float("nan") if target_vertices is None else int(target_vertices),
        "vertex_ratio": float("nan") if not target_vertices else n / float(target_vertices),
    })
    if reference_normals is not None and m:
        dot = np.einsum("ij,ij->i", face_normals(vertices, faces), reference_normals)
        out["flipped_faces"] = int(np.sum(dot < 0))
        out["share_flipped"] = out["flipped_faces"] / m
    return out


def defects(vertices, faces, *, reference_normals=None,
            area_tol: float = DEFAULT_AREA_TOL) -> dict:
    """Where a mesh is broken: the elements :func:`validity` counts, as index arrays (what a
    picture highlights).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        Indices in range.
    reference_normals : (m, 3) float, optional
        As :func:`validity`; without them ``flipped_faces`` is empty.
    area_tol : float

    Returns
    -------
    dict
        ``nonmanifold_edges`` (k, 2) int (edges with more than two faces),
        ``nonmanifold_vertices`` (j,) int (vertices whose faces form more than one fan),
        ``boundary_edges`` (b, 2) int, ``flipped_faces``, ``degenerate_faces`` and
        ``duplicate_faces`` (each (i,) int face indices; a duplicate is a face with the vertex
        set of an earlier face).
    """
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    m = len(faces)
    edges, face_edge, counts = unique_edges(faces)
    fans, _ = vertex_fans(faces, face_edge.reshape(-1), counts, len(vertices))
    duplicate = np.zeros(m, bool)
    if m:
        _, first = np.unique(np.sort(faces, axis=1), axis=0, return_index=True)
        duplicate[:] = True
        duplicate[first] = False
    flipped = np.zeros(0, np.int64)
    if reference_normals is not None and m:
        dot = np.einsum("ij,ij->i", face_normals(vertices, faces), reference_normals)
        flipped = np.flatnonzero(dot < 0)
    return {"nonmanifold_edges": edges[counts > 2],
            "nonmanifold_vertices": np.flatnonzero(fans > 1),
            "boundary_edges": edges[counts == 1], "flipped_faces": flipped,
            "degenerate_faces": np.flatnonzero(_degenerate(vertices, faces, area_tol)),
            "duplicate_faces": np.flatnonzero(duplicate)}


def _degenerate(vertices, faces, area_tol):
    """(m,) bool: faces that repeat a vertex or have an area <= area_tol * d**2, d the bounding-box
    diagonal of the referenced vertices."""
    used = np.zeros(len(vertices), bool)
    used[faces.ravel()] = True
    sorted_faces = np.sort(faces, axis=1)
    repeated = ((sorted_faces[:, 0] == sorted_faces[:, 1])
                | (sorted_faces[:, 1] == sorted_faces[:, 2]))
    diag = bbox_diagonal(vertices[used]) if used.any() else 0.0
    return repeated | (face_areas(vertices, faces) <= area_tol * diag ** 2)


def validity_problems(row: dict) -> str:
    """Why a metrics row (of :func:`validity` or :func:`~remeshbench.metrics.evaluate`) is not a
    usable mesh, "" if it is: non-manifold edges or vertices, duplicate or zero-area faces,
    faces wound against their neighbours (an inconsistently oriented surface has no outside:
    its normals, and every method downstream of them, are wrong there). The one judgement behind
    the ``invalid_output`` status of the runner and of ``remesh``."""
    problems = [name for name, bad in (
        ("non-manifold edges", not row.get("edge_manifold", False)),
        ("non-manifold vertices", not row.get("vertex_manifold", False)),
        (f"{row.get('duplicate_faces')} duplicate faces", (row.get("duplicate_faces") or 0) > 0),
        (f"{row.get('degenerate_faces')} zero-area faces", (row.get("degenerate_faces") or 0) > 0),
        (f"{row.get('orientation_errors')} edges between faces wound against each other",
         (row.get("orientation_errors") or 0) > 0),
    ) if bad]
    return ", ".join(problems)
