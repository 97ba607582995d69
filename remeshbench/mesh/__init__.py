"""Mesh primitives: the bottom layer every topic builds on (as PMP's algorithms sit on one
``SurfaceMesh`` and trimesh's topics on ``grouping`` / ``geometry``).

- :mod:`.edges` -- half-edges, edge keys, unique edges, twins, fans;
- :mod:`.geometry` -- face cross products, areas and normals, vertex areas, the bounding box,
  the triangle quality Q (Eq. 9);
- :mod:`.topology` -- the one topology summary (datasets record it, metrics read validity from it);
- :mod:`.cleaning` -- explicit, reported cleaning (duplicates, degenerate faces);
- :mod:`.checks` -- the input checks of a method (shapes, dtypes, NaN, index range);
- :mod:`.portable_math` -- sin / cos / exp / atan2 and row dot products with the same bits on
  every CPU (no libm, no SIMD dispatch, no BLAS), for the procedural meshes.

Arrays in, arrays out (``vertices : (n, 3) float``, ``faces : (m, 3) int``); nothing here imports
remeshbench beyond :mod:`remeshbench.errors` (docs/architecture.md).
"""

from __future__ import annotations

from .checks import clean_mesh, validate_mesh
from .cleaning import CleanReport, clean, count_phrases
from .edges import (edge_ids, fan_labels, glued_pairs, halfedge_twins, halfedges, next_corner,
                    pair_keys, unique_edges)
from .geometry import (bbox_diagonal, edge_lengths, face_areas, face_cross, face_normals,
                       triangle_quality, vertex_areas)
from .topology import summary

__all__ = ["validate_mesh", "clean_mesh", "CleanReport", "clean", "count_phrases", "pair_keys",
           "halfedges", "unique_edges", "edge_ids", "halfedge_twins", "glued_pairs",
           "fan_labels", "next_corner", "face_cross", "face_areas", "face_normals",
           "vertex_areas", "bbox_diagonal", "edge_lengths", "triangle_quality", "summary"]
