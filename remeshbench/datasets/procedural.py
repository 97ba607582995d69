"""Seeded procedural meshes at any requested size.

Every generator takes the number of vertices asked for and a seed, and returns
``(vertices, faces)`` with ``vertices : (n, 3) float64`` and ``faces : (m, 3) int64``, oriented
outward (counter-clockwise seen from outside), edge- and vertex-manifold, with no duplicate or
degenerate faces. The same ``(n_vertices, seed)`` gives bit-identical arrays, on every CPU: the
arithmetic from parameters to coordinates is numpy's ``+ - * / sqrt`` and the CPU-independent
elementary functions of :mod:`remeshbench.mesh.portable_math`, never BLAS (``@``, ``np.dot``,
``np.linalg``) nor numpy's or libm's ``sin`` / ``cos`` / ``exp`` / ``arctan2``, which give other
last bits on other CPUs (docs/datasets.md, "Procedural"). The vertex count is within 2 % of the
one asked for (exact for most shapes).

Shapes cover the cases a remesher meets:

- :func:`sphere`, :func:`torus`, :func:`torus_knot`: smooth closed surfaces of genus 0, 1, 1
  with irregular (seeded, jittered) vertex distributions, so the input is not already isotropic;
- :func:`genus3`: a three-hole plate from an implicit function (marching cubes), genus 3;
- :func:`open_patch`: a bumpy height field over a square, one boundary loop;
- :func:`cad_cylinder`, :func:`cad_box`, :func:`cad_gear`: triangulated the way CAD exporters do
  (fans and long strips of thin triangles, sharp creases), the paper's sub-remeshing case.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import ConvexHull

from ..errors import InvalidInputError
from ..mesh.portable_math import atan2, dot_rows, exp, norm_rows, sincos, uniform

__all__ = [
    "GENERATORS",
    "make",
    "sphere",
    "torus",
    "torus_knot",
    "genus3",
    "open_patch",
    "cad_cylinder",
    "cad_box",
    "cad_gear",
]


def _check_size(n_vertices: int, minimum: int) -> int:
    if not isinstance(n_vertices, (int, np.integer)) or isinstance(n_vertices, bool):
        raise InvalidInputError(f"n_vertices must be an integer, got {n_vertices!r}")
    if n_vertices < minimum:
        raise InvalidInputError(f"n_vertices must be at least {minimum}, got {n_vertices}")
    return int(n_vertices)


def _grid_faces(nu: int, nv: int, wrap_u: bool, wrap_v: bool, rng=None) -> np.ndarray:
    """Triangulate a (nu x nv) vertex grid, vertex (i, j) at index i * nv + j.

    Each quad is split along a diagonal chosen by ``rng`` (both diagonals when None alternate), so
    that the connectivity is irregular as in real meshes.
    """
    iu = np.arange(nu if wrap_u else nu - 1)
    jv = np.arange(nv if wrap_v else nv - 1)
    i, j = np.meshgrid(iu, jv, indexing="ij")
    i, j = i.ravel(), j.ravel()
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    if rng is None:
        flip = (i + j) % 2 == 1
    else:
        flip = rng.random(a.shape[0]) < 0.5
    t1 = np.where(flip[:, None], np.stack([a, b, d], 1), np.stack([a, b, c], 1))
    t2 = np.where(flip[:, None], np.stack([b, c, d], 1), np.stack([a, c, d], 1))
    return np.concatenate([t1, t2]).astype(np.int64)


def _grid_shape(n_vertices: int, aspect: float) -> tuple[int, int]:
    """(nu, nv) with nu / nv ~ aspect and nu * nv within a few vertices of n_vertices."""
    nv = max(3, int(round(math.sqrt(n_vertices / aspect))))
    nu = max(3, int(round(n_vertices / nv)))
    return nu, nv


def sphere(n_vertices: int = 5000, *, radius: float = 1.0, seed: int = 0):
    """Unit-ish sphere with exactly ``n_vertices`` jittered Fibonacci points (convex hull).

    Parameters
    ----------
    n_vertices : int
        Number of vertices (exact), at least 12.
    radius : float
        Sphere radius.
    seed : int
        Seed of the jitter and of a uniformly random rotation.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (2n - 4, 3) int64
    """
    n = _check_size(n_vertices, 12)
    rng = np.random.default_rng(seed)
    k = np.arange(n) + 0.5
    # jitter along the spiral by up to a third of the spacing: irregular but never coincident
    k = k + uniform(rng, -0.3, 0.3, n)
    z = 1.0 - 2.0 * np.clip(k, 0.0, n) / n
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    rho = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    sin_phi, cos_phi = sincos(phi)
    p = _rotate(np.stack([rho * cos_phi, rho * sin_phi, z], 1), _random_rotation(rng))
    p /= norm_rows(p)[:, None]
    faces = ConvexHull(p).simplices.astype(np.int64)
    faces = _orient_outward(p, faces)
    return p * radius, faces


def _random_rotation(rng) -> list[list[float]]:
    """A uniformly distributed rotation matrix (3 x 3 nested lists) from three uniform draws.

    Shoemake's unit quaternion (Graphics Gems III, "Uniform random rotations"): only sqrt, the
    portable sine and cosine and arithmetic, where a QR decomposition of a Gaussian matrix would
    go through LAPACK / BLAS and libm's exp and log (numpy's normal sampler).
    """
    u1, u2, u3 = rng.random(3)
    (s2, s3), (c2, c3) = sincos(np.array([2 * math.pi * u2, 2 * math.pi * u3]))
    a, b = math.sqrt(1.0 - u1), math.sqrt(u1)
    w, x, y, z = a * float(s2), a * float(c2), b * float(s3), b * float(c3)
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def _rotate(points: np.ndarray, matrix) -> np.ndarray:
    """``points @ matrix.T`` for (n, 3) points, summed in a fixed order (no BLAS)."""
    return np.stack([dot_rows(points, np.asarray(row)) for row in matrix], 1)


def _orient_outward(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """For star-shaped closed meshes around the origin: flip faces whose normal points inward."""
    tri = vertices[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    inward = dot_rows(normal, tri.mean(axis=1)) < 0
    faces = faces.copy()
    faces[inward] = faces[inward][:, ::-1]
    return faces


def torus(n_vertices: int = 5000, *, major: float = 1.0, minor: float = 0.35, seed: int = 0):
    """Torus around the z axis with a jittered parameter grid.

    Returns
    -------
    vertices : (n, 3) float64
        ``n`` within 2 % of ``n_vertices``.
    faces : (2n, 3) int64
    """
    n = _check_size(n_vertices, 16)
    nu, nv = _grid_shape(n, major / minor)
    rng = np.random.default_rng(seed)
    u = (np.arange(nu)[:, None] + uniform(rng, -0.25, 0.25, (nu, nv))) * (2 * math.pi / nu)
    v = (np.arange(nv)[None, :] + uniform(rng, -0.25, 0.25, (nu, nv))) * (2 * math.pi / nv)
    (sin_u, cos_u), (sin_v, cos_v) = sincos(u), sincos(v)
    r = major + minor * cos_v
    p = np.stack([r * cos_u, r * sin_u, minor * sin_v], -1).reshape(-1, 3)
    return p, _grid_faces(nu, nv, True, True, rng)


def _tube(curve: np.ndarray, radius: float, nv: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Closed tube of ``radius`` around the closed polyline ``curve`` (nu, 3)."""
    nu = curve.shape[0]
    tangent = np.roll(curve, -1, 0) - np.roll(curve, 1, 0)
    tangent /= norm_rows(tangent)[:, None]
    # rotation-minimising frame by parallel transport, then the closing twist spread evenly
    tangents = tangent.tolist()
    seed_axis = np.eye(3)[np.argmin(np.abs(tangent[0]))]
    normals = [_unit3(np.cross(tangent[0], seed_axis).tolist())]
    for t_i in tangents[1:]:  # O(nu) loop over the centre curve only, not over mesh elements
        normals.append(_transport(normals[-1], t_i))
    n_end, n_0 = _transport(normals[-1], tangents[0]), normals[0]
    twist = float(atan2(_dot3(np.cross(n_end, n_0).tolist(), tangents[0]), _dot3(n_end, n_0)))
    normal = np.array(normals)
    binormal = np.cross(tangent, normal)
    sin_a, cos_a = sincos(twist * np.arange(nu) / nu)
    normal, binormal = (
        normal * cos_a[:, None] + binormal * sin_a[:, None],
        -normal * sin_a[:, None] + binormal * cos_a[:, None],
    )
    theta = (np.arange(nv)[None, :] + uniform(rng, -0.25, 0.25, (nu, nv))) * (2 * math.pi / nv)
    sin_t, cos_t = sincos(theta)
    p = (
        curve[:, None, :]
        + radius * cos_t[..., None] * normal[:, None, :]
        + radius * sin_t[..., None] * binormal[:, None, :]
    )
    return p.reshape(-1, 3), _grid_faces(nu, nv, True, True, rng)


