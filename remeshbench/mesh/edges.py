"""Edges and half-edges of a triangle list, as integer keys: the one place they are built.

Conventions used by every caller (metrics, datasets, methods):

- half-edge ``h = 3 f + k`` runs from ``faces[f, k]`` to ``faces[f, (k + 1) % 3]``; corner
  ``3 f + k`` is ``faces[f, k]`` (a half-edge and the corner at its start share an index);
- an ordered pair ``(a, b)`` of vertex indices is the int64 key ``a * base + b`` with ``base``
  larger than every index (:func:`pair_keys`); an undirected edge is the key of ``(min, max)``;
- :func:`unique_edges` lists undirected edges in lexicographic order of ``(lo, hi)``, so the key
  base never shows in a result.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["pair_keys", "halfedges", "unique_edges", "edge_ids", "halfedge_twins",
           "glued_pairs", "fan_labels", "next_corner"]


def pair_keys(a, b, base: int):
    """(k,) int64 keys ``a * base + b`` of index pairs; ``base`` must exceed every index."""
    return np.asarray(a, dtype=np.int64) * int(base) + np.asarray(b, dtype=np.int64)


def halfedges(faces):
    """``(src, dst)``, each (3m,) int64: start and end vertex of every half-edge ``3 f + k``."""
    faces = np.asarray(faces, dtype=np.int64)
    return faces.reshape(-1), faces[:, [1, 2, 0]].reshape(-1)


def _base(faces) -> int:
    return int(faces.max()) + 1 if faces.size else 1


def unique_edges(faces):
    """Undirected edges of a triangle list.

    Parameters
    ----------
    faces : (m, 3) int

    Returns
    -------
    edges : (e, 2) int64
        Sorted vertex pairs ``(lo, hi)``, one row per distinct edge, in lexicographic order.
    face_edge : (m, 3) int64
        Row of ``edges`` of half-edge ``3 f + k`` (the face's edge ``(f[k], f[(k + 1) % 3])``).
    counts : (e,) int64
        Number of half-edges (faces) of each edge.
    """
    faces = np.asarray(faces, dtype=np.int64)
    src, dst = halfedges(faces)
    n = _base(faces)
    keys, inverse, counts = np.unique(pair_keys(np.minimum(src, dst), np.maximum(src, dst), n),
                                      return_inverse=True, return_counts=True)
    edges = np.stack([keys // n, keys % n], axis=1)
    return edges, inverse.reshape(-1, 3), counts


def edge_ids(faces):
    """``(eid, counts)``: the undirected edge of every half-edge (3m,) and the half-edge count of
    each edge (e,) -- :func:`unique_edges` flattened, for half-edge arithmetic."""
    _, face_edge, counts = unique_edges(faces)
    return face_edge.reshape(-1), counts


def halfedge_twins(faces, n_vertices: int, *, return_sorted_keys: bool = False):
    """(3m,) int64: a half-edge running the other way on the same edge, -1 where there is none.

    Where several half-edges qualify (a non-manifold or inconsistently oriented edge) one of them
    is returned, always the same for the same input. With ``return_sorted_keys`` also the sorted
    :func:`pair_keys` of the directed half-edges, built on the way (an edge lookup by
    ``np.searchsorted`` then needs no second sort).
    """
    src, dst = halfedges(faces)
    key = pair_keys(src, dst, n_vertices)
    order = np.argsort(key)
    sorted_keys = key[order]
    reverse = pair_keys(dst, src, n_vertices)
    pos = np.minimum(np.searchsorted(sorted_keys, reverse), max(len(key) - 1, 0))
    found = sorted_keys[pos] == reverse if len(key) else np.zeros(0, bool)
    twins = np.where(found, order[pos], -1)
    return (twins, sorted_keys) if return_sorted_keys else twins


def glued_pairs(eid, glue):
    """Pairs of half-edges ``(h1, h2)`` of the same edge, consecutive in half-edge order, both
    allowed by ``glue`` (3m,) bool. With ``glue = counts[eid] == 2`` (only two-face edges glue)
    each manifold edge gives exactly its pair."""
    order = np.argsort(eid, kind="stable")
    e = eid[order]
    same = e[1:] == e[:-1]
    h1, h2 = order[:-1][same], order[1:][same]
    ok = glue[h1] & glue[h2]
    return h1[ok], h2[ok]


def next_corner(corner):
    """Corner ``3 f + (k + 1) % 3`` of corner (or half-edge) ``3 f + k``: the half-edge's end."""
    return corner - corner % 3 + (corner % 3 + 1) % 3


def fan_labels(faces, h1, h2):
    """Fan (wedge component) label of every corner ``3 f + k`` when half-edge pairs (h1, h2) glue.

    Gluing half-edges h1 (a -> b) and h2 (of the same undirected edge) joins the corners at ``a``
    of both faces and the corners at ``b`` of both faces. A vertex whose corners carry more than
    one label has more than one fan (it is not vertex-manifold).
    """
    m = len(faces)
    src = np.asarray(faces, dtype=np.int64).reshape(-1)
    # the corner of h2's face at h1's start vertex is h2's start corner if h2 runs the same way,
    # else its end corner
    same_dir = src[h1] == src[h2]
    a = np.concatenate([h1, next_corner(h1)])
    b = np.concatenate([np.where(same_dir, h2, next_corner(h2)),
                        np.where(same_dir, next_corner(h2), h2)])
    graph = coo_matrix((np.ones(len(a), np.int8), (a, b)), shape=(3 * m, 3 * m))
    return connected_components(graph, directed=False)[1]
