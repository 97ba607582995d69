"""Independent numpy checks of output validity, used by the remesher tests (never the code
under test): manifoldness, duplicates, zero-area faces, boundary loops, components, Euler."""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


def edges_of(faces):
    return np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)


def summary(vertices, faces) -> dict:
    faces = np.asarray(faces, dtype=np.int64)
    e, counts = np.unique(edges_of(faces), axis=0, return_counts=True)
    boundary = e[counts == 1]
    n = len(vertices)
    # vertex manifold: around each vertex, faces form one fan (connected through shared edges)
    corners = np.repeat(np.arange(len(faces)), 3)
    centre = faces.ravel()
    nxt, prv = faces[:, [1, 2, 0]].ravel(), faces[:, [2, 0, 1]].ravel()
    # two corners at the same vertex are adjacent when they share an edge (centre, other)
    key_a = np.stack([centre, nxt], 1)
    key_b = np.stack([centre, prv], 1)
    keys = np.concatenate([key_a, key_b])
    owner = np.concatenate([np.arange(len(centre))] * 2)
    order = np.lexsort((keys[:, 1], keys[:, 0]))
    ks, os_ = keys[order], owner[order]
    same = (ks[1:] == ks[:-1]).all(1)
    a, b = os_[:-1][same], os_[1:][same]
    g = coo_matrix((np.ones(len(a)), (a, b)), shape=(len(centre), len(centre)))
    _, label = connected_components(g, directed=False)
    fans = len(np.unique(np.stack([centre, label], 1), axis=0))
    used = np.unique(centre)
    fg = coo_matrix((np.ones(len(faces) * 2), (faces[:, [0, 1]].ravel(), faces[:, [1, 2]].ravel())),
                    shape=(n, n))
    ncomp, vlabel = connected_components(fg, directed=False)
    components = len(np.unique(vlabel[used]))
    # boundary loops: components of the boundary-edge graph
    if len(boundary):
        bg = coo_matrix((np.ones(len(boundary)), (boundary[:, 0], boundary[:, 1])), shape=(n, n))
        _, blabel = connected_components(bg, directed=False)
        loops = len(np.unique(blabel[np.unique(boundary)]))
    else:
        loops = 0
    tri = np.asarray(vertices)[faces]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    directed = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    return {
        "edge_manifold": bool(counts.max() <= 2),
        "oriented": len(np.unique(directed, axis=0)) == len(directed),
        "vertex_manifold": fans == len(used),
        "duplicate_faces": int(len(faces) - len(np.unique(np.sort(faces, 1), axis=0))),
        "zero_area_faces": int((np.linalg.norm(cross, axis=1) <= 1e-14 * np.max(
            np.sum((tri - np.roll(tri, 1, 1)) ** 2, 2), 1)).sum()),
        "boundary_loops": loops,
        "components": components,
        "euler": int(len(used) - len(e) + len(faces)),
        "unreferenced": int(n - len(used)),
    }


def assert_valid_like(vertices, faces, reference: dict) -> dict:
    s = summary(vertices, faces)
    assert s["edge_manifold"], "non-manifold edge"
    assert s["vertex_manifold"], "non-manifold vertex"
    assert s["oriented"], "inconsistent orientation"
    assert s["duplicate_faces"] == 0
    assert s["zero_area_faces"] == 0
    assert s["unreferenced"] == 0
    for key in ("boundary_loops", "components", "euler"):
        assert s[key] == reference[key], f"{key}: {s[key]} != {reference[key]}"
    return s


def flipped_against(reference_v, reference_f, v, f):
    """Output faces whose normal opposes the normal of the reference face closest to their
    centroid (exact closest points by trimesh, independent of the core's AABB tree)."""
    import trimesh

    ref = trimesh.Trimesh(reference_v, reference_f, process=False)
    centroids = v[f].mean(1)
    _, _, face_index = trimesh.proximity.closest_point(ref, centroids)
    normals = np.cross(v[f][:, 1] - v[f][:, 0], v[f][:, 2] - v[f][:, 0])
    return int((np.einsum("ij,ij->i", normals, ref.face_normals[face_index]) < 0).sum())


def max_distance_to(reference_v, reference_f, v) -> float:
    """Largest distance of the points ``v`` (k, 3) to the reference surface, over its bounding-box
    diagonal (exact closest points by trimesh)."""
    import trimesh

    ref = trimesh.Trimesh(reference_v, reference_f, process=False)
    dist = trimesh.proximity.closest_point(ref, np.asarray(v, float))[1]
    return float(np.abs(dist).max() / np.linalg.norm(np.ptp(np.asarray(reference_v), axis=0)))