def _dot3(a, b) -> float:
    """Dot product of two 3-vectors (Python floats), summed in a fixed order (no BLAS)."""
    return (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2]


def _unit3(a) -> list[float]:
    length = math.sqrt(_dot3(a, a))  # sqrt is correctly rounded (IEEE 754): the same everywhere
    return [a[0] / length, a[1] / length, a[2] / length]


def _transport(normal, tangent) -> list[float]:
    """``normal`` made perpendicular to the unit ``tangent`` and normalised (one transport step)."""
    d = _dot3(normal, tangent)
    return _unit3([normal[0] - tangent[0] * d, normal[1] - tangent[1] * d, normal[2] - tangent[2] * d])


def torus_knot(n_vertices: int = 50000, *, p: int = 2, q: int = 3, tube: float = 0.3, seed: int = 0):
    """(p, q) torus knot tube (default: trefoil), the benchmark shape of the paper's speed tests.

    Returns
    -------
    vertices : (n, 3) float64
        ``n`` within 2 % of ``n_vertices``.
    faces : (2n, 3) int64
    """
    n = _check_size(n_vertices, 64)
    length_ratio = 9.0 * max(p, q) / (2 * math.pi * tube)  # centre curve length / tube perimeter
    nu, nv = _grid_shape(n, length_ratio)
    rng = np.random.default_rng(seed)
    t = (np.arange(nu) + uniform(rng, -0.2, 0.2, nu)) * (2 * math.pi / nu)
    (sin_qt, cos_qt), (sin_pt, cos_pt) = sincos(q * t), sincos(p * t)
    r = 2.0 + cos_qt
    curve = np.stack([r * cos_pt, r * sin_pt, -sin_qt], 1)
    v, f = _tube(curve, tube, nv, rng)
    return v, (f[:, ::-1].copy() if _signed_volume(v, f) < 0 else f)


