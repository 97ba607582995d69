"""Adapters for the picture tests (loaded as "module:Class" in a child process)."""

import numpy as np

from remeshbench.methods.base import Method, RemeshOutput


def fin(vertices, faces):
    """The mesh with one more face on the edge (faces[0][0], faces[0][1]), towards a new vertex
    off the surface: that edge then has three faces (a non-manifold edge)."""
    vertices, faces = np.asarray(vertices, float), np.asarray(faces, np.int64)
    a, b = faces[0, 0], faces[0, 1]
    centre = vertices.mean(axis=0)
    tip = (vertices[a] + vertices[b]) / 2 + 0.4 * (vertices[a] + vertices[b] - 2 * centre)
    return np.vstack([vertices, tip]), np.vstack([faces, [[a, b, len(vertices)]]])


class Fin(Method):
    """Returns its input with a fin on one edge: ``invalid_output`` with a mesh to draw."""

    def remesh(self, vertices, faces, *, target_vertices=None):
        v, f = fin(vertices, faces)
        return RemeshOutput(v, f, {})
