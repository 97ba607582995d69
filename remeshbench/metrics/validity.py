"""Validity of a mesh: manifoldness, duplicates, degenerate faces, boundaries, components, Euler
characteristic, orientation against the original, vertex count against the target.

All counts are vectorised over edges / corners (``np.unique`` on sorted edge keys,
``scipy.sparse.csgraph.connected_components`` for fans, loops and components).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ._mesh import bbox_diagonal, face_areas, face_normals, unique_edges

__all__ = ["validity", "validity_problems", "defects", "DEFAULT_AREA_TOL"]

#: A face is degenerate if it repeats a vertex index or its area is <= DEFAULT_AREA_TOL * d**2,
#: d the mesh's bounding-box diagonal.
DEFAULT_AREA_TOL = 1e-12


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
        ``vertices``, ``faces``, ``unreferenced_vertices``, ``edges``, ``nonmanifold_edges``,
        ``edge_manifold``, ``nonmanifold_vertices``, ``vertex_manifold``, ``boundary_edges``,
        ``boundary_loops``, ``watertight`` (every edge has exactly two faces),
        ``orientation_errors`` (two-face edges traversed in the same direction by both),
        ``duplicate_faces`` (faces with the same vertex set as an earlier face),
        ``degenerate_faces``, ``components``, ``euler`` (V - E + F over referenced vertices),
        ``genus`` (closed manifold only, else NaN), ``flipped_faces``, ``share_flipped``,
        ``target_vertices``, ``vertex_ratio``.
    """
    n, m = len(vertices), len(faces)
    edges, face_edge, counts = unique_edges(faces)
    used = np.zeros(n, bool)
    used[faces.ravel()] = True
    n_used = int(used.sum())
    fans, same_dir = _vertex_fans(faces, face_edge, counts, n)
    nonmanifold_vertices = int(np.sum(fans > 1))

    # Boundary loops and components over the vertex graph.
    boundary = edges[counts == 1]
    on_boundary = np.zeros(n, bool)
    on_boundary[boundary.ravel()] = True
    loops = _count_components(boundary, n, on_boundary)
    components = _count_components(edges, n, used)

    sorted_faces = np.sort(faces, axis=1)
    duplicates = m - len(np.unique(sorted_faces, axis=0)) if m else 0
    degenerate = _degenerate(vertices, faces, sorted_faces, used, area_tol)

    euler = n_used - len(edges) + m
    watertight = bool(m > 0 and np.all(counts == 2))
    closed_manifold = watertight and nonmanifold_vertices == 0
    out = {
        "vertices": n,
        "faces": m,
        "unreferenced_vertices": n - n_used,
        "edges": len(edges),
        "nonmanifold_edges": int(np.sum(counts > 2)),
        "edge_manifold": bool(np.all(counts <= 2)),
        "nonmanifold_vertices": nonmanifold_vertices,
        "vertex_manifold": nonmanifold_vertices == 0,
        "boundary_edges": int(len(boundary)),
        "boundary_loops": loops,
        "watertight": watertight,
        "orientation_errors": int(np.sum(same_dir)),
        "duplicate_faces": int(duplicates),
        "degenerate_faces": int(degenerate.sum()),
        "components": components,
        "euler": int(euler),
        "genus": float((2 * components - euler) / 2) if closed_manifold else float("nan"),
        "flipped_faces": float("nan"),
        "share_flipped": float("nan"),
        "target_vertices": float("nan") if target_vertices is None else int(target_vertices),
        "vertex_ratio": float("nan") if not target_vertices else n / float(target_vertices),
    }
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
    faces = np.asarray(faces, dtype=np.int64)
    n, m = len(vertices), len(faces)
    edges, face_edge, counts = unique_edges(faces)
    used = np.zeros(n, bool)
    used[faces.ravel()] = True
    fans, _ = _vertex_fans(faces, face_edge, counts, n)
    sorted_faces = np.sort(faces, axis=1)
    if m:
        _, first = np.unique(sorted_faces, axis=0, return_index=True)
        duplicate = np.ones(m, bool)
        duplicate[first] = False
    else:
        duplicate = np.zeros(0, bool)
    flipped = np.zeros(0, np.int64)
    if reference_normals is not None and m:
        dot = np.einsum("ij,ij->i", face_normals(vertices, faces), reference_normals)
        flipped = np.flatnonzero(dot < 0)
    return {"nonmanifold_edges": edges[counts > 2], "nonmanifold_vertices": np.flatnonzero(fans > 1),
            "boundary_edges": edges[counts == 1], "flipped_faces": flipped,
            "degenerate_faces": np.flatnonzero(_degenerate(vertices, faces, sorted_faces, used,
                                                           area_tol)),
            "duplicate_faces": np.flatnonzero(duplicate)}


def _vertex_fans(faces, face_edge, counts, n):
    """Fans per vertex ``(n,)`` (corners joined across two-face edges; more than one fan is a
    non-manifold vertex) and, per two-face edge, whether both faces traverse it the same way."""
    m = len(faces)
    # Vertex fans: corners f*3+k joined across every two-face edge, at both of its endpoints.
    slot_edge = face_edge.ravel()
    order = np.argsort(slot_edge, kind="stable")
    first = np.searchsorted(slot_edge[order], np.flatnonzero(counts == 2))
    s1, s2 = order[first], order[first + 1]  # the two edge slots (f*3+k) of each such edge
    same_dir = faces.ravel()[s1] == faces.ravel()[s2]
    a = np.concatenate([s1, _next_corner(s1)])
    b = np.concatenate([np.where(same_dir, s2, _next_corner(s2)),
                        np.where(same_dir, _next_corner(s2), s2)])
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(3 * m, 3 * m))
    _, corner_label = connected_components(graph, directed=False)
    fan_keys = np.unique(faces.ravel() * (3 * m) + corner_label)
    return np.bincount(fan_keys // (3 * m), minlength=n), same_dir


def _degenerate(vertices, faces, sorted_faces, used, area_tol):
    """Faces that repeat a vertex or have an area <= area_tol * d**2 (d: bbox diagonal)."""
    repeated = ((sorted_faces[:, 0] == sorted_faces[:, 1])
                | (sorted_faces[:, 1] == sorted_faces[:, 2]))
    diag = bbox_diagonal(vertices[used]) if used.any() else 0.0
    return repeated | (face_areas(vertices, faces) <= area_tol * diag ** 2)


def validity_problems(row: dict) -> str:
    """Why a metrics row (of :func:`validity` or :func:`~remeshbench.metrics.evaluate`) is not a
    usable mesh, "" if it is: non-manifold edges or vertices, duplicate or zero-area faces. The
    one judgement behind the ``invalid_output`` status of the runner and of ``remesh``."""
    problems = [name for name, bad in (
        ("non-manifold edges", not row.get("edge_manifold", False)),
        ("non-manifold vertices", not row.get("vertex_manifold", False)),
        (f"{row.get('duplicate_faces')} duplicate faces", (row.get("duplicate_faces") or 0) > 0),
        (f"{row.get('degenerate_faces')} zero-area faces", (row.get("degenerate_faces") or 0) > 0),
    ) if bad]
    return ", ".join(problems)


def _next_corner(slot):
    """Corner (f*3 + k) of the second endpoint of edge slot f*3 + k, i.e. corner f*3 + (k+1)%3."""
    return slot - slot % 3 + (slot % 3 + 1) % 3


def _count_components(edges, n, mask) -> int:
    """Number of connected components of the graph ``edges`` restricted to vertices in ``mask``."""
    if not mask.any():
        return 0
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    return int(len(np.unique(label[mask])))