def _genus3_field(x, y, z):
    """Signed distance-like field of a rounded plate with three holes (negative inside)."""
    half = np.array([2.2, 0.9, 0.25])
    rounding = 0.2
    qx, qy, qz = (np.abs(x) - half[0] + rounding, np.abs(y) - half[1] + rounding,
                  np.abs(z) - half[2] + rounding)
    mx, my, mz = np.maximum(qx, 0), np.maximum(qy, 0), np.maximum(qz, 0)
    outside = np.sqrt(mx * mx + my * my + mz * mz)
    plate = outside + np.minimum(np.maximum(qx, np.maximum(qy, qz)), 0) - rounding
    # sqrt of a sum of squares rather than np.hypot (libm's, whose last bit varies between builds)
    holes = np.min([np.sqrt((x - cx) * (x - cx) + y * y) - 0.45 for cx in (-1.3, 0.0, 1.3)], axis=0)
    k = 0.12  # smooth maximum (plate minus holes) keeps the surface smooth at the hole rims
    h = np.clip(0.5 - 0.5 * (plate + holes) / k, 0.0, 1.0)
    return plate * (1 - h) + (-holes) * h + k * h * (1 - h)


def genus3(n_vertices: int = 20000, *, seed: int = 0):
    """Three-hole plate (genus 3) by marching cubes of an implicit field.

    The grid spacing is searched by bisection so the vertex count is within 2 % of
    ``n_vertices``; ``seed`` shifts the grid by a sub-cell offset (a different triangulation of
    the same surface).

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    """
    from skimage.measure import marching_cubes  # start-up cost (~0.4 s), for this shape only

    n = _check_size(n_vertices, 500)
    rng = np.random.default_rng(seed)
    offset = uniform(rng, 0.0, 1.0, 3)
    lo, hi = np.array([-2.5, -1.2, -0.55]), np.array([2.5, 1.2, 0.55])
    area = 2 * (4.4 * 1.8) + 2 * 0.5 * (4.4 + 1.8) + 3 * (2 * math.pi * 0.45 * 0.5 - 2 * math.pi * 0.2025)

    def mesh_at(h):
        origin = lo - offset * h
        counts = np.ceil((hi - origin) / h).astype(int) + 2
        axes = [origin[i] + h * np.arange(counts[i]) for i in range(3)]
        grid = _genus3_field(*np.meshgrid(*axes, indexing="ij"))
        verts, faces, _, _ = marching_cubes(grid, 0.0, spacing=(h, h, h), allow_degenerate=False)
        return verts + origin, faces

    # marching cubes gives about 1.15 vertices per (area / h^2); bracket around that estimate
    h_est = math.sqrt(1.15 * area / n)
    lo_h, hi_h = h_est * 0.6, h_est * 1.6
    best = None
    for _ in range(40):
        h = 0.5 * (lo_h + hi_h)
        v, f = mesh_at(h)
        err = (len(v) - n) / n
        if best is None or abs(err) < abs(best[2]):
            best = (v, f, err)
        if abs(err) <= 0.01:
            break
        if err > 0:
            lo_h = h
        else:
            hi_h = h
    v, f, _ = best
    v, f = _drop_unreferenced(*_merge_duplicates(v, f))
    # marching_cubes orients faces by the gradient (towards increasing field = outside):
    f = f[:, ::-1] if _signed_volume(v, f) < 0 else f
    return v.astype(np.float64), f.astype(np.int64)


