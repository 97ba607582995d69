"""Shared machinery of our point-relaxation remeshers (``cvt-lloyd``, ``particle``).

Both methods move N sites over the input surface and then triangulate them by the dual of their
restricted Voronoi cells. This module holds what they share (docs/cvt-particle.md):

- :class:`Domain`: the cleaned input, a refined copy of it (1-to-4 midpoint subdivision until it
  has ``samples_per_site`` vertices per site; its vertices are the dense samples, weighted by
  their barycentric area), an open3d closest-point structure on the input, the boundary loops,
  an optional per-vertex sizing field and the sites' initial placement;
- :func:`Domain.project`: closest points (and face normals) on the input surface;
- :func:`Domain.triangulate`: the dual triangulation. The refined mesh's vertices are labelled
  with their nearest site along the mesh's edge graph (multi-source Dijkstra, so a cell cannot
  jump across a thin part), boundary vertices with the nearest boundary site along their loop;
  every refined face whose three vertices carry three distinct labels is a place where three
  cells meet and gives one dual triangle, oriented as that face (so as the input's normals).
  Triangles of the same three sites are summed with their orientation sign (a folded pair
  cancels, a repeated one is kept once); what still breaks manifoldness (the combinatorics of
  near-four-cell junctions, cells that are not disks) is cut out and the hole re-triangulated.
  Every step is counted in the returned info.

Boundaries: sites on boundary loops are placed at equal (sizing-weighted) arc length along the
loop and held fixed, so the dual's boundary edges follow the input's boundary.
"""

from __future__ import annotations

import math
import time

import numpy as np
import open3d as o3d
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from .._json import jsonable
from ..errors import InvalidInputError
from ..mesh.edges import halfedge_twins, halfedges, pair_keys, unique_edges
from ..mesh.geometry import triangle_quality, vertex_areas
from .base import Method, RemeshOutput
from .csf import check_input, csf_field

__all__ = ["Domain", "DualMethod", "start", "subdivide", "boundary_loops", "prepare_input",
           "check_target", "delaunay_flips"]


def check_target(target_vertices, n_input: int) -> int:
    """The site count for ``target_vertices`` (default: as many as the input has vertices)."""
    if target_vertices is None:
        return int(n_input)
    if (not isinstance(target_vertices, (int, np.integer)) or isinstance(target_vertices, bool)
            or target_vertices < 8):
        raise InvalidInputError(f"target_vertices must be an integer >= 8, got {target_vertices!r}")
    return int(target_vertices)


def prepare_input(vertices, faces, *, adaptive: bool, field_params: dict | None = None):
    """Validate and clean the input (as our engine does); with ``adaptive`` also compute the CSF
    sizing field.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    lengths : (n,) float64 or None
        Target edge length per cleaned vertex (``csf_field``'s ``target_length``).
    info : dict
        ``cleaning`` counts, ``field`` summary when adaptive, ``seconds``.
    """
    timings: dict[str, float] = {}
    info: dict = {}
    if adaptive:
        t = time.perf_counter()
        field = csf_field(vertices, faces, **(field_params or {}))
        timings["field"] = time.perf_counter() - t
        v, f = field["vertices"], field["faces"]
        report = field["cleaning"]
        lengths = np.asarray(field["target_length"], dtype=np.float64)
        info["field"] = {key: field[key] for key in ("iterations", "converged", "class_counts",
                                                     "mean_edge")}
    else:
        v, f, report = check_input(vertices, faces, timings)
        lengths = None
    info["cleaning"] = {key: val for key, val in report.items() if key != "vertex_map"}
    info["seconds"] = timings
    return (np.ascontiguousarray(v, dtype=np.float64), np.ascontiguousarray(f, dtype=np.int64),
            lengths, info)


def start(vertices, faces, *, target_vertices, adaptive, field_params, samples_per_site, seed,
          iterations):
    """The common start of both methods: check ``iterations``, prepare the input (with the
    sizing field when ``adaptive``), choose N and build the :class:`Domain`.

    Returns
    -------
    domain : Domain
    info : dict
        ``cleaning``, ``field`` (adaptive), ``seconds`` (stages so far).
    t_total : float
        ``time.perf_counter()`` at the start.
    """
    if not isinstance(iterations, (int, np.integer)) or iterations < 0:
        raise InvalidInputError(f"iterations must be a non-negative integer, got {iterations!r}")
    t_total = time.perf_counter()
    v, f, lengths, info = prepare_input(vertices, faces, adaptive=adaptive,
                                        field_params=field_params)
    n = check_target(target_vertices, len(v))
    dom = Domain(v, f, n, lengths=lengths, samples_per_site=samples_per_site, seed=seed)
    info["seconds"].update(dom.seconds)
    return dom, info, t_total


