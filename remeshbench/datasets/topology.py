"""A small numpy topology summary of a triangle mesh (the datasets layer's own; see ``summary``).

Definitions (so every number is reproducible):

- ``edges``: unique undirected edges; ``boundary_edges`` have one face, ``nonmanifold_edges`` more
  than two.
- ``boundary_loops``: connected components of the graph formed by the boundary edges (for a
  manifold mesh exactly its boundary loops; two loops pinched at one vertex count as one).
- ``components``: connected components of the faces (sharing a vertex connects); vertices used by
  no face are counted in ``unreferenced_vertices``, not as components.
- ``euler`` = V - E + F over referenced vertices; ``genus`` = (2 C - euler - B) / 2, reported only
  when the mesh is edge- and vertex-manifold and consistently oriented (else None), summed over
  components.
- ``vertex_manifold``: every referenced vertex has a single fan of faces (faces around it connected
  through edges incident to it); ``nonmanifold_vertices`` counts the others.
- ``oriented``: no directed edge is used twice (adjacent faces agree on orientation).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["summary", "edge_face_counts", "fan_labels", "halfedges", "edge_ids", "glued_pairs"]


def _n_components(n, a, b):
    if n == 0:
        return 0, np.zeros(0, np.int64)
    g = coo_matrix((np.ones(len(a), np.int8), (a, b)), shape=(n, n))
    return connected_components(g, directed=False)


def _unique_sorted(keys, return_counts=False):
    """Sort-based unique of a 1-D int array (numpy's hash-based unique is far slower on big meshes)."""
    s = np.sort(keys, kind="stable")
    first = np.ones(len(s), bool)
    first[1:] = s[1:] != s[:-1]
    if not return_counts:
        return s[first]
    starts = np.flatnonzero(first)
    return s[starts], np.diff(np.append(starts, len(s)))


def _unique_pairs(a, b, return_counts=False):
    """Unique integer pairs via one int64 key ``a * base + b`` (much faster than ``axis=0``)."""
    base = int(max(a.max(initial=0), b.max(initial=0))) + 1
    return _unique_sorted(a.astype(np.int64) * base + b, return_counts), base


def edge_face_counts(faces: np.ndarray):
    """Unique undirected edges (e, 2) and how many faces use each (e,)."""
    F = np.asarray(faces, dtype=np.int64)
    he = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    (keys, counts), base = _unique_pairs(he.min(axis=1), he.max(axis=1), return_counts=True)
    return np.stack([keys // base, keys % base], axis=1), counts


def summary(vertices: np.ndarray, faces: np.ndarray) -> dict:
    """Topology of a triangle mesh.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Returns
    -------
    dict
        ``vertices, faces, edges, boundary_edges, nonmanifold_edges, boundary_loops, components,
        euler, genus (int or None), edge_manifold, vertex_manifold, nonmanifold_vertices, oriented,
        closed, unreferenced_vertices, degenerate_faces, duplicate_faces`` (see module docstring).
    """
    V = np.asarray(vertices)
    F = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    n, m = len(V), len(F)
    used = np.zeros(n, bool)
    used[F.reshape(-1)] = True
    n_used = int(used.sum())
    degenerate = int(np.count_nonzero((F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])))
    if m:
        S = np.sort(F, axis=1)
        key = (S[:, 0] * (n + 1) + S[:, 1]) * (n + 1) + S[:, 2] if n < 2_000_000 else None
        duplicate = m - (len(_unique_sorted(key)) if key is not None else len(np.unique(S, axis=0)))
    else:
        duplicate = 0

    edges, ecount = edge_face_counts(F) if m else (np.zeros((0, 2), np.int64), np.zeros(0, np.int64))
    bnd = edges[ecount == 1]
    n_nonman_e = int(np.count_nonzero(ecount > 2))

    # boundary loops: components of the boundary-edge graph (counted over its own vertices)
    if len(bnd):
        bv, inv = np.unique(bnd.reshape(-1), return_inverse=True)
        inv = inv.reshape(-1, 2)
        loops, _ = _n_components(len(bv), inv[:, 0], inv[:, 1])
    else:
        loops = 0

    # face components through shared vertices
    if m:
        a = np.repeat(np.arange(m), 3)
        comps, _ = _n_components(m + n, a, m + F.reshape(-1))
        comps -= n - n_used  # unreferenced vertices are singleton components of their own
    else:
        comps = 0

    # directed-edge reuse = inconsistent orientation (or a duplicate face)
    he = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]) if m else np.zeros((0, 2), np.int64)
    oriented = bool(m == 0 or len(_unique_pairs(he[:, 0], he[:, 1])[0]) == len(he))

    nonman_v = _nonmanifold_vertices(F, n, used) if m else 0

    euler = n_used - len(edges) + m
    manifold = n_nonman_e == 0 and nonman_v == 0
    genus = None
    if manifold and oriented and degenerate == 0:
        g2 = 2 * comps - euler - loops
        genus = g2 // 2 if g2 % 2 == 0 and g2 >= 0 else None
    return {
        "vertices": n,
        "faces": m,
        "edges": int(len(edges)),
        "boundary_edges": int(len(bnd)),
        "nonmanifold_edges": n_nonman_e,
        "boundary_loops": int(loops),
        "components": int(comps),
        "euler": int(euler),
        "genus": None if genus is None else int(genus),
        "edge_manifold": n_nonman_e == 0,
        "vertex_manifold": nonman_v == 0,
        "nonmanifold_vertices": int(nonman_v),
        "oriented": oriented,
        "closed": len(bnd) == 0 and m > 0,
        "unreferenced_vertices": int(n - n_used),
        "degenerate_faces": degenerate,
        "duplicate_faces": int(duplicate),
    }