def _merge_duplicates(v, f):
    uniq, inverse = np.unique(v, axis=0, return_inverse=True)
    f = inverse.reshape(-1)[f]
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    return uniq, f[keep]


def _drop_unreferenced(v, f):
    used = np.zeros(len(v), bool)
    used[f.ravel()] = True
    remap = np.cumsum(used) - 1
    return v[used], remap[f]


def _signed_volume(v, f) -> float:
    tri = v[f]
    return float(dot_rows(tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)


def open_patch(n_vertices: int = 5000, *, seed: int = 0):
    """Bumpy square height field with one boundary loop (an open disk).

    Returns
    -------
    vertices : (n, 3) float64
        ``n`` within 2 % of ``n_vertices``.
    faces : (m, 3) int64
    """
    n = _check_size(n_vertices, 16)
    nu, nv = _grid_shape(n, 1.0)
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.linspace(-1, 1, nu), np.linspace(-1, 1, nv), indexing="ij")
    inner = (np.arange(nu)[:, None] % (nu - 1) != 0) & (np.arange(nv)[None, :] % (nv - 1) != 0)
    jitter = 0.3 * 2.0 / max(nu, nv)
    x = x + inner * uniform(rng, -jitter, jitter, x.shape)
    y = y + inner * uniform(rng, -jitter, jitter, y.shape)
    centres = uniform(rng, -0.8, 0.8, (6, 2))
    widths = uniform(rng, 0.15, 0.4, 6)
    heights = uniform(rng, -0.35, 0.35, 6)
    z = np.zeros_like(x)
    for (cx, cy), w, hgt in zip(centres, widths, heights):  # six bumps, vectorised over vertices
        dx, dy = x - cx, y - cy
        z += hgt * exp(-(dx * dx + dy * dy) / (2 * w * w))
    p = np.stack([x, y, z], -1).reshape(-1, 3)
    return p, _grid_faces(nu, nv, False, False, rng)


