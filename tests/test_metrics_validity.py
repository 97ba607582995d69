"""Validity counts on hand-made meshes with one known defect each."""

import numpy as np
import trimesh

from remeshbench.metrics.validity import validity

TET_V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
TET_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])  # outward


def _ico(sub=2):
    m = trimesh.creation.icosphere(subdivisions=sub)
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_closed_sphere_is_valid():
    v, f = _ico()
    r = validity(v, f)
    assert r["watertight"] and r["edge_manifold"] and r["vertex_manifold"]
    assert r["euler"] == 2 and r["genus"] == 0 and r["components"] == 1
    assert r["boundary_loops"] == r["boundary_edges"] == 0
    assert r["duplicate_faces"] == r["degenerate_faces"] == r["orientation_errors"] == 0
    assert r["edges"] == 3 * len(f) // 2


def test_torus_genus_one():
    m = trimesh.creation.torus(major_radius=1.0, minor_radius=0.3)
    r = validity(np.asarray(m.vertices), np.asarray(m.faces))
    assert r["euler"] == 0 and r["genus"] == 1 and r["watertight"]


def test_non_manifold_edge():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]])
    f = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])  # three faces on edge (0, 1)
    r = validity(v, f)
    assert r["nonmanifold_edges"] == 1 and not r["edge_manifold"] and not r["watertight"]
    assert r["boundary_edges"] == 6


def test_non_manifold_vertex_bowtie_of_two_tetrahedra():
    v = np.concatenate([TET_V, TET_V[1:] * -1])  # second tetrahedron mirrored through vertex 0
    f2 = TET_F.copy()
    f2[f2 > 0] += 3
    f = np.concatenate([TET_F, f2[:, ::-1]])
    r = validity(v, f)
    assert r["edge_manifold"] and r["watertight"]
    assert not r["vertex_manifold"] and r["nonmanifold_vertices"] == 1
    assert r["components"] == 1 and np.isnan(r["genus"])


def test_open_patch_and_open_tube_boundary_loops():
    # a square of 2 triangles: one loop of 4 boundary edges
    v = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    r = validity(v, np.array([[0, 1, 2], [0, 2, 3]]))
    assert r["boundary_loops"] == 1 and r["boundary_edges"] == 4 and not r["watertight"]
    # an open cylinder: two loops, Euler characteristic 0
    n = 12
    ang = np.arange(n) * 2 * np.pi / n
    ring = np.stack([np.cos(ang), np.sin(ang)], 1)
    tv = np.concatenate([np.c_[ring, np.zeros(n)], np.c_[ring, np.ones(n)]])
    i = np.arange(n)
    j = (i + 1) % n
    tf = np.concatenate([np.stack([i, j, i + n], 1), np.stack([j, j + n, i + n], 1)])
    r = validity(tv, tf)
    assert r["boundary_loops"] == 2 and r["boundary_edges"] == 2 * n and r["euler"] == 0
    assert r["vertex_manifold"] and r["edge_manifold"]


def test_duplicated_face_any_order():
    f = np.concatenate([TET_F, TET_F[[2]][:, ::-1], TET_F[[1]][:, [1, 2, 0]]])
    r = validity(TET_V, f)
    assert r["duplicate_faces"] == 2
    assert r["nonmanifold_edges"] == 5  # edges of the two duplicated faces (one edge shared)


def test_degenerate_and_unreferenced():
    v = np.concatenate([TET_V, [[2.0, 0, 0], [5, 5, 5]]])  # vertex 4 collinear, vertex 5 unused
    f = np.concatenate([TET_F, [[0, 1, 4], [1, 1, 2]]])
    r = validity(v, f)
    assert r["degenerate_faces"] == 2 and r["unreferenced_vertices"] == 1
    assert r["vertices"] == 6 and r["faces"] == 6


def test_flipped_faces_against_reference_normals():
    v, f = _ico()
    normals = np.asarray(trimesh.Trimesh(v, f, process=False).face_normals)
    flipped = f.copy()
    flipped[:7] = flipped[:7, ::-1]
    r = validity(v, flipped, reference_normals=normals)
    assert r["flipped_faces"] == 7 and r["share_flipped"] == 7 / len(f)
    assert r["orientation_errors"] > 0
    assert validity(v, f, reference_normals=normals)["flipped_faces"] == 0


def test_components_and_target():
    v, f = _ico(1)
    v2 = np.concatenate([v, v + 5])
    f2 = np.concatenate([f, f + len(v)])
    r = validity(v2, f2, target_vertices=len(v))
    assert r["components"] == 2 and r["euler"] == 4 and r["genus"] == 0
    assert r["vertex_ratio"] == 2.0 and r["target_vertices"] == len(v)


def test_open_bowtie_vertex_and_single_fan_boundary_vertex():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]])
    bowtie = validity(v, np.array([[0, 1, 2], [0, 3, 4]]))
    assert bowtie["nonmanifold_vertices"] == 1 and not bowtie["vertex_manifold"]
    assert bowtie["edge_manifold"] and bowtie["components"] == 1
    fan = validity(v, np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4]]))  # open fan around vertex 0
    assert fan["vertex_manifold"] and fan["boundary_loops"] == 1


def test_inconsistent_winding_is_an_invalid_output_reason():
    # the runner's and `remesh`'s invalid_output judgement (validity_problems) names faces wound
    # against their neighbours; a consistently oriented mesh, either way round, is not judged
    from remeshbench.metrics.validity import validity_problems

    v, f = _ico()
    assert validity_problems(validity(v, f)) == ""
    assert validity_problems(validity(v, f[:, ::-1])) == ""  # all inward: consistent
    mixed = f.copy()
    mixed[::2] = mixed[::2, ::-1]
    why = validity_problems(validity(v, mixed))
    assert "edges between faces wound against each other" in why
    assert why.split()[0] == str(validity(v, mixed)["orientation_errors"])
