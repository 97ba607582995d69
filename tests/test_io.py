"""remeshbench.io: round trips in every format, the quirks we accept, and a typed error for every bad file."""

from pathlib import Path

import numpy as np
import pytest

from remeshbench.errors import MeshFileError
from remeshbench.io import read_mesh, write_mesh

SHARED = Path(__file__).resolve().parents[1].parent / "shared"


def tetra():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64) + 0.1234567890123
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int64)
    return V, F


@pytest.mark.parametrize(
    "name,ascii", [("m.obj", False), ("m.off", False), ("m.ply", False), ("m.ply", True)]
)
def test_round_trip_exact(tmp_path, name, ascii):
    V, F = tetra()
    p = write_mesh(tmp_path / name, V, F, ascii=ascii)
    m = read_mesh(p)
    assert m.vertices.dtype == np.float64 and m.faces.dtype == np.int64
    np.testing.assert_array_equal(m.vertices, V)  # bit-exact, order kept
    np.testing.assert_array_equal(m.faces, F)
    assert m.format == name.split(".")[1] and m.path == str(p) and m.notes == []
    v2, f2 = m  # tuple unpacking works
    assert v2 is m.vertices


@pytest.mark.parametrize("ascii", [False, True])
def test_stl_round_trip_merges_corners(tmp_path, ascii):
    V, F = tetra()
    m = read_mesh(write_mesh(tmp_path / "m.stl", V, F, ascii=ascii))
    assert m.encoding == ("ascii" if ascii else "binary")
    assert m.vertices.shape == (4, 3) and m.faces.shape == (4, 3)
    np.testing.assert_allclose(m.vertices[m.faces], V[F], atol=1e-6)  # float32 in binary STL
    assert any("merged 12 STL corners into 4" in n for n in m.notes)


def test_modelnet_header_quirk(tmp_path):
    p = tmp_path / "chair_0001.off"
    p.write_text("OFF4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n")
    m = read_mesh(p)
    assert m.vertices.shape == (4, 3) and m.faces.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert any("ModelNet" in n for n in m.notes)


def test_off_variants_comments_and_colours(tmp_path):
    p = tmp_path / "c.off"
    p.write_text(
        "COFF\n# a comment\n4 1 0\n0 0 0 255 0 0 255\n1 0 0 255 0 0 255\n"
        "1 1 0 255 0 0 255\n0 1 0 255 0 0 255\n4 0 1 2 3 10 20 30\n"
    )
    m = read_mesh(p)
    assert m.faces.tolist() == [[0, 1, 2], [0, 2, 3]] and m.n_polygons_triangulated == 1
    assert any("triangulated" in n for n in m.notes)


def test_polygons_fan_triangulated_and_reported(tmp_path):
    p = tmp_path / "poly.obj"
    p.write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
        "f 1/1/1 2/2/2 3/3/3 4/4/4\nf -5 -2 -1\n"  # a quad with t/n, a triangle with relative indices
    )
    m = read_mesh(p)
    assert m.faces.tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 4]]
    assert m.n_polygons_triangulated == 1
    assert any("1 polygon(s)" in n for n in m.notes)
    with pytest.raises(MeshFileError, match="triangulate=False"):
        read_mesh(p, triangulate=False)


def test_ply_ascii_ragged_polygons(tmp_path):
    p = tmp_path / "r.ply"
    p.write_text(
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 2 0\n4 0 1 2 3\n3 1 4 2\n"
    )
    m = read_mesh(p)
    assert m.faces.tolist() == [[0, 1, 2], [0, 2, 3], [1, 4, 2]] and m.n_polygons_triangulated == 1


def test_ply_binary_ragged_polygons(tmp_path):
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 2, 0]], "<f4")
    head = (
        "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
        "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
    )
    body = V.tobytes() + bytes([3]) + np.array([1, 4, 2], "<i4").tobytes()
    body += bytes([4]) + np.array([0, 1, 2, 3], "<i4").tobytes()
    p = tmp_path / "rb.ply"
    p.write_bytes(head.encode() + body)
    m = read_mesh(p)
    assert m.faces.tolist() == [[1, 4, 2], [0, 1, 2], [0, 2, 3]]


# ------------------------------------------------------------------------------------- bad files


def expect(path, pattern):
    with pytest.raises(MeshFileError, match=pattern) as info:
        read_mesh(path)
    assert info.value.path == str(path) and str(path) in str(info.value)
    return info.value


def test_missing_file(tmp_path):
    expect(tmp_path / "nope.obj", "does not exist")


@pytest.mark.parametrize("ext", ["obj", "off", "ply", "stl"])
def test_empty_file(tmp_path, ext):
    p = tmp_path / f"e.{ext}"
    p.write_bytes(b"")
    expect(p, "empty")


