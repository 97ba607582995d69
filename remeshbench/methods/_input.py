"""Validation and cleaning of triangle-mesh input at the boundary of the C++ core.

Validation raises :class:`~remeshbench.errors.InvalidInputError` naming the problem and where
(which face, which vertex); cleaning is explicit and returns a report of what it changed, so that
nothing is silently altered. Manifoldness is checked afterwards by the core (it needs the
halfedge structure) and raises :class:`~remeshbench.errors.TopologyError`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError

__all__ = ["validate_mesh", "clean_mesh"]

_INT32_MAX = np.iinfo(np.int32).max


def _first(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


def validate_mesh(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """Check shapes, dtypes, finiteness and index range; return contiguous core arrays.

    Parameters
    ----------
    vertices : (n, 3) float
        Vertex positions; any real dtype.
    faces : (m, 3) int
        Triangle vertex indices; any integer dtype (or integral floats).

    Returns
    -------
    vertices : (n, 3) float64, C-contiguous
    faces : (m, 3) int32, C-contiguous

    Raises
    ------
    InvalidInputError
        Empty mesh, wrong shape (including polygons), non-finite coordinates, non-integer,
        negative or out-of-range indices, too many vertices for 32-bit indices.
    """
    try:
        v = np.asarray(vertices)
    except Exception as exc:  # ragged nested lists and the like
        raise InvalidInputError(f"vertices cannot be read as an array: {exc}") from None
    try:
        f = np.asarray(faces)
    except Exception as exc:
        raise InvalidInputError(
            f"faces cannot be read as an array ({exc}); polygons of mixed sizes must be "
            "triangulated first") from None
    if v.dtype == object or f.dtype == object:
        raise InvalidInputError("vertices and faces must be numeric arrays (got ragged/object "
                                "data; polygons of mixed sizes must be triangulated first)")
    if v.size == 0 or v.shape[0] == 0:
        raise InvalidInputError("empty mesh: no vertices")
    if v.ndim != 2 or v.shape[1] != 3:
        raise InvalidInputError(f"vertices must have shape (n, 3), got {v.shape}")
    if f.size == 0:
        raise InvalidInputError("empty mesh: no faces")
    if f.ndim != 2 or f.shape[1] != 3:
        hint = "; polygons must be triangulated first" if f.ndim == 2 and f.shape[1] > 3 else ""
        raise InvalidInputError(f"faces must have shape (m, 3) (triangles), got {f.shape}{hint}")
    if not np.issubdtype(v.dtype, np.number) or np.issubdtype(v.dtype, np.complexfloating):
        raise InvalidInputError(f"vertices must be real numbers, got dtype {v.dtype}")
    v = np.ascontiguousarray(v, dtype=np.float64)
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        i = _first(bad)
        raise InvalidInputError(
            f"{int(bad.sum())} vertices have NaN or infinite coordinates (first: vertex {i} = "
            f"{v[i].tolist()})")
    if np.issubdtype(f.dtype, np.floating):
        if not np.isfinite(f).all() or not (f == np.round(f)).all():
            raise InvalidInputError("face indices must be integers (got non-integral values)")
    elif not np.issubdtype(f.dtype, np.integer) or f.dtype == np.bool_:
        raise InvalidInputError(f"face indices must be integers, got dtype {f.dtype}")
    n = v.shape[0]
    if n > _INT32_MAX:
        raise InvalidInputError(f"{n} vertices exceed the core's 32-bit index range")
    fi = f.astype(np.int64)
    neg = (fi < 0).any(axis=1)
    if neg.any():
        i = _first(neg)
        raise InvalidInputError(f"face {i} has a negative vertex index: {fi[i].tolist()}")
    big = (fi >= n).any(axis=1)
    if big.any():
        i = _first(big)
        raise InvalidInputError(
            f"face {i} has vertex index {int(fi[i].max())} out of range for {n} vertices")
    return v, np.ascontiguousarray(fi, dtype=np.int32)


def clean_mesh(vertices: np.ndarray, faces: np.ndarray, *, area_eps: float = 1e-14):
    """Merge duplicate vertices, drop degenerate and duplicate faces and unreferenced vertices.

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int32
        As returned by :func:`validate_mesh`.
    area_eps : float
        A face is zero-area when twice its area is at most ``area_eps`` times its longest edge
        squared (scale-free: a sliver that is merely thin is kept).

    Returns
    -------
    vertices : (n', 3) float64
    faces : (m', 3) int32
    report : dict
        ``duplicate_vertices``, ``repeated_index_faces``, ``zero_area_faces``,
        ``duplicate_faces``, ``unreferenced_vertices`` (counts), and ``vertex_map`` : (n,) int64,
        the cleaned index of every input vertex (-1 if dropped).

    Raises
    ------
    InvalidInputError
        When no face survives cleaning (all degenerate).
    """
    n_in, m_in = len(vertices), len(faces)
    rank = _first_occurrence_ranks(vertices)
    merged_v = vertices if rank is None else _merged(vertices, rank)
    f = faces if rank is None else rank[faces]
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
    p0, p1, p2 = merged_v[f[:, 0]], merged_v[f[:, 1]], merged_v[f[:, 2]]
    u, w, x = p1 - p0, p2 - p0, p2 - p1
    cross2 = _sqnorm(_cross(u, w))
    edge2 = np.maximum(np.maximum(_sqnorm(u), _sqnorm(w)), _sqnorm(x))
    zero_area = ~repeated & (cross2 <= (area_eps * edge2) ** 2)
    keep = ~repeated & ~zero_area
    f = f[keep] if not keep.all() else f
    # duplicate faces: the same vertex set, whatever the order or orientation; keep the first
    dup_mask = _repeated_rows(np.sort(f, axis=1), len(merged_v))
    f = f[~dup_mask] if dup_mask.any() else f
    if len(f) == 0:
        raise InvalidInputError(f"all {m_in} faces are degenerate (repeated vertices or zero area)")
    used = np.zeros(len(merged_v), bool)
    used[f.ravel()] = True
    remap = np.full(len(merged_v), -1, np.int64)
    remap[used] = np.arange(int(used.sum()))
    if rank is None:
        rank = np.arange(n_in)
    report = {
        "duplicate_vertices": int(n_in - len(merged_v)),
        "repeated_index_faces": int(repeated.sum()),
        "zero_area_faces": int(zero_area.sum()),
        "duplicate_faces": int(dup_mask.sum()),
        "unreferenced_vertices": int((~used).sum()),
        "vertex_map": remap[rank],
    }
    if used.all():  # the common case: nothing to renumber
        return np.ascontiguousarray(merged_v), np.ascontiguousarray(f, dtype=np.int32), report
    return (np.ascontiguousarray(merged_v[used]), np.ascontiguousarray(remap[f], dtype=np.int32),
            report)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # explicit components: several times faster than np.cross on (m, 3) arrays
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


def _sqnorm(a: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, a)


def _first_occurrence_ranks(vertices: np.ndarray):
    """For exact duplicate rows: the merged index of every vertex, numbered in order of first
    occurrence (so a mesh without duplicates keeps its order). None when there are none."""
    # exact duplicates share x: look for equal x first (one float sort), full sort only if any
    xs = np.sort(vertices[:, 0])
    if not (xs[1:] == xs[:-1]).any():
        return None
    order = np.lexsort(vertices.T[::-1])
    sorted_v = vertices[order]
    same = (sorted_v[1:] == sorted_v[:-1]).all(axis=1)
    if not same.any():
        return None
    group = np.concatenate([[0], np.cumsum(~same)])  # group id per sorted position
    first = np.full(group[-1] + 1, len(vertices), dtype=np.int64)
    np.minimum.at(first, group, order)               # first input index of each group
    group_of = np.empty(len(vertices), dtype=np.int64)
    group_of[order] = group
    rank_of_group = np.empty_like(first)
    rank_of_group[np.argsort(first, kind="stable")] = np.arange(len(first))
    return rank_of_group[group_of]


def _merged(vertices: np.ndarray, rank: np.ndarray) -> np.ndarray:
    out = np.empty((int(rank.max()) + 1, 3), dtype=vertices.dtype)
    out[rank[::-1]] = vertices[::-1]  # reversed, so the first occurrence is written last
    return out


def _repeated_rows(rows: np.ndarray, n: int) -> np.ndarray:
    """Mask of rows (m, 3) int that repeat an earlier row."""
    if len(rows) == 0:
        return np.zeros(0, bool)
    if n < 2_000_000:  # n**3 fits in int64: one integer key per row, a fast 1-D sort
        r = rows.astype(np.int64)
        keys = (r[:, 0] * n + r[:, 1]) * n + r[:, 2]
        order = np.argsort(keys, kind="stable")
        sk = keys[order]
    else:
        order = np.lexsort(rows.T[::-1])
        sk = rows[order]
    repeat = np.zeros(len(rows), bool)
    same = sk[1:] == sk[:-1] if sk.ndim == 1 else (sk[1:] == sk[:-1]).all(axis=1)
    repeat[order[1:][same]] = True  # stable order: the earlier row of a run is kept
    return repeat


def cleaning_changed(report: dict) -> bool:
    """True when :func:`clean_mesh` changed anything."""
    return any(v for k, v in report.items() if k != "vertex_map")