def subdivide(vertices, faces, values=None):
    """One 1-to-4 midpoint subdivision (orientation kept).

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    values : (n,) float64, optional
        A per-vertex field, interpolated linearly onto the new vertices.

    Returns
    -------
    vertices : (n + e, 3) float64
    faces : (4 m, 3) int64
    values : (n + e,) float64 or None
    """
    n = len(vertices)
    edges, face_edge, _ = unique_edges(faces)
    a, b = edges[:, 0], edges[:, 1]
    mid = n + face_edge  # midpoints of edges (0,1), (1,2), (2,0)
    v = np.concatenate([vertices, 0.5 * (vertices[a] + vertices[b])])
    f0, f1, f2 = faces[:, 0], faces[:, 1], faces[:, 2]
    m01, m12, m20 = mid[:, 0], mid[:, 1], mid[:, 2]
    f = np.concatenate([np.stack([f0, m01, m20], 1), np.stack([m01, f1, m12], 1),
                        np.stack([m20, m12, f2], 1), np.stack([m01, m12, m20], 1)])
    if values is not None:
        values = np.concatenate([values, 0.5 * (values[a] + values[b])])
    return v, f, values


def boundary_loops(faces, edges=None):
    """Ordered boundary loops (each a (k,) int64 array of vertex indices, in the direction of the
    faces' half-edges).

    ``edges``: :func:`remeshbench.mesh.edges.unique_edges` of ``faces``, when already known.

    Raises
    ------
    InvalidInputError
        A boundary vertex with more than one outgoing boundary edge (not vertex-manifold).
    """
    _, face_edge, counts = unique_edges(faces) if edges is None else edges
    src, dst = halfedges(faces)
    one_face = counts[face_edge.reshape(-1)] == 1
    bnd = np.stack([src[one_face], dst[one_face]], axis=1)
    if len(bnd) == 0:
        return []
    if len(np.unique(bnd[:, 0])) != len(bnd):
        raise InvalidInputError("a boundary vertex has two outgoing boundary edges "
                                "(non-manifold boundary)")
    nxt = dict(zip(bnd[:, 0].tolist(), bnd[:, 1].tolist()))
    loops, seen = [], set()
    for start in bnd[:, 0].tolist():  # O(boundary vertices) walk; boundaries are short
        if start in seen:
            continue
        loop, cur = [], start
        while cur not in seen:
            seen.add(cur)
            loop.append(cur)
            cur = nxt[cur]
        loops.append(np.asarray(loop, dtype=np.int64))
    return loops


def _coarse(v_, f_, spacing0):
    """Whether faces whose longest edge exceeds ``spacing0`` cover more than 1 % of the area.

    Per coordinate instead of np.linalg.norm / np.cross on (m, 3, 3) gathers: the same
    arithmetic in the same order (squares summed x, y, z; the cross product's components as
    np.cross forms them), so the same bits as the norms of (m, 3, 3) gathers (tested), in less
    time."""
    p0, p1, p2 = v_[f_[:, 0]], v_[f_[:, 1]], v_[f_[:, 2]]
    longest = None
    for d in (p1 - p0, p2 - p1, p0 - p2):  # the edges of t[:, [1, 2, 0]] - t
        sq = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
        longest = sq if longest is None else np.maximum(longest, sq)
    longest = np.sqrt(longest)
    u, w = p1 - p0, p2 - p0
    c0 = u[:, 1] * w[:, 2] - u[:, 2] * w[:, 1]
    c1 = u[:, 2] * w[:, 0] - u[:, 0] * w[:, 2]
    c2 = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    area = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
    return area[longest > spacing0].sum() > 0.01 * area.sum()