def _ring(n: int, radius: float, z: float, phase: float = 0.0) -> np.ndarray:
    sin_a, cos_a = sincos(phase + 2 * math.pi * np.arange(n) / n)
    return np.stack([radius * cos_a, radius * sin_a, np.full(n, z)], 1)


def _extrude_star_polygon(profile: np.ndarray, height: float) -> tuple[np.ndarray, np.ndarray]:
    """Prism over a polygon star-shaped w.r.t. the origin, triangulated like a CAD export:
    each cap a fan from its centre, each side quad two long triangles (no vertices inside)."""
    k = profile.shape[0]
    bottom = np.column_stack([profile, np.zeros(k)])
    top = np.column_stack([profile, np.full(k, height)])
    centres = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, height]])
    v = np.concatenate([bottom, top, centres])
    i = np.arange(k)
    j = (i + 1) % k
    cb, ct = 2 * k, 2 * k + 1
    side = np.concatenate([np.stack([i, j, k + j], 1), np.stack([i, k + j, k + i], 1)])
    cap_bottom = np.stack([np.full(k, cb), j, i], 1)
    cap_top = np.stack([np.full(k, ct), k + i, k + j], 1)
    return v, np.concatenate([side, cap_bottom, cap_top]).astype(np.int64)


def cad_cylinder(n_vertices: int = 2000, *, radius: float = 1.0, height: float = 4.0, seed: int = 0):
    """Cylinder exported the CAD way: fan caps and one strip of long slivers on the side.

    The side triangles have aspect ratio ``height / (2 pi radius / segments)``: hundreds at the
    default size, which is what sub-remeshing (paper Alg. 1) is for. ``seed`` rotates the rim.

    Returns
    -------
    vertices : (n, 3) float64
        ``n`` = 2 * round((n_vertices - 2) / 2) + 2.
    faces : (2n - 4, 3) int64
    """
    n = _check_size(n_vertices, 8)
    segments = max(3, int(round((n - 2) / 2)))
    phase = uniform(np.random.default_rng(seed), 0, 2 * math.pi)
    sin_a, cos_a = sincos(phase + 2 * math.pi * np.arange(segments) / segments)
    profile = radius * np.stack([cos_a, sin_a], 1)
    return _extrude_star_polygon(profile, height)


def _piecewise_linear(x, knots_x, knots_y):
    """``np.interp(x, knots_x, knots_y)`` for x inside the knots, by the same formula
    (slope * (x - x_j) + y_j) but as numpy ufuncs: numpy's C loop may be compiled with fused
    multiply-adds on some platforms."""
    j = np.clip(np.searchsorted(knots_x, x, side="right") - 1, 0, len(knots_x) - 2)
    slope = (knots_y[1:] - knots_y[:-1]) / (knots_x[1:] - knots_x[:-1])
    return slope[j] * (x - knots_x[j]) + knots_y[j]


