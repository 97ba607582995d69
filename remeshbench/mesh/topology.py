"""The one topology summary of a triangle mesh: what the datasets record for every input and
what the metrics' validity fields are read from.

Definitions (so every number is reproducible):

- ``edges``: unique undirected edges; ``boundary_edges`` have one face, ``nonmanifold_edges``
  more than two; ``watertight``: every edge has exactly two faces; ``closed``: no boundary edge.
- ``boundary_loops``: connected components of the graph formed by the boundary edges (for a
  manifold mesh exactly its boundary loops; two loops pinched at one vertex count as one).
- ``components``: connected components of the faces (sharing a vertex connects); vertices used by
  no face are counted in ``unreferenced_vertices``, not as components.
- fans: the corners of a vertex connected through the edges it shares with exactly two faces
  (:func:`remeshbench.mesh.edges.fan_labels`); ``nonmanifold_vertices`` have more than one fan,
  ``vertex_manifold`` means none has. An edge of three or more faces joins no fans (the
  preparation stage cuts there: :mod:`remeshbench.datasets.prepare`).
- ``orientation_errors``: two-face edges both faces traverse in the same direction;
  ``oriented``: no directed edge is used twice (adjacent faces agree on orientation).
- ``degenerate_faces``: faces naming one vertex twice (the metrics' validity row also counts
  faces of ~zero area there: :func:`remeshbench.metrics.validity.validity`); ``duplicate_faces``:
  faces with the vertex set of an earlier face.
- ``euler`` = V - E + F over referenced vertices; ``genus`` = (2 C - euler - B) / 2, reported
  only when the mesh is edge- and vertex-manifold, oriented and without degenerate faces
  (else None), summed over components.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .edges import fan_labels, glued_pairs, halfedges, pair_keys, unique_edges

__all__ = ["summary", "vertex_fans"]


def _unique_sorted(keys):
    """Sorted distinct values of a 1-D int array (a sort, not ``np.unique``'s extra work)."""
    s = np.sort(keys, kind="stable")
    first = np.ones(len(s), bool)
    first[1:] = s[1:] != s[:-1]
    return s[first]


def _components(n: int, a, b, mask) -> int:
    """Connected components of the graph (n vertices, edges a-b) among the vertices in ``mask``."""
    if not mask.any():
        return 0
    graph = coo_matrix((np.ones(len(a), np.int8), (a, b)), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    return int(len(np.unique(label[mask])))


def _duplicates(faces, n: int) -> int:
    """Faces with the vertex set of an earlier face (one int64 key per face when it fits)."""
    m = len(faces)
    if m == 0:
        return 0
    s = np.sort(faces, axis=1)
    if n < 2_000_000:
        return m - len(_unique_sorted((s[:, 0] * (n + 1) + s[:, 1]) * (n + 1) + s[:, 2]))
    return m - len(np.unique(s, axis=0))


def vertex_fans(faces, eid, counts, n: int):
    """Fans of every vertex and the orientation agreement of every glued edge.

    Parameters
    ----------
    faces : (m, 3) int64
    eid, counts : (3m,) int64, (e,) int64
        :func:`remeshbench.mesh.edges.edge_ids` of ``faces``.
    n : int
        Number of vertices.

    Returns
    -------
    fans : (n,) int64
        Fans (wedges joined across two-face edges) at each vertex; more than one is a
        non-manifold vertex, none an unreferenced one.
    same_dir : (k,) bool
        Per two-face edge, whether both faces traverse it the same way (an orientation error).
    """
    m = len(faces)
    src = faces.reshape(-1)
    h1, h2 = glued_pairs(eid, counts[eid] == 2)
    same_dir = src[h1] == src[h2]
    if not m:
        return np.zeros(n, np.int64), same_dir
    fans = np.bincount(_unique_sorted(pair_keys(src, fan_labels(faces, h1, h2), 3 * m))
                       // (3 * m), minlength=n)
    return fans, same_dir


def summary(vertices, faces) -> dict:
    """Topology of a triangle mesh (definitions in the module docstring).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        Indices in range.

    Returns
    -------
    dict
        ``vertices, faces, edges, boundary_edges, nonmanifold_edges, boundary_loops, components,
        euler, genus (int or None), edge_manifold, vertex_manifold, nonmanifold_vertices,
        oriented, orientation_errors, closed, watertight, unreferenced_vertices, degenerate_faces,
        duplicate_faces``.
    """
    n = len(vertices)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    m = len(faces)
    used = np.zeros(n, bool)
    used[faces.reshape(-1)] = True
    n_used = int(used.sum())
    repeated = int(np.count_nonzero((faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2])
                                    | (faces[:, 2] == faces[:, 0])))
    src, dst = halfedges(faces)
    edges, face_edge, counts = unique_edges(faces)
    eid, n_edges = face_edge.reshape(-1), len(edges)
    lo, hi = edges[:, 0], edges[:, 1]

    boundary = counts == 1
    on_boundary = np.zeros(n, bool)
    on_boundary[lo[boundary]] = True
    on_boundary[hi[boundary]] = True
    loops = _components(n, lo[boundary], hi[boundary], on_boundary)
    components = _components(n, lo, hi, used)

    fans, same_dir = vertex_fans(faces, eid, counts, n)
    if m:
        nonmanifold_vertices = int(np.count_nonzero(fans[used] > 1))
        oriented = len(_unique_sorted(pair_keys(src, dst, max(n, 1)))) == len(src)
    else:
        nonmanifold_vertices, oriented = 0, True

    n_nonmanifold_edges = int(np.count_nonzero(counts > 2))
    euler = n_used - n_edges + m
    genus = None
    if n_nonmanifold_edges == 0 and nonmanifold_vertices == 0 and oriented and repeated == 0:
        g2 = 2 * components - euler - loops
        genus = g2 // 2 if g2 % 2 == 0 and g2 >= 0 else None
    return {
        "vertices": n,
        "faces": m,
        "edges": int(n_edges),
        "boundary_edges": int(np.count_nonzero(boundary)),
        "nonmanifold_edges": n_nonmanifold_edges,
        "boundary_loops": loops,
        "components": components,
        "euler": int(euler),
        "genus": None if genus is None else int(genus),
        "edge_manifold": n_nonmanifold_edges == 0,
        "vertex_manifold": nonmanifold_vertices == 0,
        "nonmanifold_vertices": nonmanifold_vertices,
        "oriented": bool(oriented),
        "orientation_errors": int(np.count_nonzero(same_dir)),
        "closed": bool(m > 0 and not boundary.any()),
        "watertight": bool(m > 0 and np.all(counts == 2)),
        "unreferenced_vertices": int(n - n_used),
        "degenerate_faces": repeated,
        "duplicate_faces": _duplicates(faces, n),
    }