def halfedges(F):
    """Start and end vertex of every half-edge ``h = 3 f + k`` (``F[f, k] -> F[f, (k+1) % 3]``)."""
    return F.reshape(-1), F[:, [1, 2, 0]].reshape(-1)


def edge_ids(src, dst):
    """Undirected edge id of every half-edge (3m,) and the number of half-edges of each edge."""
    lo, hi = np.minimum(src, dst), np.maximum(src, dst)
    base = int(hi.max(initial=0)) + 1
    _, inv, counts = np.unique(lo * base + hi, return_inverse=True, return_counts=True)
    return inv.reshape(-1), counts


def glued_pairs(eid, glue):
    """Pairs of half-edges (h1, h2) of edges that have exactly two half-edges, both gluable."""
    order = np.argsort(eid, kind="stable")
    e = eid[order]
    same = e[1:] == e[:-1]
    h1, h2 = order[:-1][same], order[1:][same]
    ok = glue[h1] & glue[h2]
    return h1[ok], h2[ok]


def fan_labels(F, h1, h2):
    """Fan (wedge component) label of every corner ``3 f + k`` when half-edge pairs (h1, h2) glue.

    Gluing half-edges h1 (a -> b) and h2 (of the same undirected edge) joins the corners at ``a`` of
    both faces and the corners at ``b`` of both faces.
    """
    m = len(F)
    src = F.reshape(-1)
    end_corner = lambda h: (h // 3) * 3 + (h % 3 + 1) % 3  # noqa: E731  corner at the end vertex
    # the corner of h2's face at h1's start vertex is h2's start corner if h2 runs the same way,
    # else its end corner
    same_dir = src[h1] == src[h2]
    a1, b1 = h1, end_corner(h1)
    a2 = np.where(same_dir, h2, end_corner(h2))
    b2 = np.where(same_dir, end_corner(h2), h2)
    rows, cols = np.concatenate([a1, b1]), np.concatenate([a2, b2])
    g = coo_matrix((np.ones(len(rows), np.int8), (rows, cols)), shape=(3 * m, 3 * m))
    return connected_components(g, directed=False)[1]


def _nonmanifold_vertices(F: np.ndarray, n: int, used: np.ndarray) -> int:
    """Vertices whose incident faces form more than one fan (:func:`fan_labels`, every pair of
    half-edges of an edge glued, so a non-manifold edge joins all its faces' corners)."""
    src, dst = halfedges(F)
    eid, _ = edge_ids(src, dst)
    labels = fan_labels(F, *glued_pairs(eid, np.ones(len(src), bool)))
    keys, base = _unique_pairs(src, labels)
    fans = np.bincount(keys // base, minlength=n)
    return int(np.count_nonzero(fans[used] > 1))