class Domain:
    """The surface the sites live on (see the module docstring).

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
        The cleaned input.
    n_sites : int
        Number of sites N (the output's vertex count).
    lengths : (n,) float64, optional
        Target edge length per input vertex (adaptive methods); None is uniform.
    samples_per_site : float
        Subdivide the input until it has at least this many vertices per site.
    max_samples : int
        Never subdivide beyond this many refined vertices.
    seed : int
        Seed of the initial site placement.
    """

    def __init__(self, vertices, faces, n_sites, *, lengths=None, samples_per_site=16.0,
                 max_samples=3_000_000, seed=0):
        if not samples_per_site > 0:
            raise InvalidInputError(f"samples_per_site must be positive, got {samples_per_site}")
        self.seconds: dict[str, float] = {}
        self.vertices, self.faces = vertices, faces
        self.lengths = lengths  # (n,) sizing on the input's vertices, or None
        self.n_sites = int(n_sites)
        self.rng = np.random.default_rng(seed)
        self._pick_p = None  # random_points' probabilities, once known

        t = time.perf_counter()
        self.scene = o3d.t.geometry.RaycastingScene()
        self.scene.add_triangles(o3d.core.Tensor(np.asarray(vertices, np.float32)),
                                 o3d.core.Tensor(np.asarray(faces, np.uint32)))
        tri = vertices[faces]
        nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        self.face_normals = nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
        self.seconds["closest_point_structure"] = time.perf_counter() - t

        t = time.perf_counter()
        rv, rf, rh = vertices, faces, lengths
        self.subdivisions = 0
        self.levels = [(rv, rf, rh)]  # every refinement level, coarsest first
        # the site spacing of a uniform distribution: faces whose longest edge exceeds it may
        # cover at most 1 % of the area, or whole cells can miss samples (CAD caps made of a
        # few large fans); slivers, long but of little area, do not count
        self._level_areas = {0: vertex_areas(rv, rf)}  # vertex areas per level, once known
        spacing0 = math.sqrt(2.0 * self._level_areas[0].sum() / (math.sqrt(3.0) * n_sites))

        def coarse(v_, f_):
            return _coarse(v_, f_, spacing0)

        # the size cap first: at the last level it spares the (costly, side-effect free) test
        while (len(rv) + 3 * len(rf) // 2 <= max_samples
               and (len(rv) < samples_per_site * n_sites or coarse(rv, rf))):
            rv, rf, rh = subdivide(rv, rf, rh)
            self.levels.append((rv, rf, rh))
            self.subdivisions += 1
        self.rv, self.rf, self.rh = rv, rf, rh
        if self.subdivisions not in self._level_areas:
            self._level_areas[self.subdivisions] = vertex_areas(rv, rf)
        self.area_weights = self._level_areas[self.subdivisions]
        self.area = float(self.area_weights.sum())
        if not self.area > 0:
            raise InvalidInputError("the input has zero surface area")
        self.seconds["refine"] = time.perf_counter() - t

        # sizing: spacing(x) = scale * h(x), scale chosen so that N equilateral triangles' worth
        # of vertices (2 / (sqrt3 spacing^2) per unit area) fill the area
        inv_h2 = np.ones(len(rv)) if rh is None else 1.0 / rh**2
        density_sum = float((self.area_weights * inv_h2).sum())
        self.scale = math.sqrt(2.0 / math.sqrt(3.0) * density_sum / n_sites)
        self.spacing = self.scale * (np.ones(len(rv)) if rh is None else rh)  # (M,) per sample
        self.number_density = inv_h2  # sites per unit area, up to a constant

        t = time.perf_counter()
        edges = unique_edges(rf)
        self.edges = edges[0]  # (E, 2) unique edges of the refined mesh
        self.loops = boundary_loops(rf, edges)
        self._place_boundary_sites()
        self.seconds["boundary"] = time.perf_counter() - t

    # ----------------------------------------------------------------------------- placement
    def _place_boundary_sites(self):
        """Sites at equal sizing-weighted arc length on every boundary loop; the 1D nearest
        boundary site of every boundary vertex (its label in the dual)."""
        pos, vert_ids, vert_lab = [], [], []
        count = 0
        for loop in self.loops:
            p = self.rv[loop]
            q = np.roll(p, -1, axis=0)
            seg = np.linalg.norm(q - p, axis=1)
            s = self.spacing[loop]
            w = seg / (0.5 * (s + np.roll(s, -1)))  # arc length in units of the local spacing
            total = float(w.sum())
            k = max(3, int(round(total)))
            cum = np.concatenate([[0.0], np.cumsum(w)])
            t = (np.arange(k) + 0.5) * total / k
            i = np.clip(np.searchsorted(cum, t, side="right") - 1, 0, len(loop) - 1)
            frac = ((t - cum[i]) / np.maximum(w[i], 1e-300))[:, None]
            pos.append(p[i] * (1 - frac) + q[i] * frac)
            vert_ids.append(loop)
            vert_lab.append(count + np.minimum((cum[:-1] * k / total).astype(np.int64), k - 1))
            count += k
        self.n_boundary = count
        if count >= self.n_sites - 3:
            raise InvalidInputError(
                f"{self.n_sites} vertices are too few for this mesh's boundary ({count} boundary "
                "vertices at the target spacing); ask for more")
        self._inward = None
        self.boundary_sites = np.concatenate(pos) if pos else np.zeros((0, 3))
        self.boundary_vertices = np.concatenate(vert_ids) if vert_ids else np.zeros(0, np.int64)
        self.boundary_labels = np.concatenate(vert_lab) if vert_lab else np.zeros(0, np.int64)

    def keep_off_boundary(self, points, spacing, margin: float = 0.4):
        """Push interior sites closer than ``margin`` x ``spacing`` to the boundary back inside
        (then onto the surface): a site sliding onto the boundary between two boundary sites would
        make a flat dual triangle with them.

        Parameters
        ----------
        points : (k, 3) float64
            Interior sites on the surface.
        spacing : float or (k,) float64
            Target spacing at each site.

        Returns
        -------
        points : (k, 3) float64
        pushed : int
            How many sites were moved.
        """
        if not self.loops:
            return points, 0
        if self._inward is None:
            b = self.boundary_vertices
            nxt = np.concatenate([np.roll(loop, -1) for loop in self.loops])
            prv = np.concatenate([np.roll(loop, 1) for loop in self.loops])
            _, nrm = self.project(self.rv[b])
            # the faces lie left of their boundary half-edges: normal x direction points inside
            inward = np.cross(nrm, self.rv[nxt] - self.rv[prv])
            inward /= np.maximum(np.linalg.norm(inward, axis=1, keepdims=True), 1e-300)
            self._inward = (cKDTree(self.rv[b]), self.rv[b], inward)
        tree, bpos, inward = self._inward
        _, i = tree.query(points)
        depth = np.einsum("ij,ij->i", points - bpos[i], inward[i])
        lack = margin * np.broadcast_to(spacing, depth.shape) - depth
        close = lack > 0
        if not close.any():
            return points, 0
        points = points.copy()
        moved, _ = self.project(points[close] + lack[close, None] * inward[i[close]])
        points[close] = moved
        return points, int(close.sum())

    def samples(self, per_site: float):
        """The coarsest refinement level with at least ``per_site`` vertices per site (the finest
        when none has): vertices (k, 3), their area weights (k,) and sizing (k,) or None."""
        for level, (lv, lf, lh) in enumerate(self.levels):
            if len(lv) >= per_site * self.n_sites:
                break
        if level not in self._level_areas:
            self._level_areas[level] = vertex_areas(lv, lf)
        return lv, self._level_areas[level], lh

    def random_points(self, k: int):
        """(k, 3) distinct interior refined vertices drawn with probability proportional to
        area x number density (from the domain's seeded generator)."""
        if self._pick_p is None:  # the same every call (a reseeding step asks many times)
            p = self.area_weights * self.number_density
            p[self.boundary_vertices] = 0.0
            self._pick_p = p / p.sum()
            self._pick_p.setflags(write=False)
        pick = self.rng.choice(len(self.rv), size=k, replace=False, p=self._pick_p)
        return self.rv[np.sort(pick)]

    def initial_sites(self):
        """(N, 3) sites: the fixed boundary sites first, then N - n_boundary
        :meth:`random_points`."""
        return np.concatenate([self.boundary_sites,
                               self.random_points(self.n_sites - self.n_boundary)])

    # ---------------------------------------------------------------------------- projection
    def project(self, points, *, with_lengths: bool = False):
        """Closest points on the input surface and the unit normals of the faces hit.

        Parameters
        ----------
        points : (k, 3) float64
        with_lengths : bool
            Also return the sizing field (target length, linear on the input's faces) there.

        Returns
        -------
        closest : (k, 3) float64
        normals : (k, 3) float64
        lengths : (k,) float64, only with ``with_lengths`` (ones when uniform)
        """
        res = self.scene.compute_closest_points(o3d.core.Tensor(np.asarray(points, np.float32)))
        closest = res["points"].numpy().astype(np.float64)
        prim = res["primitive_ids"].numpy().astype(np.int64)
        if not with_lengths:
            return closest, self.face_normals[prim]
        if self.lengths is None:
            return closest, self.face_normals[prim], np.ones(len(closest))
        uv = res["primitive_uvs"].numpy().astype(np.float64)
        h = self.lengths[self.faces[prim]]
        lengths = (1 - uv[:, 0] - uv[:, 1]) * h[:, 0] + uv[:, 0] * h[:, 1] + uv[:, 1] * h[:, 2]
        return closest, self.face_normals[prim], lengths

    # --------------------------------------------------------------------------- triangulate
    def label(self, sites, *, mode: str = "connected"):
        """(M,) nearest site of every refined vertex; boundary vertices always get their 1D
        nearest boundary site.

        ``mode``: ``"euclidean"`` (kd-tree); ``"connected"`` (default: kd-tree, then every piece of
        a cell but the one holding the site -- a cell that jumped across a thin part, or was cut
        by the boundary labels -- is handed to the neighbouring cells); ``"graph"``
        (multi-source Dijkstra along the edges, slower, the same connectivity guarantee).
        """
        m, s = len(self.rv), len(sites)
        if mode == "graph":
            a, b = self.edges[:, 0], self.edges[:, 1]
            w = np.linalg.norm(self.rv[a] - self.rv[b], axis=1)
            # each site is a virtual node joined to its 4 nearest refined vertices by their
            # true distance, so nearby sites never collide on one source vertex
            d, near = cKDTree(self.rv).query(sites, k=min(4, m))
            src = np.repeat(np.arange(m, m + s), near.shape[1])
            rows = np.concatenate([a, b, src])
            cols = np.concatenate([b, a, near.ravel()])
            vals = np.concatenate([w, w, d.ravel()]) + 1e-300  # zero weights would be dropped
            g = coo_matrix((vals, (rows, cols)), shape=(m + s, m + s)).tocsr()
            _, _, origin = dijkstra(g, directed=True, indices=np.arange(m, m + s),
                                    min_only=True, return_predecessors=True)
            origin = origin[:m]
            _, lab = cKDTree(sites).query(self.rv)
            lab = np.where(origin >= 0, origin - m, lab)  # a component without a site: kd label
        elif mode in ("euclidean", "connected"):
            _, lab = cKDTree(sites).query(self.rv)
        else:
            raise InvalidInputError(f"unknown labelling {mode!r}; choose connected, euclidean "
                                    "or graph")
        lab = np.asarray(lab, dtype=np.int64)
        lab[self.boundary_vertices] = self.boundary_labels
        if mode == "connected":
            _, anchors = cKDTree(self.rv).query(sites)
            lab = _connect_cells(lab, self.edges, m, keep=self.boundary_vertices,
                                 anchors=np.asarray(anchors, dtype=np.int64))
        return lab

    def triangulate(self, sites, *, flips: bool = True, labelling: str = "connected"):
        """Dual triangulation of the sites' restricted Voronoi cells.

        Parameters
        ----------
        sites : (N, 3) float64
            On the surface; the first ``n_boundary`` are the boundary sites.
        flips : bool
            Finish with :func:`delaunay_flips`.
        labelling : {"connected", "euclidean", "graph"}
            See :meth:`label`.

        Returns
        -------
        vertices : (N', 3) float64
            The sites that are a corner of some dual triangle (N' <= N).
        faces : (F, 3) int64
        kept : (N',) int64
            Index of every output vertex among the sites.
        info : dict
            Counts of every clean-up step.
        """
        t = time.perf_counter()
        lab = self.label(sites, mode=labelling)
        t_label = time.perf_counter() - t
        t = time.perf_counter()
        tri, info = _dual_faces(self.rf, lab, len(sites))
        tri, fix = _repair(sites, tri, self.n_boundary)
        info.update(fix)
        used = np.zeros(len(sites), bool)
        used[tri.ravel()] = True
        remap = np.cumsum(used) - 1
        info["sites_dropped"] = int(len(sites) - used.sum())
        out_v, out_f = sites[used], remap[tri]
        info["seconds"] = {"label": t_label, "dual": time.perf_counter() - t}
        if flips:
            t = time.perf_counter()
            out_f, info["delaunay_flips"] = delaunay_flips(out_v, out_f)
            info["seconds"]["flips"] = time.perf_counter() - t
        return out_v, out_f, np.flatnonzero(used), info


