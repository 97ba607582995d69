"""Explicit, recorded cleaning of a triangle mesh: duplicate vertices merged, degenerate and
duplicate faces and unreferenced vertices dropped.

``clean`` never changes its inputs and never touches a file; what it changed is in the returned
:class:`CleanReport`, stored with every loaded dataset mesh. The datasets' preparation stage and
the remesher's input check (:func:`remeshbench.mesh.checks.clean_mesh`) both clean through it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from .portable_math import dot_rows

__all__ = ["clean", "CleanReport"]


@dataclass
class CleanReport:
    """What :func:`clean` did. ``vertex_map[i]`` is the new index of input vertex ``i`` (-1: dropped)."""

    merged_vertices: int = 0
    degenerate_faces: int = 0
    duplicate_faces: int = 0
    zero_area_faces_dropped: int = 0
    unreferenced_vertices: int = 0
    vertices_in: int = 0
    faces_in: int = 0
    vertices_out: int = 0
    faces_out: int = 0
    merge_tolerance: float = 0.0
    vertex_map: np.ndarray = field(default=None, repr=False)

    @property
    def changed(self) -> bool:
        return (self.vertices_in, self.faces_in) != (self.vertices_out, self.faces_out)

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("vertex_map")
        d["changed"] = self.changed
        return d

    def summary(self) -> str:
        if not self.changed:
            return "unchanged"
        return count_phrases(
            (self.merged_vertices, "{} duplicate vertices merged"),
            (self.degenerate_faces, "{} degenerate faces dropped"),
            (self.duplicate_faces, "{} duplicate faces dropped"),
            (self.zero_area_faces_dropped, "{} zero-area faces dropped"),
            (self.unreferenced_vertices, "{} unreferenced vertices dropped"),
        )


def count_phrases(*pairs) -> str:
    """``"3 faces flipped, 2 vertices split"`` from (count, "{} template") pairs; zero counts left out."""
    return ", ".join(template.format(n) for n, template in pairs if n)


def clean(vertices, faces, *, merge_tolerance: float = 0.0, drop_zero_area: bool = False,
          zero_area_eps: float = 0.0):
    """Merge duplicate vertices, drop degenerate and duplicate faces and unreferenced vertices.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    merge_tolerance : float
        Vertices closer than this (absolute units, compared on a grid of this size) are merged;
        0 merges only bit-identical coordinates (the default: no geometry is moved).
    drop_zero_area : bool
        Also drop faces with three distinct but collinear corners (area exactly 0). Off by default:
        CAD meshes legitimately contain slivers and dropping them opens holes.
    zero_area_eps : float
        With ``drop_zero_area``: a face counts as zero-area when twice its area is at most
        ``zero_area_eps`` times its longest edge squared (scale-free; 0 = exactly zero). The
        remesher's input check uses 1e-14 (:func:`remeshbench.mesh.checks.clean_mesh`).

    Returns
    -------
    vertices : (n', 3) float64
    faces : (m', 3) int64
        Surviving vertices and faces keep their relative order (first occurrence wins).
    report : CleanReport
    """
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    rep = CleanReport(vertices_in=len(V), faces_in=len(F), merge_tolerance=float(merge_tolerance))

    # 1. merge duplicate vertices, keeping the first occurrence and the original order
    key = V if merge_tolerance <= 0 else np.round(V / merge_tolerance)
    rep_of = _first_of_equal_rows(key)  # representative (first) input index of every vertex
    rep.merged_vertices = int((rep_of != np.arange(len(V))).sum())
    if rep.merged_vertices and len(F):
        F = rep_of[F]

    # 2. degenerate faces (a repeated corner)
    deg = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    rep.degenerate_faces = int(deg.sum())
    F = F[~deg]
    if drop_zero_area and len(F):
        p0, p1, p2 = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
        u, w, x = p1 - p0, p2 - p0, p2 - p1
        c = np.stack([u[:, 1] * w[:, 2] - u[:, 2] * w[:, 1], u[:, 2] * w[:, 0] - u[:, 0] * w[:, 2],
                      u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]], axis=1)  # faster than np.cross
        sq = lambda a: dot_rows(a, a)  # noqa: E731  (not einsum: its summation order is its own)
        edge2 = np.maximum(np.maximum(sq(u), sq(w)), sq(x))
        zero = sq(c) <= (zero_area_eps * edge2) ** 2
        rep.zero_area_faces_dropped = int(zero.sum())
        F = F[~zero]

    # 3. duplicate faces (same three vertices in any order); keep the first
    if len(F):
        S = np.sort(F, axis=1)
        n = len(V) + 1
        if n < 2_000_000:  # one int64 key per face: a 1-D sort instead of a row sort
            key = (S[:, 0] * n + S[:, 1]) * n + S[:, 2]
            order = np.argsort(key, kind="stable")
            repeat = key[order][1:] == key[order][:-1]
        else:
            order = np.lexsort(S.T[::-1])
            repeat = (S[order][1:] == S[order][:-1]).all(axis=1)
        if repeat.any():  # stable order: the first face of a run of equal ones is kept
            dup = np.zeros(len(F), bool)
            dup[order[1:][repeat]] = True
            rep.duplicate_faces = int(dup.sum())
            F = F[~dup]

    # 4. unreferenced vertices (includes the merged-away duplicates)
    used = np.zeros(len(V), bool)
    used[F.reshape(-1)] = True
    rep.unreferenced_vertices = int(len(V) - used.sum() - rep.merged_vertices)
    new_index = np.full(len(V), -1, np.int64)
    new_index[used] = np.arange(int(used.sum()))
    if used.all():  # the common case: nothing to renumber
        V_out, F_out = V, F
    else:
        V_out, F_out = V[used], new_index[F]
    rep.vertex_map = new_index[rep_of] if len(V) else new_index
    rep.vertices_out, rep.faces_out = len(V_out), len(F_out)
    return V_out, F_out, rep


def _first_of_equal_rows(key: np.ndarray) -> np.ndarray:
    """For each row, the index of the first row equal to it (sort-based; stable, so the smallest)."""
    n = len(key)
    if n == 0:
        return np.zeros(0, np.int64)
    xs = np.sort(key[:, 0])  # equal rows share their first column: one float sort rules most out
    if not (xs[1:] == xs[:-1]).any():
        return np.arange(n, dtype=np.int64)
    order = np.lexsort(key.T[::-1])  # stable: equal rows keep their input order
    srt = key[order]
    start = np.ones(n, bool)
    start[1:] = np.any(srt[1:] != srt[:-1], axis=1)
    group = np.cumsum(start) - 1
    first_in_group = order[np.flatnonzero(start)]
    rep = np.empty(n, np.int64)
    rep[order] = first_in_group[group]
    return rep