def cad_gear(n_vertices: int = 2000, *, teeth: int = 24, height: float = 0.6, seed: int = 0):
    """Extruded spur-gear profile with fan caps, as CAD exporters triangulate it: a densely
    sampled outline (so thousands of long thin cap triangles), sharp creases along both rims and
    at every tooth flank.

    The tooth count is fixed (default 24, like a real gear) and the size goes into the outline's
    sampling, so a larger mesh is the same part exported more finely, not a part with more,
    ever narrower teeth.

    Returns
    -------
    vertices : (n, 3) float64
        ``n`` = 2 * teeth * k + 2 for the k points per tooth chosen, within 2 % of
        ``n_vertices`` (``teeth`` is lowered for very small sizes).
    faces : (2n - 4, 3) int64
    """
    n = _check_size(n_vertices, 26)
    teeth = max(3, min(int(teeth), (n - 2) // 8))
    per_tooth = max(4, int(round((n - 2) / (2 * teeth))))
    rng = np.random.default_rng(seed)
    # one tooth period in [0, 1): root land, rising flank, tip land, falling flank
    t = (np.arange(per_tooth) + 0.5) / per_tooth
    knots_t = np.array([0.0, 0.3, 0.45, 0.75, 0.9, 1.0])
    knots_r = np.array([1.0, 1.0, 1.15, 1.15, 1.0, 1.0])
    r_tooth = _piecewise_linear(t, knots_t, knots_r)
    phase = uniform(rng, 0.0, 2 * math.pi)
    a = phase + (np.arange(teeth)[:, None] + t[None, :]).ravel() * (2 * math.pi / teeth)
    r = np.tile(r_tooth, teeth)
    sin_a, cos_a = sincos(a)
    profile = np.stack([r * cos_a, r * sin_a], 1)
    return _extrude_star_polygon(profile, height)


def cad_box(n_vertices: int = 1000, *, size=(2.0, 1.0, 0.5), seed: int = 0):
    """Box triangulated with slivers, as CAD exporters do: its 12 edges carry unevenly spaced
    points (shared by the two faces of each edge, so the mesh is conforming) and each face is a
    fan from its centre to its boundary points. Sharp creases along all 12 edges.

    Returns
    -------
    vertices : (n, 3) float64
        ``n`` = 8 + 12 (k - 2) + 6 for the k chosen, within 2 % of ``n_vertices``.
    faces : (m, 3) int64
    """
    n = _check_size(n_vertices, 26)
    k = max(2, int(round((n - 14) / 12)) + 2)  # points per box edge, corners included
    rng = np.random.default_rng(seed)
    ticks = [np.concatenate([[0.0], np.sort(uniform(rng, 0.05, 0.95, k - 2)), [1.0]]) * size[a]
             for a in range(3)]
    key_to_index: dict[tuple[int, int, int], int] = {}
    verts: list = []

    def vid(ijk):
        if ijk not in key_to_index:  # vertices on shared box edges are created once
            key_to_index[ijk] = len(verts)
            verts.append([ticks[0][ijk[0]], ticks[1][ijk[1]], ticks[2][ijk[2]]])
        return key_to_index[ijk]

    last = k - 1
    faces = []
    for axis in range(3):
        u_axis, v_axis = (axis + 1) % 3, (axis + 2) % 3  # (u, v, axis) right-handed
        for fixed, outward in ((0, False), (last, True)):
            def idx(iu, iv):
                ijk = [0, 0, 0]
                ijk[axis], ijk[u_axis], ijk[v_axis] = fixed, iu, iv
                return vid(tuple(ijk))

            loop = ([idx(i, 0) for i in range(last)] + [idx(last, j) for j in range(last)]
                    + [idx(i, last) for i in range(last, 0, -1)]
                    + [idx(0, j) for j in range(last, 0, -1)])  # counter-clockwise in (u, v)
            centre = len(verts)
            c = [0.0, 0.0, 0.0]
            c[axis], c[u_axis], c[v_axis] = ticks[axis][fixed], 0.5 * size[u_axis], 0.5 * size[v_axis]
            verts.append(c)
            for a, b in zip(loop, loop[1:] + loop[:1]):
                faces.append((centre, a, b) if outward else (centre, b, a))
    v = np.asarray(verts, dtype=np.float64) - 0.5 * np.asarray(size, dtype=np.float64)
    return v, np.asarray(faces, dtype=np.int64)


GENERATORS = {
    "sphere": sphere,
    "torus": torus,
    "torus_knot": torus_knot,
    "genus3": genus3,
    "open_patch": open_patch,
    "cad_cylinder": cad_cylinder,
    "cad_box": cad_box,
    "cad_gear": cad_gear,
}


def make(name: str, n_vertices: int, seed: int = 0):
    """Generate the named procedural mesh; see :data:`GENERATORS` for the names."""
    try:
        generator = GENERATORS[name]
    except KeyError:
        raise InvalidInputError(
            f"unknown procedural mesh {name!r}; known: {', '.join(sorted(GENERATORS))}"
        ) from None
    return generator(n_vertices, seed=seed)