def _connect_cells(lab, edges, m, keep=(), anchors=None, max_rounds=100):
    """Keep each label's main connected piece -- the one holding its site's nearest vertex
    (``anchors``, (N,) vertex per label), else its largest; hand the other pieces' vertices,
    layer by layer, to the label of a neighbouring vertex that is kept. Vertices in ``keep``
    (the boundary's, labelled along their loop) are never handed over."""
    a, b = edges[:, 0], edges[:, 1]
    same = lab[a] == lab[b]
    g = coo_matrix((np.ones(int(same.sum())), (a[same], b[same])), shape=(m, m))
    n_comp, comp = connected_components(g, directed=False)
    # the distinct (label, piece) pairs in lexicographic order, as int64 keys (a row-wise
    # np.unique(axis=0) sorts a structured view, several times slower, same result)
    keys, size = np.unique(lab * np.int64(n_comp) + comp, return_counts=True)
    pairs = np.stack([keys // n_comp, keys % n_comp], 1)
    if len(pairs) == np.count_nonzero(np.bincount(lab)):
        return lab  # every cell is one piece
    order = np.lexsort((-size, pairs[:, 0]))  # per label, the largest piece first
    first = np.ones(len(order), bool)
    first[1:] = pairs[order[1:], 0] != pairs[order[:-1], 0]
    main_comp = np.full(lab.max() + 1, -1)
    main_comp[pairs[order[first], 0]] = pairs[order[first], 1]
    if anchors is not None:  # a thin part's two sides can be equally large: the site decides
        own = np.flatnonzero(lab[anchors] == np.arange(len(anchors)))
        own = own[own < len(main_comp)]
        main_comp[own] = comp[anchors[own]]
    orphan = comp != main_comp[lab]
    orphan[keep] = False
    lab = lab.copy()
    for _ in range(max_rounds):
        if not orphan.any():
            break
        for x, y in ((a, b), (b, a)):
            give = orphan[x] & ~orphan[y]
            lab[x[give]] = lab[y[give]]
            orphan[x[give]] = False
    return lab


def _decode(keys, s):
    return np.stack([keys // (s * s), (keys // s) % s, keys % s], 1)


def _dual_faces(rf, lab, s):
    """Oriented dual triangles from the refined faces whose corners carry 3 distinct labels,
    summed per site triple with their orientation sign."""
    lab_f = lab[rf]
    junction = ((lab_f[:, 0] != lab_f[:, 1]) & (lab_f[:, 1] != lab_f[:, 2])
                & (lab_f[:, 0] != lab_f[:, 2]))
    t = lab_f[junction]
    r = np.argmin(t, axis=1)
    rolled = t[np.arange(len(t))[:, None], (r[:, None] + np.arange(3)) % 3]
    sign = np.where(rolled[:, 1] < rolled[:, 2], 1, -1)
    srt = np.sort(t, axis=1)
    keys, inv = np.unique((srt[:, 0] * s + srt[:, 1]) * s + srt[:, 2], return_inverse=True)
    net = np.bincount(inv, weights=sign, minlength=len(keys)).astype(np.int64)
    keep = net != 0
    abc = _decode(keys[keep], s)
    pos = net[keep] > 0
    tri = np.where(pos[:, None], abc, abc[:, [0, 2, 1]])
    info = {"junction_faces": int(junction.sum()), "dual_triangles": int(len(tri)),
            "cancelled_triples": int((~keep).sum()),
            "repeated_triples": int((np.abs(net) > 1).sum())}
    return tri.astype(np.int64), info


def _bad_faces(tri, n):
    """Faces on a non-manifold edge (> 2 faces, or two faces with the same direction)."""
    src, dst = halfedges(tri)
    _, inv_d, cnt_d = np.unique(pair_keys(src, dst, n), return_inverse=True, return_counts=True)
    _, face_edge, cnt_u = unique_edges(tri)
    bad_he = (cnt_d[inv_d] > 1) | (cnt_u[face_edge.reshape(-1)] > 2)
    return bad_he.reshape(-1, 3).any(axis=1)


def _nonmanifold_vertices(tri, n):
    """(n,) bool: vertices whose faces form more than one fan (corners joined through an edge
    the two faces traverse in opposite directions)."""
    centre = tri.ravel()
    corner = np.arange(len(centre))
    nxt = tri[:, [1, 2, 0]].ravel()
    prv = tri[:, [2, 0, 1]].ravel()
    # corner c (centre v, next w) and corner c' (centre v, prev w) are neighbours in v's fan
    k_out = pair_keys(centre, nxt, n)
    k_in = pair_keys(centre, prv, n)
    order = np.argsort(k_in)
    pos = np.searchsorted(k_in[order], k_out)
    pos = np.minimum(pos, len(order) - 1)
    match = k_in[order][pos] == k_out
    a, b = corner[match], order[pos[match]]
    g = coo_matrix((np.ones(len(a)), (a, b)), shape=(len(centre), len(centre)))
    _, comp = connected_components(g, directed=False)
    fans = np.unique(np.stack([centre, comp], 1), axis=0)[:, 0]
    return np.bincount(fans, minlength=n) > 1


def _repair(sites, tri, n_boundary, rounds=4):
    """Cut out the faces around non-manifold edges and vertices and re-triangulate the holes.

    A hole is a loop of half-edges without a twin whose vertices are not all boundary sites; it
    is filled by ear clipping, best-shaped ear first. Returns the faces and counts."""
    n = len(sites)
    info = {"repair_removed": 0, "repair_added": 0, "repair_rounds": 0, "repair_unfilled": 0}
    for _ in range(rounds):
        bad = _bad_faces(tri, n)
        nmv = _nonmanifold_vertices(tri, n)
        if nmv.any():
            bad |= nmv[tri].any(axis=1)
        if not bad.any():
            break
        info["repair_rounds"] += 1
        info["repair_removed"] += int(bad.sum())
        tri = tri[~bad]
        added, unfilled = _fill_holes(sites, tri, n_boundary)
        info["repair_added"] += len(added)
        info["repair_unfilled"] += unfilled
        if len(added):
            tri = np.concatenate([tri, added])
    return tri, info


def _fill_holes(sites, tri, n_boundary):
    """Ear-clip every loop of twinless half-edges that is not the input's boundary."""
    src, dst = halfedges(tri)
    twinless = halfedge_twins(tri, len(sites)) < 0
    open_he = np.stack([src[twinless], dst[twinless]], axis=1)
    # the hole is traversed against the open half-edges' direction, so new faces use the
    # reversed loop and get the orientation of the faces around them
    out: dict[int, list[int]] = {}
    for a, b in open_he.tolist():
        out.setdefault(b, []).append(a)
    # walk the open half-edges; revisiting a vertex closes a simple loop, so holes that touch
    # at a vertex (faces removed around two edges of one vertex) come out as separate loops
    loops, unfilled = [], 0
    for start in list(out):
        while out.get(start):
            stack = [start]
            while True:
                nexts = out.get(stack[-1])
                if not nexts:
                    unfilled += len(stack) > 1  # an open chain, not a loop
                    break
                nxt = nexts.pop()
                if nxt in stack:  # holes are short: a linear search is fine
                    i = stack.index(nxt)
                    loops.append(stack[i:])
                    del stack[i + 1:]
                    if len(stack) == 1 and not out.get(stack[0]):
                        break
                else:
                    stack.append(nxt)
    added = []
    for loop in loops:
        on_boundary = sum(v < n_boundary for v in loop)
        if on_boundary == len(loop):
            continue  # the input's own boundary
        if on_boundary or len(loop) < 3:
            unfilled += 1  # a hole merged with the input's boundary: filling would close it
            continue
        added.extend(_ear_clip(sites, loop))
    return np.asarray(added, dtype=np.int64).reshape(-1, 3), unfilled


def _ear_clip(sites, loop):
    """Triangulate a small closed polygon of surface points, best (Eq. 9 quality) ear first."""
    loop = list(loop)
    faces = []
    while len(loop) > 3:  # holes are a handful of vertices: the loop is short
        ring = np.asarray(loop)
        ears = np.stack([np.roll(ring, 1), ring, np.roll(ring, -1)], 1)
        best = int(np.argmax(triangle_quality(sites, ears)))
        faces.append(ears[best].tolist())
        del loop[best]
    faces.append(loop)
    return faces


def delaunay_flips(vertices, faces, *, max_rounds: int = 30, min_cos_dihedral: float = 0.5):
    """Flip edges whose two opposite angles sum to more than pi (Lawson flips on the surface).

    The dual of a Voronoi diagram built from samples gets the diagonal of a near-four-cell
    junction from the samples' noise; the restricted Delaunay triangulation, which the dual
    approximates, takes the Delaunay one. Flips are done in rounds of independent edges; an edge
    is flipped only when both endpoints keep enough faces (3 inside, 1 on a boundary), the new
    edge is not already there and the two faces are nearly coplanar (normals' cosine >=
    ``min_cos_dihedral``), so creases and topology are untouched.

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64

    Returns
    -------
    faces : (m, 3) int64
    flips : int
        Number of edges flipped.
    """
    f = faces.copy()
    n = len(vertices)
    total = 0
    for _ in range(max_rounds):
        a, b = halfedges(f)
        c = f[:, [2, 0, 1]].ravel()  # opposite corner of half-edge a -> b
        twin, sorted_keys = halfedge_twins(f, n, return_sorted_keys=True)
        h = np.flatnonzero((twin >= 0) & (a < b))
        if len(h) == 0:
            break
        h, t, excess, new_key = _flip_candidates(vertices, f, a, b, c, twin, h, min_cos_dihedral,
                                                 sorted_keys)
        if len(h) == 0:
            break
        h, t = _independent(h, t, excess, new_key, len(f))
        va, vb, vc, vd = a[h], b[h], c[h], c[t]
        f[h // 3] = np.stack([vc, va, vd], 1)
        f[t // 3] = np.stack([vd, vb, vc], 1)
        total += len(h)
    return f, total


def _has_key(sorted_keys, q):
    """(k,) bool: which keys q occur in the sorted (non-empty) array ``sorted_keys``."""
    pos = np.minimum(np.searchsorted(sorted_keys, q), len(sorted_keys) - 1)
    return sorted_keys[pos] == q


def _angle(p, q, r):
    """(k,) angle at p of the triangles p, q, r."""
    u, w = q - p, r - p
    cos = np.einsum("ij,ij->i", u, w) / np.maximum(
        np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1), 1e-300)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def _cosine(x, y):
    """(k,) cosine of the angle between rows of x and y."""
    return np.einsum("ij,ij->i", x, y) / np.maximum(
        np.linalg.norm(x, axis=1) * np.linalg.norm(y, axis=1), 1e-300)


def _flip_candidates(vertices, f, a, b, c, twin, h, min_cos_dihedral, sorted_keys=None):
    """The interior half-edges ``h`` (one per edge) whose flip :func:`delaunay_flips` allows:
    opposite angles summing to more than pi, both faces and both new faces nearly coplanar and
    facing the same way, both endpoints keeping enough faces, the new edge not already there.
    ``sorted_keys``: the sorted directed keys of (a, b) (from :func:`halfedge_twins`), or None.
    Returns ``(h, twin, excess angle, new edge key)`` of those."""
    n = len(vertices)
    t = twin[h]
    pa, pb, pc, pd = vertices[a[h]], vertices[b[h]], vertices[c[h]], vertices[c[t]]
    excess = _angle(pc, pa, pb) + _angle(pd, pa, pb) - math.pi
    cand = excess > 1e-9
    if not cand.any():
        return h[:0], t[:0], excess[:0], h[:0]
    h, t, excess = h[cand], t[cand], excess[cand]
    pa, pb, pc, pd = pa[cand], pb[cand], pc[cand], pd[cand]
    n1 = np.cross(pa - pc, pd - pc)  # new face (c, a, d)
    n2 = np.cross(pb - pd, pc - pd)  # new face (d, b, c)
    old1 = np.cross(pb - pa, pc - pa)
    old2 = np.cross(pa - pb, pd - pb)
    valence = np.bincount(f.ravel(), minlength=n)  # faces per vertex
    # a flip takes one face from a and b: interior ones keep >= 3, boundary ones >= 1
    least = np.full(n, 3)
    least[a[twin < 0]] = 1
    va, vb, vc, vd = a[h], b[h], c[h], c[t]
    new_key = pair_keys(np.minimum(vc, vd), np.maximum(vc, vd), n)
    if sorted_keys is None:
        sorted_keys = np.sort(pair_keys(a, b, n))
    # the edge c-d exists when a half-edge runs c -> d or d -> c (the same as np.isin of the
    # undirected keys, without sorting every edge again)
    exists = _has_key(sorted_keys, pair_keys(vc, vd, n)) | _has_key(sorted_keys,
                                                                   pair_keys(vd, vc, n))
    ok = ((_cosine(old1, old2) >= min_cos_dihedral) & (_cosine(n1, n2) >= min_cos_dihedral)
          & (_cosine(n1, old1 + old2) > 0) & (_cosine(n2, old1 + old2) > 0)
          & (valence[va] > least[va]) & (valence[vb] > least[vb]) & (vc != vd)
          & ~exists)
    return h[ok], t[ok], excess[ok], new_key[ok]


def _independent(h, t, excess, new_key, n_faces):
    """The candidates that flip this round: each the worst (largest excess) on both its faces,
    one per new edge."""
    rank = np.empty(len(h), np.int64)
    rank[np.argsort(-excess, kind="stable")] = np.arange(len(h))
    f1, f2 = h // 3, t // 3
    best = np.full(n_faces, len(h), np.int64)
    np.minimum.at(best, f1, rank)
    np.minimum.at(best, f2, rank)
    take = (best[f1] == rank) & (best[f2] == rank)
    _, first = np.unique(new_key[take], return_index=True)
    sel = np.flatnonzero(take)[first]
    return h[sel], t[sel]


class DualMethod(Method):
    """Adapter base of our point-relaxation remeshers: ``run(vertices, faces, *,
    target_vertices, adaptive, **params) -> (vertices, faces, info)`` with the subclass's
    ``adaptive`` flag and the adapter's parameters."""

    adaptive = False
    run = None  # staticmethod set by each subclass

    def remesh(self, vertices, faces, *, target_vertices=None) -> RemeshOutput:
        params = {"adaptive": self.adaptive, **self.params}
        v, f, info = type(self).run(vertices, faces, target_vertices=target_vertices, **params)
        return RemeshOutput(v, f, jsonable(info, nan_to_none=True))
