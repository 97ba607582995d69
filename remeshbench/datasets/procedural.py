"""Seeded procedural meshes at any requested size.

Every generator takes the number of vertices asked for and a seed, and returns
``(vertices, faces)`` with ``vertices : (n, 3) float64`` and ``faces : (m, 3) int64``, oriented
outward (counter-clockwise seen from outside), edge- and vertex-manifold, with no duplicate or
degenerate faces. The same ``(n_vertices, seed)`` gives bit-identical arrays; the vertex count is
within 2 % of the one asked for (exact for most shapes).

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
        Seed of the jitter and of a random rotation.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (2n - 4, 3) int64
    """
    n = _check_size(n_vertices, 12)
    rng = np.random.default_rng(seed)
    k = np.arange(n) + 0.5
    # jitter along the spiral by up to a third of the spacing: irregular but never coincident
    k = k + rng.uniform(-0.3, 0.3, n)
    z = 1.0 - 2.0 * np.clip(k, 0.0, n) / n
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    rho = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    p = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], 1)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    p = p @ q.T
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    faces = ConvexHull(p).simplices.astype(np.int64)
    faces = _orient_outward(p, faces)
    return p * radius, faces


def _orient_outward(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """For star-shaped closed meshes around the origin: flip faces whose normal points inward."""
    tri = vertices[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    inward = np.einsum("ij,ij->i", normal, tri.mean(axis=1)) < 0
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
    u = (np.arange(nu)[:, None] + rng.uniform(-0.25, 0.25, (nu, nv))) * (2 * math.pi / nu)
    v = (np.arange(nv)[None, :] + rng.uniform(-0.25, 0.25, (nu, nv))) * (2 * math.pi / nv)
    r = major + minor * np.cos(v)
    p = np.stack([r * np.cos(u), r * np.sin(u), minor * np.sin(v)], -1).reshape(-1, 3)
    return p, _grid_faces(nu, nv, True, True, rng)


def _tube(curve: np.ndarray, radius: float, nv: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """Closed tube of ``radius`` around the closed polyline ``curve`` (nu, 3)."""
    nu = curve.shape[0]
    tangent = np.roll(curve, -1, 0) - np.roll(curve, 1, 0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    # rotation-minimising frame by parallel transport, then the closing twist spread evenly
    normal = np.empty_like(curve)
    seed_axis = np.eye(3)[np.argmin(np.abs(tangent[0]))]
    n0 = np.cross(tangent[0], seed_axis)
    normal[0] = n0 / np.linalg.norm(n0)
    for i in range(1, nu):  # O(nu) loop over the centre curve only, not over mesh elements
        n_i = normal[i - 1] - tangent[i] * np.dot(normal[i - 1], tangent[i])
        normal[i] = n_i / np.linalg.norm(n_i)
    n_end = normal[-1] - tangent[0] * np.dot(normal[-1], tangent[0])
    n_end /= np.linalg.norm(n_end)
    twist = math.atan2(np.dot(np.cross(n_end, normal[0]), tangent[0]), np.dot(n_end, normal[0]))
    binormal = np.cross(tangent, normal)
    angle = twist * np.arange(nu) / nu
    normal, binormal = (
        normal * np.cos(angle)[:, None] + binormal * np.sin(angle)[:, None],
        -normal * np.sin(angle)[:, None] + binormal * np.cos(angle)[:, None],
    )
    theta = (np.arange(nv)[None, :] + rng.uniform(-0.25, 0.25, (nu, nv))) * (2 * math.pi / nv)
    p = (
        curve[:, None, :]
        + radius * np.cos(theta)[..., None] * normal[:, None, :]
        + radius * np.sin(theta)[..., None] * binormal[:, None, :]
    )
    return p.reshape(-1, 3), _grid_faces(nu, nv, True, True, rng)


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
    t = (np.arange(nu) + rng.uniform(-0.2, 0.2, nu)) * (2 * math.pi / nu)
    r = 2.0 + np.cos(q * t)
    curve = np.stack([r * np.cos(p * t), r * np.sin(p * t), -np.sin(q * t)], 1)
    v, f = _tube(curve, tube, nv, rng)
    return v, (f[:, ::-1].copy() if _signed_volume(v, f) < 0 else f)


def _genus3_field(x, y, z):
    """Signed distance-like field of a rounded plate with three holes (negative inside)."""
    half = np.array([2.2, 0.9, 0.25])
    rounding = 0.2
    qx, qy, qz = (np.abs(x) - half[0] + rounding, np.abs(y) - half[1] + rounding,
                  np.abs(z) - half[2] + rounding)
    outside = np.sqrt(np.maximum(qx, 0) ** 2 + np.maximum(qy, 0) ** 2 + np.maximum(qz, 0) ** 2)
    plate = outside + np.minimum(np.maximum(qx, np.maximum(qy, qz)), 0) - rounding
    holes = np.min([np.hypot(x - cx, y) - 0.45 for cx in (-1.3, 0.0, 1.3)], axis=0)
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
    offset = rng.uniform(0.0, 1.0, 3)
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
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)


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
    x = x + inner * rng.uniform(-jitter, jitter, x.shape)
    y = y + inner * rng.uniform(-jitter, jitter, y.shape)
    centres = rng.uniform(-0.8, 0.8, (6, 2))
    widths = rng.uniform(0.15, 0.4, 6)
    heights = rng.uniform(-0.35, 0.35, 6)
    z = np.zeros_like(x)
    for (cx, cy), w, hgt in zip(centres, widths, heights):  # six bumps, vectorised over vertices
        z += hgt * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * w * w))
    p = np.stack([x, y, z], -1).reshape(-1, 3)
    return p, _grid_faces(nu, nv, False, False, rng)


def _ring(n: int, radius: float, z: float, phase: float = 0.0) -> np.ndarray:
    a = phase + 2 * math.pi * np.arange(n) / n
    return np.stack([radius * np.cos(a), radius * np.sin(a), np.full(n, z)], 1)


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
    phase = np.random.default_rng(seed).uniform(0, 2 * math.pi)
    a = phase + 2 * math.pi * np.arange(segments) / segments
    profile = radius * np.stack([np.cos(a), np.sin(a)], 1)
    return _extrude_star_polygon(profile, height)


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
    r_tooth = np.interp(t, knots_t, knots_r)
    phase = rng.uniform(0.0, 2 * math.pi)
    a = phase + (np.arange(teeth)[:, None] + t[None, :]).ravel() * (2 * math.pi / teeth)
    r = np.tile(r_tooth, teeth)
    profile = np.stack([r * np.cos(a), r * np.sin(a)], 1)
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
    ticks = [np.concatenate([[0.0], np.sort(rng.uniform(0.05, 0.95, k - 2)), [1.0]]) * size[a]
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