def test_unknown_extension(tmp_path):
    p = tmp_path / "m.xyz"
    p.write_text("1 2 3\n")
    expect(p, r"unknown mesh format '\.xyz'")


def test_wrong_extension(tmp_path):
    V, F = tetra()
    src = write_mesh(tmp_path / "m.obj", V, F)
    for ext, pat in [("ply", "no 'ply' magic"), ("off", "no OFF header"), ("stl", "truncated|STL")]:
        p = tmp_path / f"really_obj.{ext}"
        p.write_bytes(src.read_bytes())
        expect(p, pat)


def test_truncated_off(tmp_path):
    p = tmp_path / "t.off"
    p.write_text("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n")
    expect(p, "truncated: header declares 4 faces, file holds only 1")
    p.write_text("OFF\n4 4 0\n0 0 0\n")
    expect(p, "truncated: header declares 4 vertices")


@pytest.mark.parametrize("ascii", [False, True])
def test_truncated_ply(tmp_path, ascii):
    V, F = tetra()
    p = write_mesh(tmp_path / "t.ply", V, F, ascii=ascii)
    p.write_bytes(p.read_bytes()[:-7])
    expect(p, "truncated")
    p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2])
    expect(p, "truncated")


def test_truncated_stl(tmp_path):
    V, F = tetra()
    p = write_mesh(tmp_path / "t.stl", V, F)
    p.write_bytes(p.read_bytes()[:-60])
    expect(p, "truncated: header declares 4 triangles")
    q = write_mesh(tmp_path / "a.stl", V, F, ascii=True)
    q.write_text(q.read_text()[:-150])
    expect(q, "truncated")


@pytest.mark.parametrize("ext", ["obj", "off", "ply"])
def test_binary_garbage(tmp_path, ext):
    rng = np.random.default_rng(0)
    p = tmp_path / f"g.{ext}"
    p.write_bytes(rng.integers(0, 256, 4096, dtype=np.uint8).tobytes())
    expect(p, "binary|magic|not an|OFF")


def test_nan_coordinates(tmp_path):
    p = tmp_path / "n.obj"
    p.write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
    # the file's own numbering: OBJ counts from 1, OFF from 0; the line where the vertex is
    expect(p, "NaN/inf coordinates, first: line 2: vertex 2$")
    q = tmp_path / "n.off"
    q.write_text("OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n")
    expect(q, "first: line 4: vertex 1$")


def test_index_out_of_range(tmp_path):
    p = tmp_path / "r.off"
    p.write_text("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 7\n")
    expect(p, r"line 7: face 1 has vertex index 7 out of range 0\.\.2 ")


def test_no_faces(tmp_path):
    p = tmp_path / "pc.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    expect(p, "no faces")


def test_degenerate_face_record(tmp_path):
    p = tmp_path / "d.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n")
    expect(p, "line 4: face 1 has 2 corner")


def test_write_rejects_bad_arrays(tmp_path):
    V, F = tetra()
    with pytest.raises(MeshFileError, match="out of range"):
        write_mesh(tmp_path / "x.obj", V, F + 10)
    with pytest.raises(MeshFileError, match="shape"):
        write_mesh(tmp_path / "x.obj", V[:, :2], F)
    with pytest.raises(MeshFileError, match="unknown mesh format"):
        write_mesh(tmp_path / "x.vtk", V, F)


def test_shared_hand_reads_in_file_order():
    hand = SHARED / "data" / "hand.obj"
    if not hand.exists():
        pytest.skip("shared data absent")
    m = read_mesh(hand)
    assert m.vertices.shape == (20470, 3) and m.faces.shape == (40936, 3)
    first = next(ln for ln in hand.read_text().splitlines() if ln.startswith("v "))
    np.testing.assert_array_equal(m.vertices[0], [float(t) for t in first.split()[1:4]])


def test_ply_big_endian_extra_properties_and_element_order(tmp_path):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], ">f8")
    head = (
        "ply\nformat binary_big_endian 1.0\ncomment faces first\n"
        "element face 4\nproperty list uint8 uint32 vertex_index\nproperty uchar flags\n"
        "element vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\n"
        "end_header\n"
    )
    F = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    body = b"".join(bytes([3]) + np.array(f, ">u4").tobytes() + bytes([7]) for f in F)
    body += b"".join(v.tobytes() + bytes([255]) for v in V)
    p = tmp_path / "be.ply"
    p.write_bytes(head.encode() + body)
    m = read_mesh(p)
    assert m.encoding == "binary_big_endian" and m.faces.tolist() == F
    np.testing.assert_array_equal(m.vertices, V.astype(float))


def test_ply_point_cloud_has_no_faces(tmp_path):
    p = tmp_path / "pc.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                 "property float z\nend_header\n0 0 0\n1 1 1\n")
    expect(p, "no faces")


