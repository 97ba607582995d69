"""The preparation stage: make a cleaned dataset mesh manifold, coherently oriented, without specks.

Applied once per dataset entry (``MeshEntry.load(repair=True)``, the default of every suite), the
same for every method, and recorded in the mesh's meta under ``"preparation"``. Holes are never
filled and no existing vertex moves: a remesher must handle boundaries, and the geometry it is measured
against stays the file's.

What :func:`repair` does, in order, each step only where the mesh needs it:

1. **Non-manifold edges and vertices are cut.** Every corner (face, vertex) belongs to a *fan*: the
   corners of that vertex connected through edges shared by exactly two faces. A vertex with more
   than one fan is split into one vertex per fan (copies appended after the existing vertices, the
   first fan keeps the index; a copy moves 1 % of the way to its fan's mean face centroid, so that
   a consumer merging duplicate vertices, as our remesher does, cannot pinch it again). An edge of three or more faces glues nothing, so its sheets come
   apart into separate boundaries; a flap hanging off a surface detaches, the surface itself stays
   closed where it was (its two faces stay joined through their fans). An edge still shared by more
   than two faces after the split (all its faces in one fan at both ends, rare) loses the faces
   beyond its first two (by face index), counted in ``faces_removed_nonmanifold``.
2. **Orientation is made coherent** per component: a breadth-first spanning tree of the faces over
   two-face edges fixes which faces to flip; each component keeps the orientation of the majority
   of its faces (ties: that of its first face), so a consistently oriented file is never flipped.
   Edges where the tree's choice disagrees (a non-orientable, Moebius-like piece) are cut like a
   non-manifold edge (``orientation_cuts``).
3. **Small components are dropped**: fewer than ``max(min_component_faces, min_component_fraction
   x faces)`` faces (scan specks; a remesher asked for 10k vertices cannot represent them).
4. Unreferenced vertices are dropped (the surviving ones keep their order).

A mesh that needs none of it is returned as the very same arrays (bit-identical).

Why our own numpy code rather than pymeshlab's or pymeshfix's filters: measured in
docs/datasets.md (section "Preparation"): it keeps every face (pymeshlab's non-manifold-edge repair
deletes faces and opens holes; pymeshfix's cleaning moves vertices and fills holes), is
deterministic and dependency-free, and runs in ~0.1 s on 100k faces.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from ..errors import TopologyError
from ..mesh.cleaning import clean, count_phrases
from ..mesh.edges import edge_ids, fan_labels, glued_pairs, halfedges
from ..mesh.portable_math import norm_rows
from ..mesh.topology import summary
from .checksums import array_sha256

__all__ = ["RepairReport", "repair", "PREPARE_VERSION", "DEFAULT_REPAIR_OPTIONS"]

# Bump when the output of ``repair`` changes for some input: it is part of the prepared-mesh cache
# key (remeshbench.datasets.prepared_cache), so stale cached meshes are never reused.
# 3: non-manifold vertices counted by two-face fans (mesh.topology).
# 4: the zero-area test and max_split_offset summed in a fixed order (mesh.portable_math), not by
# einsum / linalg.norm (a face within an ulp of the threshold could go the other way; none of the
# 151 real meshes installed here is within 10^13 of it).
PREPARE_VERSION = 4

DEFAULT_REPAIR_OPTIONS = {"min_component_faces": 20, "min_component_fraction": 0.001, "split_offset": 0.01}


@dataclass
class RepairReport:
    """What :func:`repair` did (counts), JSON-ready through :meth:`to_dict`."""

    nonmanifold_edges_in: int = 0
    nonmanifold_vertices_in: int = 0
    vertices_split: int = 0  # vertex copies added to separate fans
    max_split_offset: float = 0.0  # largest distance a copy was moved (absolute units)
    faces_removed_nonmanifold: int = 0
    orientation_cuts: int = 0
    faces_flipped: int = 0
    components_dropped: int = 0
    faces_dropped_small_components: int = 0
    vertices_dropped: int = 0  # unreferenced after the drops
    vertices_in: int = 0
    faces_in: int = 0
    vertices_out: int = 0
    faces_out: int = 0
    min_component_faces: int = 0
    min_component_fraction: float = 0.0

    @property
    def changed(self) -> bool:
        return bool(self.vertices_split or self.faces_removed_nonmanifold or self.faces_flipped
                    or self.faces_dropped_small_components or self.vertices_dropped)

    def to_dict(self) -> dict:
        return {**asdict(self), "changed": self.changed}

    def summary(self) -> str:
        if not self.changed:
            return "nothing to repair"
        return count_phrases(
            (self.nonmanifold_edges_in, "{} non-manifold edges cut"),
            (self.nonmanifold_vertices_in, "{} non-manifold vertices"),
            (self.vertices_split, "{} vertices split"),
            (self.faces_removed_nonmanifold, "{} faces removed on non-manifold edges"),
            (self.orientation_cuts, "{} edges cut to orient"),
            (self.faces_flipped, "{} faces flipped"),
            (self.components_dropped,
             f"{{}} small components dropped ({self.faces_dropped_small_components} faces)"),
        )


def _split_fans(V, F, labels, offset):
    """One vertex per (vertex, fan); the fan with the lowest corner keeps the index, others append.

    A copy is moved by ``offset`` times the distance from the vertex to the mean centroid of its
    fan's faces, towards it (into its own fan): copies at the very same position would be merged
    back (and the mesh pinched again) by any consumer that merges duplicate vertices -- our own
    remesher's input cleaning does.

    Returns
    -------
    vertices : (n + k, 3), faces : (m, 3), k : int, moved : float
        ``moved`` is the largest distance a copy was moved.
    """
    n = len(V)
    src = F.reshape(-1)
    corner = np.arange(len(src))
    order = np.lexsort((corner, labels, src))  # by vertex, then fan, then corner
    s, lab = src[order], labels[order]
    new_pair = np.ones(len(s), bool)
    new_pair[1:] = (s[1:] != s[:-1]) | (lab[1:] != lab[:-1])
    pair_of = np.cumsum(new_pair) - 1  # pair index of every sorted corner
    p_vertex, p_first = s[new_pair], order[new_pair]  # each (vertex, fan): vertex, lowest corner
    # rank the fans of one vertex by their lowest corner: rank 0 keeps the vertex's index
    porder = np.lexsort((p_first, p_vertex))
    rank = np.empty(len(p_vertex), np.int64)
    vs = p_vertex[porder]
    starts = np.ones(len(vs), bool)
    starts[1:] = vs[1:] != vs[:-1]
    group_start = np.maximum.accumulate(np.where(starts, np.arange(len(vs)), 0))
    rank[porder] = np.arange(len(vs)) - group_start
    extra = rank > 0
    if not extra.any():
        return V, F, 0, 0.0
    extra_pairs = porder[extra[porder]]  # in (vertex, lowest corner) order
    target = p_vertex.copy()
    target[extra_pairs] = n + np.arange(len(extra_pairs))
    new_src = np.empty(len(src), np.int64)
    new_src[order] = target[pair_of]
    # the mean centroid of each copy's fan
    centroid = V[F].mean(axis=1)[order // 3]  # per sorted corner: its face's centroid
    sums = np.zeros((len(p_vertex), 3))
    np.add.at(sums, pair_of, centroid)
    counts = np.bincount(pair_of, minlength=len(p_vertex))
    base = V[p_vertex[extra_pairs]]
    step = offset * (sums[extra_pairs] / counts[extra_pairs, None] - base)
    V2 = np.concatenate([V, base + step])
    return V2, new_src.reshape(-1, 3), len(extra_pairs), float(norm_rows(step).max())


def _orientation(F, h1, h2, m):
    """Faces to flip (m,) bool so every glued pair agrees, and the glued pairs that still disagree."""
    src, _ = halfedges(F)
    f1, f2 = h1 // 3, h2 // 3
    rel = (src[h1] == src[h2]).astype(np.int8)  # 1: same direction = inconsistent pair
    # one BFS over all components: a virtual root (node m) joined to the first face of each
    ncomp, comp = connected_components(
        coo_matrix((np.ones(len(f1), np.int8), (f1, f2)), shape=(m, m)), directed=False)
    first = np.full(ncomp, m, np.int64)
    np.minimum.at(first, comp, np.arange(m))
    rows = np.concatenate([f1, f2, np.full(ncomp, m)])
    cols = np.concatenate([f2, f1, first])
    g = coo_matrix((np.ones(len(rows), np.int8), (rows, cols)), shape=(m + 1, m + 1)).tocsr()
    _, pred = breadth_first_order(g, m, directed=True, return_predecessors=True)
    parent = pred[:m].astype(np.int64)
    # relation of every face to its BFS parent (looked up among the glued pairs)
    key = np.minimum(f1, f2).astype(np.int64) * (m + 1) + np.maximum(f1, f2)
    k_order = np.argsort(key, kind="stable")
    acc = np.zeros(m, np.int8)
    child = np.flatnonzero(parent != m)
    if len(child):
        pk = np.minimum(parent[child], child) * (m + 1) + np.maximum(parent[child], child)
        acc[child] = rel[k_order[np.searchsorted(key[k_order], pk)]]
    # XOR along the path to the component's first face, by pointer jumping (log depth rounds)
    p = np.where(parent == m, np.arange(m), parent)
    while True:
        acc = acc ^ acc[p]  # acc of a root is 0, so a face already pointing at it keeps its value
        p_next = p[p]
        if (p_next == p).all():
            break
        p = p_next
    flip = acc.astype(bool)
    # each component keeps the orientation of the majority of its faces; a tie keeps its first
    # face's (whose flip is 0)
    n_flip = np.bincount(comp, weights=flip, minlength=ncomp)
    invert = 2 * n_flip > np.bincount(comp, minlength=ncomp)
    flip = flip ^ invert[comp]
    bad = (flip[f1] ^ flip[f2]) != rel.astype(bool)
    return flip, bad


def repair(vertices, faces, *, min_component_faces: int = 20, min_component_fraction: float = 0.001,
           split_offset: float = 0.01, max_rounds: int = 8, topology=None):
    """Cut non-manifold edges and vertices, orient coherently, drop small components.

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
        A cleaned mesh (:func:`~remeshbench.mesh.cleaning.clean`: no degenerate or duplicate
        faces).
    min_component_faces : int
        Components with fewer faces are dropped...
    min_component_fraction : float
        ... and so are those with fewer than this fraction of all faces.
    split_offset : float
        A vertex copy made by a split moves this fraction of the way from the vertex to the mean
        centroid of its own fan's faces (so that it is not merged back with its twin; 0.01 is
        ~0.003 edge lengths, far below any distance the metrics can resolve).
    max_rounds : int
        Bound on the cut / split / orient rounds (two suffice on every mesh measured).
    topology : dict, optional
        :func:`~remeshbench.mesh.topology.summary` of the input, when already known.

    Returns
    -------
    vertices : (n', 3) float64
        Copies of split vertices appended after the kept ones, each moved a tiny step into its own
        fan (``split_offset``; the largest step is ``report.max_split_offset``); no other vertex moves.
    faces : (m', 3) int64
    report : RepairReport

    Raises
    ------
    TopologyError
        The cut / split / orient rounds did not converge within ``max_rounds``.
    """
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    rep = RepairReport(vertices_in=len(V), faces_in=len(F), min_component_faces=int(min_component_faces),
                       min_component_fraction=float(min_component_fraction))  # fmt: skip
    if len(F) == 0:
        rep.vertices_out, rep.faces_out = len(V), 0
        return V, F, rep
    topo = topology if topology is not None else summary(V, F)
    rep.nonmanifold_edges_in = topo["nonmanifold_edges"]
    rep.nonmanifold_vertices_in = topo["nonmanifold_vertices"]
    threshold = max(int(min_component_faces), int(np.ceil(min_component_fraction * len(F))))
    needs_topology = not (topo["edge_manifold"] and topo["vertex_manifold"] and topo["oriented"])
    V0, F0 = V, F
    if needs_topology:
        V, F = _cut_split_orient(V.copy(), F.copy(), rep, split_offset, max_rounds)
    F = _drop_small_components(V, F, rep, threshold,
                               needs_topology or topo["components"] > 1)
    used = np.zeros(len(V), bool)
    used[F.reshape(-1)] = True
    if not used.all():
        rep.vertices_dropped = int((~used).sum())
        new_index = np.cumsum(used) - 1
        V, F = V[used], new_index[F]
    if not rep.changed:
        V, F = V0, F0  # nothing needed: the very same arrays
    rep.vertices_out, rep.faces_out = len(V), len(F)
    return V, F, rep


def _cut_split_orient(V, F, rep, split_offset, max_rounds):
    """Steps 1-2 of :func:`repair` (module docstring), in rounds until nothing is left to cut:
    edges of more than two faces are cut, vertices split into one per fan, faces beyond two on
    a still-shared edge removed, the orientation made coherent (a disagreeing pair cut). Counts
    go to ``rep``; returns the new arrays.

    Raises
    ------
    TopologyError
        The rounds did not converge within ``max_rounds``.
    """
    noglue = np.zeros(3 * len(F), bool)  # half-edges that may not be glued (cut)
    for _ in range(max_rounds):
        eid, counts = edge_ids(F)
        noglue |= counts[eid] > 2
        h1, h2 = glued_pairs(eid, ~noglue)
        V, F, added, moved = _split_fans(V, F, fan_labels(F, h1, h2), split_offset)
        rep.vertices_split += added
        rep.max_split_offset = max(rep.max_split_offset, moved)
        eid, counts = edge_ids(F)
        if (counts > 2).any():  # all faces of the edge in one fan at both ends: drop extras
            order = np.argsort(eid, kind="stable")
            e = eid[order]
            rank = np.arange(len(e)) - np.searchsorted(e, e)
            F, noglue = _drop_faces(F, noglue, order[(counts[e] > 2) & (rank >= 2)] // 3, rep)
            continue
        h1, h2 = glued_pairs(eid, np.ones(3 * len(F), bool))
        flip, bad = _orientation(F, h1, h2, len(F))
        if bad.any():
            # pairs already cut but still shared (one fan at both ends): remove a face of each
            recut = noglue[h1[bad]] | noglue[h2[bad]]
            if recut.any():
                F, noglue = _drop_faces(F, noglue, np.maximum(h1[bad][recut], h2[bad][recut]) // 3,
                                        rep)
                continue
            rep.orientation_cuts += int(bad.sum())
            noglue[h1[bad]] = True
            noglue[h2[bad]] = True
            continue
        if flip.any():
            F[flip] = F[flip][:, [0, 2, 1]]
            rep.faces_flipped = int(flip.sum())
            # corners permuted: half-edge flags no longer line up, but nothing is left to cut
        return V, F
    # never seen on a real mesh; say so rather than hand on a half-repaired mesh
    raise TopologyError(f"repair did not converge in {max_rounds} rounds "
                        f"({rep.vertices_split} vertices split so far)")  # fmt: skip


def _drop_faces(F, noglue, faces, rep):
    """``F`` and its half-edge flags without ``faces`` (counted as removed on non-manifold
    edges)."""
    drop = np.unique(faces)
    keep = np.ones(len(F), bool)
    keep[drop] = False
    rep.faces_removed_nonmanifold += int(len(drop))
    return F[keep], noglue.reshape(-1, 3)[keep].reshape(-1)


def _drop_small_components(V, F, rep, threshold, check: bool):
    """Step 3 of :func:`repair`: faces of components with fewer than ``threshold`` faces (faces
    sharing a vertex are connected: after the split, an edge or a fan), unless that is every
    face; ``check`` False (a mesh of one component, nothing cut) skips the search."""
    m, n = len(F), len(V)
    small = np.zeros(m, bool)
    if check:
        a = np.repeat(np.arange(m), 3)
        g = coo_matrix((np.ones(3 * m, np.int8), (a, m + F.reshape(-1))), shape=(m + n, m + n))
        _, lab = connected_components(g, directed=False)
        size = np.bincount(lab[:m], minlength=m + n)
        small = size[lab[:m]] < threshold
    if small.any() and not small.all():  # never drop everything: a tiny mesh stays as it is
        rep.components_dropped = int(len(np.unique(lab[:m][small])))
        rep.faces_dropped_small_components = int(small.sum())
        F = F[~small]
    return F


# The remesher drops faces whose doubled area is at most this times their longest edge squared
# (remeshbench.mesh.checks.clean_mesh); the preparation drops the same ones first, so every
# method gets the same faces and the remesher's own cleaning has nothing left to do.
ZERO_AREA_EPS = 1e-14


def prepare(vertices, faces, *, repair_mesh: bool = True, repair_options=None, clean_options=None,
            raw_topology=None):
    """The whole preparation stage of one dataset mesh: cleaning, then (``repair_mesh``) repair.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        As read from the file.
    repair_mesh : bool
        False: today's strict cleaning only (duplicate vertices merged, degenerate and duplicate
        faces and unreferenced vertices dropped; zero-area faces kept), nothing repaired.
        True: zero-area faces are dropped as well (:data:`ZERO_AREA_EPS`), then :func:`repair`.
    repair_options : dict, optional
        Keyword arguments of :func:`repair` (default :data:`DEFAULT_REPAIR_OPTIONS`).
    clean_options : dict, optional
        Keyword arguments of :func:`~remeshbench.mesh.cleaning.clean`.
    raw_topology : dict, optional
        Topology summary of the input arrays, if known (reused when cleaning changes nothing).

    Returns
    -------
    vertices : (n', 3) float64
    faces : (m', 3) int64
    cleaning : CleanReport
    preparation : dict
        ``repair`` (bool), ``version``, ``options``, ``steps`` (:meth:`RepairReport.to_dict`, or
        None without repair), ``summary``, ``sha256_before`` (arrays as read), ``sha256_after``
        (what the methods get), ``topology_after`` (:func:`~remeshbench.mesh.topology.summary`).
    """
    V0 = np.asarray(vertices, dtype=np.float64)
    F0 = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    copts = dict(clean_options or {})
    if repair_mesh:
        copts.setdefault("drop_zero_area", True)
        copts.setdefault("zero_area_eps", ZERO_AREA_EPS)
    V, F, cleaning = clean(V0, F0, **copts)
    known = raw_topology if (raw_topology is not None and not cleaning.changed) else None
    ropts = {**DEFAULT_REPAIR_OPTIONS, **(repair_options or {})}
    steps = None
    if repair_mesh:
        known = known if known is not None else summary(V, F)
        V, F, rep = repair(V, F, **ropts, topology=known)
        steps = rep.to_dict()
        if rep.changed:
            known = None
    topo = known if known is not None else summary(V, F)
    sha_before, sha_after = array_sha256(V0, F0), array_sha256(V, F)
    if repair_mesh:
        what = "; ".join(s for s in (cleaning.summary() if cleaning.changed else "", rep.summary()
                                     if rep.changed else "") if s) or "nothing to do"
    else:
        what = "strict (repair=False): cleaning only" + (f" ({cleaning.summary()})" if cleaning.changed else "")
    preparation = {
        "repair": bool(repair_mesh),
        "version": PREPARE_VERSION,
        "options": {"clean": copts, **({"repair": ropts} if repair_mesh else {})},
        "steps": steps,
        "summary": what,
        "sha256_before": sha_before,
        "sha256_after": sha_after,
        "topology_after": topo,
    }
    return V, F, cleaning, preparation
