"""Ours: Lloyd CVT on the surface, standing in for the paper's CVT [49] row.

No ready-made CVT remesher runs here, so this is our own (docs/cvt-particle.md): N sites on the
surface; the input's refined copy gives dense, area-weighted samples; each Lloyd iteration labels
every sample with its nearest site (Euclidean kd-tree), moves every site to the weighted centroid
of its samples and projects it back onto the input surface (open3d closest points); then the
sites are triangulated by the dual of their restricted Voronoi cells
(:class:`remeshbench.methods._surface_dual.Domain`). The vertex count is N minus the (rare)
sites whose cell gives no dual triangle.

Adaptive variant (``cvt-lloyd-adaptive``): h = our CSF target length per vertex
(:func:`remeshbench.methods.csf.csf_field`); sites are seeded with number density 1 / h^2 and the
centroids weighted by rho = h^(-density_power), default 2 (rho ~ 1 / h^2, the sites' number
density). A continuous CVT of density rho in 2D has cells of diameter ~ rho^(-1/4) (Gersho's
asymptotics), so 4 would make the cell size follow h exactly; measured here, 4 grades about as
much (the seeding already grades) but with worse shapes and distances, because the dual-mesh
iterations read the density only at the cells' corners (docs/cvt-particle.md).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.spatial import cKDTree

from ..errors import InvalidInputError
from ._surface_dual import DualMethod, delaunay_flips, start
from .registry import get_info

__all__ = ["CVTLloyd", "CVTLloydAdaptive", "lloyd_remesh", "dual_cell_centroids"]


def dual_cell_centroids(vertices, faces, density=None):
    """Centroids of the circumcentric (Voronoi) cells of a Delaunay-like triangle mesh.

    The cell of vertex p is cut by each incident face (p, q, r) into the sub-triangles
    (p, m_pq, cc) and (p, cc, m_pr) (edge midpoints m, circumcentre cc); their areas are signed
    along the face normal, so obtuse faces (cc outside) add up to the Voronoi polygon.

    Parameters
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    density : (n,) float64, optional
        Density per vertex, taken linear over each sub-triangle (weighted centroids).

    Returns
    -------
    centroids : (n, 3) float64
    mass : (n,) float64
        Cell area (times density); <= 0 marks a vertex whose centroid is meaningless.
    """
    n = len(vertices)
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    u, w = b - a, c - a
    cr = np.cross(u, w)
    cr2 = np.maximum(np.einsum("ij,ij->i", cr, cr), 1e-300)
    unit = cr / np.sqrt(cr2)[:, None]
    uu, ww = np.einsum("ij,ij->i", u, u), np.einsum("ij,ij->i", w, w)
    cc = a + np.cross(uu[:, None] * w - ww[:, None] * u, cr) / (2.0 * cr2[:, None])
    mass = np.zeros(n)
    moment = np.zeros((n, 3))
    rho_f = None if density is None else density[faces]
    corners = (a, b, c)  # vertices[faces[:, k]], gathered once
    for k in range(3):
        p, q, r = (corners[(k + j) % 3] for j in range(3))
        mq, mr = 0.5 * (p + q), 0.5 * (p + r)
        for x, y in ((mq, cc), (cc, mr)):
            area = 0.5 * np.einsum("ij,ij->i", np.cross(x - p, y - p), unit)
            centroid = (p + x + y) / 3.0
            if rho_f is not None:  # density at the sub-triangle's centroid, from the corners
                rp, rq, rr = rho_f[:, k], rho_f[:, (k + 1) % 3], rho_f[:, (k + 2) % 3]
                area = area * (0.5 * rp + 0.25 * (rq + rr) if x is mq else
                               0.5 * rp + 0.25 * (rq + rr))
            mass += np.bincount(faces[:, k], weights=area, minlength=n)
            for d in range(3):
                moment[:, d] += np.bincount(faces[:, k], weights=area * centroid[:, d],
                                            minlength=n)
    safe = np.where(mass > 0, mass, 1.0)
    return moment / safe[:, None], mass


def _sample_lloyd(dom, sites, x, weights, fixed, iterations, relaxation, tol, mean_spacing,
                  workers, energy, movement):
    """Lloyd iterations on the samples x (k, 3) with weights (k,), in place on ``sites``
    (the first ``fixed`` do not move); appends to ``energy`` and ``movement``."""
    n = len(sites)
    wx = [weights * x[:, k] for k in range(3)]  # the same every iteration
    for _ in range(int(iterations)):
        d, lab = cKDTree(sites).query(x, workers=workers)
        energy.append(float((weights * d * d).sum()))
        mass = np.bincount(lab, weights=weights, minlength=n)
        centroid = np.stack([np.bincount(lab, weights=wx[k], minlength=n) for k in range(3)], 1)
        filled = mass > 0
        goal = sites.copy()
        goal[filled] = sites[filled] + relaxation * (centroid[filled] / mass[filled, None]
                                                     - sites[filled])
        proj, _ = dom.project(goal[fixed:])
        proj, _ = dom.keep_off_boundary(proj, mean_spacing)
        step = np.linalg.norm(proj - sites[fixed:], axis=1)
        sites[fixed:] = proj
        movement.append(float(step.mean() / mean_spacing))
        if movement[-1] < tol:
            break


def lloyd_remesh(vertices, faces, *, target_vertices=None, adaptive: bool = False,
                 iterations: int = 8, mesh_iterations: int = 20, polish_iterations: int = 0,
                 tol: float = 1e-3,
                 relaxation: float = 1.0, mesh_relaxation: float = 1.5,
                 lloyd_samples_per_site: float = 4.0,
                 density_power: float = 2.0, samples_per_site: float = 16.0, seed: int = 0,
                 workers: int = 1, field_params: dict | None = None):
    """Remesh by Lloyd relaxation of a surface CVT and its restricted-Voronoi dual.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        Manifold, consistently oriented; boundaries allowed.
    target_vertices : int, optional
        Number of sites N (default: the input's vertex count).
    adaptive : bool
        Density from our CSF sizing field (module docstring).
    iterations : int
        Cap on the sample-based Lloyd iterations.
    mesh_iterations : int
        Cap on the Lloyd iterations on the dual mesh (circumcentric cell centroids, projection,
        Delaunay flips) that follow.
    polish_iterations : int
        Sample-based iterations on the finest samples after the dual-mesh ones, then the dual
        is built again (default 0: keep the dual-mesh result). 3 lowers Hd on strongly curved
        inputs (hand.obj: 0.0074 -> 0.0043, Q_avg 0.889 -> 0.887) for about twice the CPU
        time, and costs the adaptive variant shape quality (docs/cvt-particle.md).
    tol : float
        Each stage stops when the mean site movement falls below ``tol`` x the mean spacing.
    relaxation, mesh_relaxation : float
        Over-relaxation factor of the centroid step of the sample-based and of the dual-mesh
        iterations (1 = plain Lloyd).
    density_power : float
        Adaptive only: centroid weight rho = h^(-density_power).
    lloyd_samples_per_site : float
        The sample-based iterations use the coarsest refinement level with this many vertices
        per site (they only need to bring the sites near a CVT; the dual-mesh iterations make it
        precise).
    samples_per_site : float
        Refine the input until it has this many vertices per site (for the dual).
    seed : int
        Seed of the initial sites; the same seed gives the same mesh.
    workers : int
        Threads of the kd-tree queries (-1: all cores).
    field_params : dict, optional
        Passed to :func:`remeshbench.methods.csf.csf_field` (adaptive only).

    Returns
    -------
    vertices : (N', 3) float64
    faces : (F, 3) int64
    info : dict
        ``iterations``, per-iteration ``energy`` (sum of w |x - site|^2) and ``movement`` (mean
        site movement / mean spacing), ``seconds`` per stage, ``dual`` (clean-up counts), ...
    """
    _check_lloyd_args(relaxation, mesh_relaxation, mesh_iterations, polish_iterations)
    dom, info, t_total = start(vertices, faces, target_vertices=target_vertices,
                               adaptive=adaptive, field_params=field_params,
                               samples_per_site=samples_per_site, seed=seed,
                               iterations=iterations)
    timings, n = info["seconds"], dom.n_sites

    t = time.perf_counter()
    sites = dom.initial_sites()
    x, weights, xh = dom.samples(lloyd_samples_per_site)
    if adaptive:
        weights = weights * (xh / dom.rh.mean()) ** (-float(density_power))
    mean_spacing, fixed, energy, movement = float(dom.spacing.mean()), dom.n_boundary, [], []
    _sample_lloyd(dom, sites, x, weights, fixed, iterations, relaxation, tol, mean_spacing,
                  workers, energy, movement)
    timings["lloyd"] = time.perf_counter() - t

    out_v, out_f, kept, dual = dom.triangulate(sites)
    timings.update({f"dual_{k}": s for k, s in dual.pop("seconds").items()})

    # Lloyd on the dual mesh: exact (circumcentric) cell centroids instead of the samples'
    # quantised ones, which stall the sample-based iterations at a discrete fixed point
    t = time.perf_counter()
    density_power = float(density_power) if adaptive else None
    out_v, out_f, mesh_movement, mesh_flips = _mesh_lloyd(
        dom, out_v, out_f, kept >= fixed, mesh_iterations, mesh_relaxation, density_power, tol,
        mean_spacing)
    timings["mesh_lloyd"] = time.perf_counter() - t

    polish_energy, polish_movement = [], []
    if polish_iterations and mesh_movement:
        sites[kept] = out_v  # the full site array, so boundary sites keep their indices
        out_v, out_f, dual = _polish(dom, sites, fixed, polish_iterations, density_power, tol,
                                     mean_spacing, workers, polish_energy, polish_movement,
                                     timings)
    timings["total"] = time.perf_counter() - t_total
    info.update({
        "method": "lloyd-cvt (ours)", "adaptive": adaptive, "target_vertices": n, "sites": n,
        "boundary_sites": fixed, "samples": len(x), "subdivisions": dom.subdivisions,
        "iterations": len(energy), "energy": energy, "movement": movement, "dual": dual,
        "seed": seed, "mesh_iterations": len(mesh_movement), "mesh_movement": mesh_movement,
        "mesh_flips": mesh_flips, "polish_iterations": len(polish_movement),
        "polish_energy": polish_energy, "polish_movement": polish_movement,
        "density_power": density_power, "target_spacing": mean_spacing})
    return out_v, out_f, info


def _check_lloyd_args(relaxation, mesh_relaxation, mesh_iterations, polish_iterations) -> None:
    """The parameter checks of :func:`lloyd_remesh` (``iterations`` is checked by ``start``)."""
    for name, val in (("relaxation", relaxation), ("mesh_relaxation", mesh_relaxation)):
        if not 0 < val < 2:
            raise InvalidInputError(f"{name} must lie in (0, 2), got {val}")
    for name, val in (("mesh_iterations", mesh_iterations),
                      ("polish_iterations", polish_iterations)):
        if not isinstance(val, (int, np.integer)) or val < 0:
            raise InvalidInputError(f"{name} must be a non-negative integer, got {val!r}")


def _mesh_lloyd(dom, out_v, out_f, movable, iterations, relaxation, density_power, tol,
                mean_spacing):
    """Lloyd iterations on the dual mesh (circumcentric cell centroids, projection, one round
    of Delaunay flips each), then flips to convergence.

    Parameters
    ----------
    movable : (N',) bool
        Vertices that may move (not boundary sites).
    density_power : float or None
        Adaptive: centroid weight (h / mean h)^(-density_power); None is uniform.

    Returns
    -------
    vertices : (N', 3) float64
    faces : (F, 3) int64
    movement : list of float
        Mean vertex movement / mean spacing per iteration.
    flips : int
    """
    movement, flips = [], 0
    _, _, h = dom.project(out_v, with_lengths=True)  # sizing at the vertices, kept current
    for _ in range(int(iterations)):
        density = None
        if density_power is not None:
            density = (h / dom.rh.mean()) ** (-density_power)
        centroid, mass = dual_cell_centroids(out_v, out_f, density)
        ok = movable & (mass > 0)
        delta = relaxation * (centroid[ok] - out_v[ok])
        # a step longer than half the local spacing is a cell the corner-density estimate got
        # wrong (strong gradation): clamp it rather than let the vertex jump over its ring
        limit = 0.5 * dom.scale * h[ok]
        norm = np.linalg.norm(delta, axis=1)
        delta *= np.minimum(1.0, limit / np.maximum(norm, 1e-300))[:, None]
        goal, _ = dom.keep_off_boundary(out_v[ok] + delta, dom.scale * h[ok])
        proj, _, h_new = dom.project(goal, with_lengths=True)
        movement.append(float(np.linalg.norm(proj - out_v[ok], axis=1).mean() / mean_spacing))
        out_v, h = out_v.copy(), h.copy()
        out_v[ok], h[ok] = proj, h_new
        out_f, k = delaunay_flips(out_v, out_f, max_rounds=1)  # one round keeps up with Lloyd
        flips += k
        if movement[-1] < tol:
            break
    if movement:
        out_f, k = delaunay_flips(out_v, out_f)
        flips += k
    return out_v, out_f, movement, flips


def _polish(dom, sites, fixed, iterations, density_power, tol, mean_spacing, workers, energy,
            movement, timings):
    """Optional polish: sample-based iterations on the finest samples, in place on ``sites``,
    then the dual again: ``(vertices, faces, dual info)``. The dual-mesh cells under-weigh
    strongly curved spots (their flat triangles cut the surface), which drifts sites off them;
    the samples weigh the true surface."""
    t = time.perf_counter()
    weights = dom.area_weights
    if density_power is not None:
        weights = weights * (dom.rh / dom.rh.mean()) ** (-density_power)
    _sample_lloyd(dom, sites, dom.rv, weights, fixed, iterations, 1.0, tol, mean_spacing,
                  workers, energy, movement)
    timings["polish"] = time.perf_counter() - t
    out_v, out_f, _, dual = dom.triangulate(sites)
    timings.update({f"final_dual_{k}": s for k, s in dual.pop("seconds").items()})
    return out_v, out_f, dual


class CVTLloyd(DualMethod):
    """Ours: uniform Lloyd CVT on the surface + restricted-Voronoi dual (paper's CVT [49] row).

    Parameters are those of :func:`lloyd_remesh` (``iterations``, ``tol``, ``relaxation``,
    ``samples_per_site``, ``seed``, ``workers``).
    """

    info = get_info("cvt-lloyd")
    run = staticmethod(lloyd_remesh)


class CVTLloydAdaptive(CVTLloyd):
    """Ours: Lloyd CVT with density rho = h^-2 from our CSF sizing field h (``density_power``)."""

    info = get_info("cvt-lloyd-adaptive")
    adaptive = True