def test_binary_stl_starting_with_solid(tmp_path):
    # some exporters write "solid" into the binary header: the size check must win
    V, F = tetra()
    p = write_mesh(tmp_path / "s.stl", V, F)
    data = bytearray(p.read_bytes())
    data[:5] = b"solid"
    p.write_bytes(bytes(data))
    m = read_mesh(p)
    assert m.encoding == "binary" and m.faces.shape == (4, 3)


def test_crlf_and_comments_obj(tmp_path):
    p = tmp_path / "crlf.obj"
    p.write_bytes(b"# c\r\nmtllib x.mtl\r\no thing\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nvn 0 0 1\r\nusemtl m\r\nf 1//1 2//1 3//1\r\nl 1 2\r\n")
    m = read_mesh(p)
    assert m.faces.tolist() == [[0, 1, 2]] and any("line/point" in n for n in m.notes)


from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    name=st.sampled_from(["m.obj", "m.off", "m.ply", "m.stl", "a.ply", "a.stl"]),
    cut=st.floats(0, 1),
    flips=st.lists(st.tuples(st.floats(0, 1), st.integers(0, 255)), max_size=4),
)
def test_damaged_files_only_raise_mesh_file_error(tmp_path, name, cut, flips):
    V, F = tetra()
    p = write_mesh(tmp_path / name, V, F, ascii=name.startswith("a"))
    data = bytearray(p.read_bytes())
    for where, byte in flips:
        data[int(where * (len(data) - 1))] = byte
    p.write_bytes(bytes(data[: max(1, int(cut * len(data)))]))
    try:
        m = read_mesh(p)
    except MeshFileError as err:
        assert err.path == str(p)
    else:  # whatever was read is a valid indexed triangle mesh
        assert m.faces.ndim == 2 and m.faces.shape[1] == 3 and len(m.faces) > 0
        assert m.faces.min() >= 0 and m.faces.max() < len(m.vertices)
        assert np.isfinite(m.vertices).all()


# ------------------------------------------- messages name the file's own numbers and lines


def test_obj_index_out_of_range_is_one_based_with_its_line(tmp_path):
    p = tmp_path / "r.obj"
    # comments and other records shift the lines: the message must count file lines, not records
    p.write_text("# a comment\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\n\nf 1 2 3\nf 1 3 4\n")
    e = expect(p, r"line 8: face 2 has vertex index 4 out of range 1\.\.3 \(1 such")
    assert "index 3 " not in str(e)  # not the 0-based value


@pytest.mark.parametrize("name, text, pattern", [
    # a negative (relative) OBJ index is shown as written
    ("neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -3\nf -1 -2 -9\n",
     r"line 5: face 2 has vertex index -9 out of range"),
    # a quad before the bad face: after triangulation it is triangle 3, in the file face 2
    ("q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1 2 5\n",
     r"line 6: face 2 has vertex index 5 out of range 1\.\.4"),
    ("b.obj", "v 0 0 0\nv 1 zero 0\n", r"line 2: vertex is not numeric"),
])
def test_obj_messages_use_the_files_numbers(tmp_path, name, text, pattern):
    p = tmp_path / name
    p.write_text(text)
    expect(p, pattern)


def test_off_face_errors_name_their_line(tmp_path):
    p = tmp_path / "f.off"
    p.write_text("OFF\n# counts\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n4 0 1 2\n")
    expect(p, r"line 8: face 1 declares 4 corners but lists 3")
    p.write_text("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 x 2\n")
    expect(p, r"line 7: face 1 is not a list of integers")
    p.write_text("OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n")
    expect(p, r"line 4: vertex 1 is not numeric")


def test_ply_ascii_errors_name_their_line(tmp_path):
    head = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n")
    p = tmp_path / "a.ply"
    p.write_text(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n")
    expect(p, r"line 14: face 1 has vertex index 3 out of range 0\.\.2")
    p.write_text(head + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n")
    expect(p, r"first: line 11: vertex 1$")


def test_ply_binary_names_the_record(tmp_path):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "<f4")
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
            "property float y\nproperty float z\nelement face 2\n"
            "property list uchar int vertex_indices\nend_header\n")
    body = V.tobytes()
    for tri in ([0, 1, 2], [0, 5, 2]):
        body += bytes([3]) + np.array(tri, "<i4").tobytes()
    p = tmp_path / "b.ply"
    p.write_bytes(head.encode() + body)
    e = expect(p, r": face 1 has vertex index 5 out of range 0\.\.2")
    assert "line" not in e.problem  # a binary file has no lines to name


def test_stl_nan_names_the_facet(tmp_path):
    tri = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 1, 0], [np.nan, 0, 1]]])
    dt = np.dtype([("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
    rec = np.zeros(2, dt)
    rec["corners"] = tri
    p = tmp_path / "n.stl"
    p.write_bytes(b" " * 80 + np.uint32(2).tobytes() + rec.tobytes())
    expect(p, r"first: a corner of facet 2$")
