"""The metric columns of a record: for every key of :func:`remeshbench.metrics.evaluate`'s row,
which direction is better, its unit and a one-line definition.

Part of the results layer because it is the schema of a record's metric columns: the store writes
exactly these columns, comparisons judge them by their direction, tables print their units; the
metrics package computes them (``remeshbench.metrics.METRICS`` is this same dict, and a test checks
that ``evaluate`` fills exactly these keys). A new metric is one row here plus its computation.
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["MetricInfo", "METRICS", "HIGHER", "LOWER", "NONE"]

HIGHER, LOWER, NONE = "higher", "lower", None


class MetricInfo(NamedTuple):
    """One metric: ``direction`` is ``"higher"``, ``"lower"`` or ``None`` (informational, or
    "closer to the original/target is better", which a comparison must handle itself)."""

    name: str
    direction: str | None
    unit: str
    description: str


_DIAG = "fraction of the original's bbox diagonal"
_ABS = "length unit of the meshes"

_ROWS = [
    ("Hd", LOWER, _DIAG, "symmetric Hausdorff distance over area-uniform samples + vertices of "
                         "both surfaces (headline Hd)"),
    ("Md", LOWER, _DIAG, "mean distance from area-uniform samples of the remeshed surface to the "
                         "original (Eq. 8's direction; headline Md)"),
    ("Md_sym", LOWER, _DIAG, "mean distance over the samples of both directions"),
    ("RMS_sym", LOWER, _DIAG, "root-mean-square distance over the samples of both directions"),
    ("Hd_o2r", LOWER, _DIAG, "max distance, original samples + vertices -> remeshed surface"),
    ("Hd_r2o", LOWER, _DIAG, "max distance, remeshed samples + vertices -> original surface"),
    ("Hd_vertex", LOWER, _DIAG, "paper's Eq. 7: symmetric vertex-to-surface Hausdorff distance"),
    ("Md_vertex", LOWER, _DIAG, "paper's Eq. 8: mean remeshed-vertex-to-original distance"),
]
_ROWS += [(name + "_abs", d, _ABS, desc + " (absolute)") for name, d, _, desc in list(_ROWS)]
_ROWS += [
    ("Q_avg", HIGHER, "1", "mean triangle quality Q = 6/sqrt(3) S/(p h) (Eq. 9)"),
    ("Q_min", HIGHER, "1", "minimum triangle quality Q"),
    ("min_angle_deg", HIGHER, "degree", "smallest interior angle of the mesh"),
    ("mean_min_angle_deg", HIGHER, "degree", "mean over faces of the face's smallest angle"),
    ("max_angle_deg", LOWER, "degree", "largest interior angle of the mesh"),
    ("share_angle_lt30", LOWER, "1", "share of faces with an interior angle < 30 degrees"),
    ("share_obtuse", LOWER, "1", "share of faces with an interior angle > 90 degrees"),
    ("share_valence6", HIGHER, "1", "share of interior vertices with valence 6"),
    ("spearman_area_curvature", LOWER, "1", "Spearman rho between face curvature (Eq. 1 on the "
                                            "original) and face area; negative = adaptive"),
    ("monotone_share", HIGHER, "1", "share of consecutive equal-count curvature bins where the "
                                    "mean normalised area decreases"),
    ("vertices", NONE, "count", "vertices of the remeshed mesh"),
    ("faces", NONE, "count", "faces of the remeshed mesh"),
    ("target_vertices", NONE, "count", "vertex count asked for"),
    ("vertex_ratio", NONE, "1", "vertices / target_vertices (1 is best)"),
    ("unreferenced_vertices", LOWER, "count", "vertices used by no face"),
    ("nan_vertices", LOWER, "count", "vertices with non-finite or huge (> 1e18) coordinates"),
    ("bad_index_faces", LOWER, "count", "faces with a vertex index out of range"),
    ("edges", NONE, "count", "distinct undirected edges"),
    ("nonmanifold_edges", LOWER, "count", "edges with more than two faces"),
    ("edge_manifold", HIGHER, "bool", "no edge has more than two faces"),
    ("nonmanifold_vertices", LOWER, "count", "vertices whose faces form more than one fan"),
    ("vertex_manifold", HIGHER, "bool", "every vertex's faces form a single fan"),
    ("boundary_edges", NONE, "count", "edges with one face"),
    ("boundary_loops", NONE, "count", "connected chains of boundary edges"),
    ("watertight", HIGHER, "bool", "every edge has exactly two faces"),
    ("orientation_errors", LOWER, "count", "two-face edges both faces traverse the same way"),
    ("duplicate_faces", LOWER, "count", "faces with the vertex set of an earlier face"),
    ("degenerate_faces", LOWER, "count", "faces with a repeated index or ~zero area"),
    ("components", NONE, "count", "connected components (over shared vertices)"),
    ("euler", NONE, "1", "Euler characteristic V - E + F (referenced vertices)"),
    ("genus", NONE, "1", "genus (closed manifold meshes only, else NaN)"),
    ("euler_original", NONE, "1", "Euler characteristic of the original"),
    ("euler_kept", HIGHER, "bool", "euler == euler_original"),
    ("flipped_faces", LOWER, "count", "faces whose normal opposes the original's at the centroid's "
                                      "closest point"),
    ("share_flipped", LOWER, "1", "flipped_faces / faces"),
    ("reason", NONE, "text", "why geometric fields are NaN or a family failed; empty if none"),
]

#: name -> MetricInfo for every key of the evaluate row.
METRICS: dict[str, MetricInfo] = {row[0]: MetricInfo(*row) for row in _ROWS}
