"""Ours: particle resampling with a Gaussian repulsion energy, standing in for the paper's
Particle [43] row.

No implementation of [43] runs here, so this is our own (docs/cvt-particle.md): N particles on the
surface repel each other with the energy E = sum_{i<j} exp(-|x_i - x_j|^2 / (4 sigma_ij^2)),
sigma_ij = ``sigma`` x the mean of the two particles' target spacings; every iteration takes a
gradient step projected onto the tangent plane (normal of the closest input face), with a
global step size that grows while the energy falls and halves when it rises, clamped per particle
to a fraction of its spacing, then projects the particles back onto the surface (open3d closest
points). The particles are then triangulated by the same restricted-Voronoi dual as the CVT
(:class:`remeshbench.methods._surface_dual.Domain`), with its Delaunay flips.

Adaptive variant (``particle-adaptive``): the target spacing follows h, our CSF target length
(:func:`remeshbench.methods.csf.csf_field`), scaled so that N particles fill the surface;
particles are seeded with number density 1 / h^2.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.spatial import cKDTree

from ..errors import InvalidInputError
from ._surface_dual import DualMethod, start
from .registry import get_info

__all__ = ["Particle", "ParticleAdaptive", "particle_remesh"]


def _neighbours(x, k, workers):
    return cKDTree(x).query(x, k=k + 1, workers=workers)[1][:, 1:]


def _forces(x, spacing, sigma, j):
    """Energy, (n, 3) repulsion forces (minus the gradient) over the neighbours j (n, k)."""
    diff = x[:, None, :] - x[j]
    d = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    sig = sigma * 0.5 * (spacing[:, None] + spacing[j])
    e = np.exp(-(d * d) / (4.0 * sig * sig))
    coef = e / (2.0 * sig * sig)
    force = np.einsum("ij,ijk->ik", coef, diff)
    return 0.5 * float(e.sum()), force


def particle_remesh(vertices, faces, *, target_vertices=None, adaptive: bool = False,
                    iterations: int = 50, sigma: float = 0.25, step: float = 1.0,
                    rebuild: int = 5,
                    max_move: float = 0.3, neighbours: int = 8, tol: float = 1e-3,
                    samples_per_site: float = 16.0, seed: int = 0, workers: int = 1,
                    field_params: dict | None = None):
    """Remesh by Gaussian-repulsion particles on the surface and their restricted-Voronoi dual.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        Manifold, consistently oriented; boundaries allowed (boundary particles are fixed on
        the boundary at equal spacing).
    target_vertices : int, optional
        Number of particles N (default: the input's vertex count).
    adaptive : bool
        Spacing from our CSF sizing field (module docstring).
    iterations : int
        Cap on gradient steps.
    rebuild : int
        After the first 10 steps, nearest-neighbour lists are rebuilt every ``rebuild`` steps.
    sigma : float
        Kernel width in units of the local target spacing.
    step : float
        Initial step size, in units of sigma^2 x force.
    max_move : float
        Largest move of a particle per step, in units of its target spacing.
    neighbours : int
        Nearest particles each particle interacts with (the kernel is 0.06 at the first ring of
        a hexagonal packing and 2e-4 at the second, so the first ring and a margin suffice).
    tol : float
        Stop when the mean move falls below ``tol`` x the mean target spacing.
    samples_per_site : float
        Vertices of the refined input per particle (for the dual triangulation).
    seed : int
        Seed of the initial particles; the same seed gives the same mesh.
    workers : int
        Threads of the kd-tree queries (-1: all cores).
    field_params : dict, optional
        Passed to :func:`remeshbench.methods.csf.csf_field` (adaptive only).

    Returns
    -------
    vertices : (N', 3) float64
    faces : (F, 3) int64
    info : dict
        ``iterations``, per-iteration ``energy`` and ``movement`` (mean move / mean spacing),
        ``step`` sizes, ``seconds`` per stage, ``dual`` (clean-up counts), ...
    """
    _check_particle_args(sigma, step, max_move, neighbours)
    dom, info, t_total = start(vertices, faces, target_vertices=target_vertices,
                               adaptive=adaptive, field_params=field_params,
                               samples_per_site=samples_per_site, seed=seed,
                               iterations=iterations)
    timings, n = info["seconds"], dom.n_sites

    t = time.perf_counter()
    system = _Particles(dom, sigma=sigma, step=step, max_move=max_move,
                        neighbours=min(int(neighbours), n - 1), workers=workers)
    for it in range(int(iterations)):
        # neighbour lists (2 spare) are rebuilt every step while particles move far, then
        # every ``rebuild`` steps
        system.step(rebuild_neighbours=it < 10 or it % rebuild == 0)
        stuck = system.reseed_stuck()
        if system.movement[-1] < tol and not stuck:
            break
    timings["particles"] = time.perf_counter() - t

    out_v, out_f, _, dual = dom.triangulate(system.x)
    timings.update({f"dual_{key}": s for key, s in dual.pop("seconds").items()})
    timings["total"] = time.perf_counter() - t_total
    info.update({
        "method": "gaussian-repulsion particles (ours)", "adaptive": adaptive,
        "target_vertices": n, "sites": n, "boundary_sites": system.fixed,
        "samples": len(dom.rv), "subdivisions": dom.subdivisions,
        "iterations": len(system.energy), "energy": system.energy,
        "movement": system.movement, "step": system.steps, "dual": dual, "seed": seed,
        "sigma": sigma, "reseeded": system.reseeded, "target_spacing": system.mean_spacing,
    })
    return out_v, out_f, info


def _check_particle_args(sigma, step, max_move, neighbours) -> None:
    """The parameter checks of :func:`particle_remesh` (``iterations`` is checked by ``start``)."""
    for name, val in (("sigma", sigma), ("step", step), ("max_move", max_move)):
        if not (isinstance(val, (int, float)) and val > 0):
            raise InvalidInputError(f"{name} must be a positive number, got {val!r}")
    if not isinstance(neighbours, (int, np.integer)) or neighbours < 3:
        raise InvalidInputError(f"neighbours must be an integer >= 3, got {neighbours!r}")


class _Particles:
    """The particle system: positions ``x`` on the surface (the first ``fixed`` on the
    boundary, never moved), their normals and target spacings, and what each step recorded
    (``energy``, ``movement`` in mean spacings, ``steps`` sizes, ``reseeded``)."""

    def __init__(self, dom, *, sigma, step, max_move, neighbours, workers):
        self.dom, self.sigma, self.step0, self.max_move = dom, sigma, step, max_move
        self.k, self.workers, self.n, self.fixed = neighbours, workers, dom.n_sites, dom.n_boundary
        self.x, self.normal, h = dom.project(dom.initial_sites(), with_lengths=True)
        self.x[:self.fixed] = dom.boundary_sites  # exactly on the boundary polyline
        self.spacing = dom.scale * h
        self.mean_spacing = float(dom.spacing.mean())
        self.energy, self.movement, self.steps = [], [], []
        self.reseeded = 0
        self.tau = float(step)
        self.prev_energy = None
        self.j = None

    def step(self, *, rebuild_neighbours: bool) -> None:
        """One gradient step of the Gaussian repulsion, tangential, length-limited, projected."""
        dom, x, fixed, sigma, spacing = self.dom, self.x, self.fixed, self.sigma, self.spacing
        if rebuild_neighbours:
            self.j = _neighbours(x, min(self.k + 2, self.n - 1), self.workers)
        e, force = _forces(x, spacing, sigma, self.j)
        if self.prev_energy is not None:
            # grow while the energy falls, shrink when it rises, never below a tenth of the
            # initial step: with a sizing field (and reprojection) the energy moves with the
            # spacings, so a rise is not always an overshoot and halving would freeze the system
            self.tau = (self.tau * 1.1 if e <= self.prev_energy
                        else max(0.7 * self.tau, 0.1 * self.step0))
        self.prev_energy = e
        self.energy.append(e)
        self.steps.append(self.tau)
        normal = self.normal
        force -= np.einsum("ij,ij->i", force, normal)[:, None] * normal  # tangential part
        move = self.tau * (sigma * spacing)[:, None] ** 2 * force
        length = np.linalg.norm(move, axis=1)
        limit = self.max_move * spacing
        move *= np.minimum(1.0, limit / np.maximum(length, 1e-300))[:, None]
        goal, _ = dom.keep_off_boundary(x[fixed:] + move[fixed:], spacing[fixed:])
        proj, nrm, hh = dom.project(goal, with_lengths=True)
        self.movement.append(float(np.linalg.norm(proj - x[fixed:], axis=1).mean()
                                   / self.mean_spacing))
        x[fixed:], normal[fixed:], spacing[fixed:] = proj, nrm, dom.scale * hh

    def reseed_stuck(self) -> bool:
        """Move one of each pair of coincident particles to a fresh random place; whether any.

        The closest point of a convex corner or crease catches a whole cone of goals, so
        particles pushed over one land on the same point, where their forces vanish (the
        repulsion then spreads the reseeded one)."""
        x, spacing = self.x, self.spacing
        d, jj = cKDTree(x).query(x, k=2, workers=self.workers)
        stuck = (d[:, 1] < 0.05 * spacing) & (np.arange(self.n) > jj[:, 1])
        stuck[:self.fixed] = False
        if not stuck.any():
            return False
        self.reseeded += int(stuck.sum())
        x[stuck], self.normal[stuck], h_new = self.dom.project(
            self.dom.random_points(int(stuck.sum())), with_lengths=True)
        spacing[stuck] = self.dom.scale * h_new
        return True


class Particle(DualMethod):
    """Ours: Gaussian-repulsion particles on the surface + restricted-Voronoi dual (the paper's
    Particle [43] row). Parameters are those of :func:`particle_remesh`."""

    info = get_info("particle")
    run = staticmethod(particle_remesh)


class ParticleAdaptive(Particle):
    """Ours: particles whose spacing follows our CSF sizing field."""

    info = get_info("particle-adaptive")
    adaptive = True
