"""Reading and writing triangle-mesh files: OBJ, PLY (ascii and binary), OFF, STL (ascii and binary).

The readers are our own small numpy parsers, not trimesh's or meshio's, for three reasons: the vertex
order of the file is kept exactly (metrics compare per-vertex values with other programs' output),
every malformed file gives a :class:`~remeshbench.errors.MeshFileError` that names the file and the
problem, and what was changed on the way in (polygons triangulated, STL corners merged) is reported
in :attr:`MeshData.notes` rather than done silently.

Choices (documented because the formats leave them open):

- Polygons with more than three corners are fan-triangulated from their first corner
  (``(0, i, i+1)``), which is exact for convex polygons; ``read_mesh(..., triangulate=False)``
  raises instead.
- OFF headers are accepted with the usual prefixes (``COFF``, ``NOFF``, ``STOFF`` ...) and in the
  broken form of ModelNet, where the counts follow ``OFF`` on the same line (``OFF490 518 0``).
- OBJ reads only ``v`` and ``f`` records (``f`` corners may be ``i``, ``i/t``, ``i//n``, ``i/t/n``,
  negative = relative); lines, points, normals, texture coordinates and materials are ignored and
  mentioned in the notes when present.
- STL stores every triangle with its own three corners; corners with bit-identical coordinates are
  merged (first occurrence order), so the result is an indexed mesh.
- Error messages name vertices, faces and indices as the file numbers them: OBJ counts vertices
  and faces from 1 (as its indices do) and shows a face's indices as written (negative ones too),
  OFF and PLY count from 0 (as their indices do), STL facets count from 1; text formats add the
  line number (``hand.obj: line 812: face 301 has vertex index 97 out of range 1..96``).
- Writing: OBJ and OFF as text with 17 significant digits (exact round trip), PLY as binary
  little-endian (``ascii=True`` for text), STL as binary float32 (its format has no float64).
"""

from __future__ import annotations

import os
import re
import struct
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import MeshFileError

__all__ = ["MeshData", "read_mesh", "write_mesh", "check_output_path", "SUPPORTED_FORMATS",
           "format_of"]

SUPPORTED_FORMATS = ("obj", "ply", "off", "stl")


@dataclass
class MeshData:
    """A mesh read from a file.

    Attributes
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
        Triangles, indices into ``vertices``.
    path : str
        The file read.
    format : str
        ``"obj"``, ``"ply"``, ``"off"`` or ``"stl"``; PLY and STL add ``"-ascii"``/``"-binary"`` in
        :attr:`encoding`.
    encoding : str
        ``"ascii"`` or ``"binary"`` (binary PLY: ``"binary_little_endian"``/``"binary_big_endian"``).
    n_polygons_triangulated : int
        How many faces of the file had more than three corners (each was fan-triangulated).
    notes : list of str
        Human-readable account of everything done beyond copying numbers.
    """

    vertices: np.ndarray
    faces: np.ndarray
    path: str
    format: str
    encoding: str = "ascii"
    n_polygons_triangulated: int = 0
    notes: list = field(default_factory=list)

    def __iter__(self):  # ``V, F = read_mesh(p)`` works too
        return iter((self.vertices, self.faces))


def format_of(path) -> str:
    """The format name for ``path``'s extension (case-insensitive); MeshFileError when unknown."""
    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in SUPPORTED_FORMATS:
        raise MeshFileError(
            path, f"unknown mesh format '.{ext}' (supported: {', '.join(SUPPORTED_FORMATS)})"
        )
    return ext


# ----------------------------------------------------------------------------------------------
# reading


#: Environment variable with the largest mesh file the readers load, in bytes (default 1 GiB:
#: a 1M-vertex OBJ is about 80 MB). A larger file is refused before it is read into memory.
MAX_FILE_BYTES_ENV = "REMESHBENCH_MAX_FILE_BYTES"


def max_file_bytes() -> int:
    """The readers' size limit in bytes (:data:`MAX_FILE_BYTES_ENV`, default 1 GiB)."""
    try:
        return int(os.environ.get(MAX_FILE_BYTES_ENV, 1024**3))
    except ValueError:
        return 1024**3


def _file_size(path: Path) -> int:
    try:
        return path.stat().st_size
    except OSError:
        return 0  # the read below reports why


def read_mesh(path, *, triangulate: bool = True) -> MeshData:
    """Read a triangle mesh from an OBJ, PLY, OFF or STL file.

    Parameters
    ----------
    path : str or Path
        The format is taken from the extension; the content must match it.
    triangulate : bool
        Fan-triangulate faces with more than three corners (recorded in ``notes``); if False such a
        face raises MeshFileError.

    Returns
    -------
    MeshData
        ``vertices (n, 3) float64``, ``faces (m, 3) int64``, ``format``, ``notes``.

    Raises
    ------
    MeshFileError
        The file is missing, unreadable, larger than :func:`max_file_bytes`, empty, truncated (fewer vertices or faces than its header
        declares), not of the format its extension says, has non-finite coordinates, a face index
        out of range, a face with fewer than three corners, or no faces at all.
    """
    path = Path(path)
    fmt = format_of(path)
    if not path.exists():
        raise MeshFileError(path, "file does not exist")
    if path.is_dir():
        raise MeshFileError(path, "is a directory, not a mesh file")
    limit, size = max_file_bytes(), _file_size(path)
    if size > limit:
        raise MeshFileError(path, f"file is {size / 1024**3:.2f} GiB, over the readers' limit of "
                                  f"{limit / 1024**3:.2f} GiB (set {MAX_FILE_BYTES_ENV} to raise it)")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise MeshFileError(path, f"cannot read: {exc.strerror or exc}") from exc
    if not data.strip():
        raise MeshFileError(path, "file is empty")

    reader = {"obj": _read_obj, "ply": _read_ply, "off": _read_off, "stl": _read_stl}[fmt]
    try:
        vertices, polygons, encoding, notes, where = reader(path, data)
    except MeshFileError:
        raise
    except (ValueError, IndexError, struct.error, UnicodeDecodeError) as exc:
        raise MeshFileError(path, f"malformed {fmt.upper()} file: {exc}") from exc
    faces, n_poly = _triangulate(path, polygons, triangulate, where)
    if n_poly:
        notes.append(f"{n_poly} polygon(s) with more than 3 corners fan-triangulated")
    _validate(path, vertices, polygons, where)
    return MeshData(
        vertices=vertices,
        faces=faces,
        path=str(path),
        format=fmt,
        encoding=encoding,
        n_polygons_triangulated=n_poly,
        notes=notes,
    )


class _Where:
    """Names a vertex, a face or an index of a file in messages the way the file numbers them.

    Parameters
    ----------
    base : int
        What the file counts from (1 for OBJ, 0 for OFF and PLY).
    vertex_lines, face_lines : (n,) int, optional
        1-based line number of each vertex / face record (text formats).
    written : (k,) int, optional
        Every face index as written in the file, in the order of ``_Polygons.flat`` (OBJ, whose
        negative indices are relative).
    face_word : str
        What the format calls a face (``"facet"`` in STL).
    """

    def __init__(self, base=0, vertex_lines=None, face_lines=None, written=None, face_word="face"):
        self.base = base
        self.vertex_lines, self.face_lines = vertex_lines, face_lines
        self.written = written
        self.face_word = face_word

    @staticmethod
    def _line(lines, i) -> str:
        return f"line {int(lines[i])}: " if lines is not None and i < len(lines) else ""

    def vertex(self, i: int) -> str:
        return f"{self._line(self.vertex_lines, i)}vertex {i + self.base}"

    def face(self, j: int) -> str:
        return f"{self._line(self.face_lines, j)}{self.face_word} {j + self.base}"

    def index(self, k: int, value: int) -> str:
        return str(int(self.written[k]) if self.written is not None else int(value) + self.base)

    def index_range(self, n: int) -> str:
        return f"{self.base}..{n - 1 + self.base}" if n else "none (no vertices)"


class _StlWhere(_Where):
    """STL has no vertices of its own: a vertex is named by the first facet that has the corner."""

    def __init__(self, first_corner):
        super().__init__(base=1, face_word="facet")
        self.first_corner = first_corner

    def vertex(self, i: int) -> str:
        return f"a corner of facet {int(self.first_corner[i]) // 3 + 1}"


def _validate(path, vertices: np.ndarray, polys: "_Polygons", where: _Where) -> None:
    if len(vertices) == 0:
        raise MeshFileError(path, "no vertices")
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise MeshFileError(
            path, f"{int(bad.sum())} vertex(es) with NaN/inf coordinates, first: {where.vertex(i)}"
        )
    if len(polys.counts) == 0:
        raise MeshFileError(path, "no faces (a point cloud or line set, not a surface)")
    # on the file's polygons (before triangulation), so the face named is the file's own
    out = (polys.flat < 0) | (polys.flat >= len(vertices))
    if out.any():
        k = int(np.flatnonzero(out)[0])
        j = int(np.searchsorted(np.cumsum(polys.counts), k, side="right"))
        raise MeshFileError(
            path,
            f"{where.face(j)} has vertex index {where.index(k, polys.flat[k])} out of range "
            f"{where.index_range(len(vertices))} ({int(out.sum())} such index(es) in the file)",
        )


class _Polygons:
    """Faces as a flat index array plus per-face corner counts (ragged polygons, no Python lists)."""

    def __init__(self, counts: np.ndarray, flat: np.ndarray):
        self.counts = np.asarray(counts, dtype=np.int64)
        self.flat = np.asarray(flat, dtype=np.int64)

    @classmethod
    def uniform(cls, faces: np.ndarray):
        faces = np.asarray(faces, dtype=np.int64)
        k = faces.shape[1] if faces.ndim == 2 else 3
        return cls(np.full(len(faces), k), faces.reshape(-1))


def _triangulate(path, polys: _Polygons, triangulate: bool, where: _Where):
    counts, flat = polys.counts, polys.flat
    if len(counts) == 0:
        return np.zeros((0, 3), np.int64), 0
    small = np.flatnonzero(counts < 3)
    if len(small):
        raise MeshFileError(
            path, f"{where.face(int(small[0]))} has {int(counts[small[0]])} corner(s); a face needs 3"
        )
    if np.all(counts == 3):
        return flat.reshape(-1, 3), 0
    n_poly = int(np.count_nonzero(counts > 3))
    if not triangulate:
        f = int(np.flatnonzero(counts > 3)[0])
        raise MeshFileError(
            path, f"{where.face(f)} has {int(counts[f])} corners and triangulate=False ({n_poly} polygons)"
        )
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    n_tri = counts - 2
    face_of_tri = np.repeat(np.arange(len(counts)), n_tri)
    # index of each triangle within its polygon: 0 .. k-3
    local = np.arange(n_tri.sum()) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri)
    s = starts[face_of_tri]
    tris = np.stack([flat[s], flat[s + local + 1], flat[s + local + 2]], axis=1)
    return tris, n_poly


def _text(path, data: bytes, fmt: str) -> str:
    if b"\x00" in data[:65536]:
        raise MeshFileError(path, f"binary content (NUL bytes) in what should be a text {fmt} file")
    return data.decode("utf-8", errors="replace")


def _floats(path, what: str, lineno: int, tokens):
    try:
        return [float(t) for t in tokens]
    except ValueError:
        raise MeshFileError(path, f"line {lineno}: {what} is not numeric: {' '.join(tokens)[:60]!r}")


# -- OBJ


def _read_obj(path, data: bytes):
    text = _text(path, data, "OBJ")
    verts, counts, flat, ignored = [], [], [], set()
    vertex_lines, face_lines, written = [], [], []
    for lineno, line in enumerate(text.splitlines(), 1):
        if not line or line[0] == "#":
            continue
        parts = line.split()
        if not parts:
            continue
        tag = parts[0]
        if tag == "v":
            if len(parts) < 4:
                raise MeshFileError(path, f"line {lineno}: vertex needs 3 coordinates: {line[:60]!r}")
            verts.append(_floats(path, "vertex", lineno, parts[1:4]))
            vertex_lines.append(lineno)
        elif tag == "f":
            nv = len(verts)
            corners = []
            for tok in parts[1:]:
                head = tok.split("/", 1)[0]
                try:
                    i = int(head)
                except ValueError:
                    raise MeshFileError(path, f"line {lineno}: bad face index {tok!r}")
                if i == 0:
                    raise MeshFileError(path, f"line {lineno}: face index 0 (OBJ is 1-based)")
                corners.append(i - 1 if i > 0 else nv + i)
                written.append(i)
            counts.append(len(corners))
            flat.extend(corners)
            face_lines.append(lineno)
        elif tag in ("vn", "vt", "vp", "l", "p", "g", "o", "s", "usemtl", "mtllib"):
            if tag in ("l", "p"):
                ignored.add("line/point elements")
        elif len(tag) > 12 or not tag.isprintable() or not tag.isascii():
            raise MeshFileError(path, f"line {lineno}: not an OBJ record: {line[:40]!r}")
    if not verts and not counts:
        raise MeshFileError(path, "no OBJ vertex or face records (not an OBJ file?)")
    notes = [f"ignored {x}" for x in sorted(ignored)]
    V = np.array(verts, dtype=np.float64).reshape(-1, 3)
    where = _Where(1, np.array(vertex_lines), np.array(face_lines), np.array(written, np.int64))
    return V, _Polygons(counts, flat), "ascii", notes, where


# -- OFF

_OFF_HEADER = re.compile(r"^\s*(ST)?(C)?(N)?(4)?(n)?OFF(?=\s|$|[0-9+-])(.*)$", re.DOTALL)


def _read_off(path, data: bytes):
    text = _text(path, data, "OFF")
    lines = [ln.split("#", 1)[0].strip() for ln in text.splitlines()]
    idx = [i for i, ln in enumerate(lines) if ln]  # non-empty line numbers
    if not idx:
        raise MeshFileError(path, "file is empty")
    first = lines[idx[0]]
    m = _OFF_HEADER.match(first)
    if not m:
        raise MeshFileError(path, f"no OFF header (first line {first[:40]!r}); not an OFF file?")
    if m.group(4) or m.group(5):
        raise MeshFileError(path, f"4D/nD OFF variant {first.split()[0]!r} is not supported")
    notes = []
    rest = m.group(6).strip()
    pos = 1
    if rest:  # ModelNet: counts glued to the keyword, e.g. "OFF490 518 0"
        count_line = rest
        notes.append("OFF counts on the header line (ModelNet quirk, e.g. 'OFF490 518 0') accepted")
    else:
        if len(idx) < 2:
            raise MeshFileError(path, "truncated: OFF header without vertex/face counts")
        count_line = lines[idx[1]]
        pos = 2
    try:
        nums = [int(t) for t in count_line.split()[:3]]
    except ValueError:
        raise MeshFileError(path, f"bad OFF counts line {count_line[:40]!r}")
    if len(nums) < 2:
        raise MeshFileError(path, f"bad OFF counts line {count_line[:40]!r}")
    nv, nf = nums[0], nums[1]
    if nv < 0 or nf < 0:
        raise MeshFileError(path, f"negative counts in OFF header: {count_line!r}")
    body = [lines[i] for i in idx[pos:]]
    if len(body) < nv:
        raise MeshFileError(
            path, f"truncated: header declares {nv} vertices, file holds only {len(body)} vertex lines"
        )
    if len(body) < nv + nf:
        raise MeshFileError(
            path,
            f"truncated: header declares {nf} faces, file holds only {len(body) - nv} face lines",
        )
    line_of = np.asarray(idx[pos:], dtype=np.int64) + 1  # 1-based file line of each body line
    where = _Where(0, line_of[:nv], line_of[nv : nv + nf])
    try:
        V = _number_block(body[:nv], float)
    except ValueError:
        V = None
    if V is None:  # ragged (e.g. some lines with colours) or non-numeric: per line, to name it
        rows = []
        for i, ln in enumerate(body[:nv]):
            toks = ln.split()[:3]
            if len(toks) < 3:
                raise MeshFileError(path, f"{where.vertex(i)} needs 3 coordinates: {ln[:60]!r}")
            rows.append(_floats(path, f"vertex {i}", int(line_of[i]), toks))
        V = np.array(rows, dtype=np.float64)
    elif V.shape[1] < 3:
        raise MeshFileError(path, f"OFF vertices have {V.shape[1]} coordinates, need 3")
    V = np.ascontiguousarray(V[:, :3], dtype=np.float64)
    flines = body[nv : nv + nf]
    F = _number_block(flines, np.int64) if nf else np.zeros((0, 4), np.int64)
    if F is not None and (nf == 0 or np.all(F[:, 0] == F.shape[1] - 1)):
        polys = _Polygons.uniform(F[:, 1:])
    else:  # ragged faces or trailing colours: per line
        counts, flat = [], []
        for j, ln in enumerate(flines):
            toks = ln.split()
            try:
                k = int(toks[0])
                corners = [int(t) for t in toks[1 : 1 + k]]
            except ValueError:
                raise MeshFileError(path, f"{where.face(j)} is not a list of integers: {ln[:60]!r}")
            if len(corners) < k:
                raise MeshFileError(path, f"{where.face(j)} declares {k} corners but lists "
                                          f"{len(toks) - 1}")
            counts.append(k)
            flat.extend(corners)
        polys = _Polygons(counts, flat)
    return V, polys, "ascii", notes, where


def _number_block(lines, dtype):
    """Parse equal-length lines of numbers in one numpy call; None if the lines are ragged."""
    if not lines:
        return None
    width = len(lines[0].split())
    arr = np.array(" ".join(lines).split())
    if arr.size != width * len(lines):
        return None
    try:
        return arr.astype(np.float64 if dtype is float else dtype).reshape(len(lines), width)
    except ValueError:
        if dtype is float:
            raise
        return None


# -- PLY

_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip


def _read_ply(path, data: bytes):
    if not data.startswith(b"ply"):
        raise MeshFileError(path, "no 'ply' magic at the start; not a PLY file?")
    end = data.find(b"end_header")
    if end < 0:
        raise MeshFileError(path, "PLY header has no 'end_header' (truncated or not PLY)")
    nl = data.find(b"\n", end)
    body = data[nl + 1 :] if nl >= 0 else b""
    header = data[:end].decode("ascii", errors="replace").splitlines()
    encoding, elements = None, []
    for ln in header[1:]:
        t = ln.split()
        if not t or t[0] in ("comment", "obj_info"):
            continue
        if t[0] == "format":
            encoding = t[1]
        elif t[0] == "element":
            elements.append((t[1], int(t[2]), []))
        elif t[0] == "property":
            if not elements:
                raise MeshFileError(path, "PLY property before any element")
            if t[1] == "list":
                elements[-1][2].append((t[4], ("list", _ptype(path, t[2]), _ptype(path, t[3]))))
            else:
                elements[-1][2].append((t[2], _ptype(path, t[1])))
    if encoding not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise MeshFileError(path, f"unknown PLY format {encoding!r}")
    names = [e[0] for e in elements]
    if "vertex" not in names:
        raise MeshFileError(path, "PLY has no 'vertex' element")
    if encoding == "ascii":
        values = _ply_ascii(path, body, elements, first_line=data[: nl + 1].count(b"\n") + 1)
    else:
        values = _ply_binary(path, body, elements,
                             "<" if encoding == "binary_little_endian" else ">")
    vert = values["vertex"]
    for c in "xyz":
        if c not in vert:
            raise MeshFileError(path, f"PLY vertex element has no '{c}' property")
    V = np.stack([np.asarray(vert[c], dtype=np.float64) for c in "xyz"], axis=1)
    face = values.get("face", {})
    key = next((k for k in ("vertex_indices", "vertex_index") if k in face), None)
    if "face" in values and key is None:
        raise MeshFileError(path, "PLY face element has no 'vertex_indices' list")
    polys = face[key] if key else _Polygons([], [])
    notes = []
    if "face" not in values:
        notes.append("PLY has no face element")
    where = _Where(0, vert.get("#lines"), face.get("#lines"))
    return V, polys, encoding, notes, where


def _ptype(path, name):
    if name not in _PLY_TYPES:
        raise MeshFileError(path, f"unknown PLY property type {name!r}")
    return _PLY_TYPES[name]


def _ply_binary(path, body: bytes, elements, bo):
    out, off = {}, 0
    for name, count, props in elements:
        has_list = any(isinstance(p[1], tuple) for p in props)
        if not has_list:
            dt = np.dtype([(p[0], bo + p[1]) for p in props])
            need = dt.itemsize * count
            if off + need > len(body):
                got = (len(body) - off) // max(dt.itemsize, 1)
                raise MeshFileError(
                    path, f"truncated: header declares {count} {name} records, file holds {got}"
                )
            rec = np.frombuffer(body, dtype=dt, count=count, offset=off)
            off += need
            out[name] = {p[0]: rec[p[0]] for p in props}
        else:
            out[name], off = _ply_binary_lists(path, body, off, name, count, props, bo)
    return out


def _ply_binary_lists(path, body, off, name, count, props, bo):
    """An element with list properties: fast path when every list has the first record's length."""
    if count == 0:
        return {p[0]: (_Polygons([], []) if isinstance(p[1], tuple) else np.zeros(0)) for p in props}, off
    # guess uniform lengths from the first record
    fields, o = [], off
    for pname, ptype in props:
        if isinstance(ptype, tuple):
            ct = np.dtype(bo + ptype[1])
            if o + ct.itemsize > len(body):
                raise MeshFileError(path, f"truncated: header declares {count} {name} records, file holds 0")
            k = int(np.frombuffer(body, ct, 1, o)[0])
            it = np.dtype(bo + ptype[2])
            fields += [(pname + "#n", ct), (pname, it, (k,))]
            o += ct.itemsize + k * it.itemsize
        else:
            fields.append((pname, np.dtype(bo + ptype)))
            o += np.dtype(ptype).itemsize
    dt = np.dtype(fields)
    if off + dt.itemsize * count <= len(body):
        rec = np.frombuffer(body, dtype=dt, count=count, offset=off)
        lists = [p[0] for p in props if isinstance(p[1], tuple)]
        if all(np.all(rec[n + "#n"] == rec[n].shape[1]) for n in lists):
            res = {}
            for pname, ptype in props:
                res[pname] = _Polygons.uniform(rec[pname]) if isinstance(ptype, tuple) else rec[pname]
            return res, off + dt.itemsize * count
    # general (ragged) path, record by record
    cols = {p[0]: [] for p in props}
    counts = {p[0]: [] for p in props}
    o = off
    try:
        for _ in range(count):
            for pname, ptype in props:
                if isinstance(ptype, tuple):
                    ct, it = np.dtype(bo + ptype[1]), np.dtype(bo + ptype[2])
                    k = int(np.frombuffer(body, ct, 1, o)[0])
                    o += ct.itemsize
                    cols[pname].extend(np.frombuffer(body, it, k, o).tolist())
                    counts[pname].append(k)
                    o += k * it.itemsize
                else:
                    t = np.dtype(bo + ptype)
                    cols[pname].append(np.frombuffer(body, t, 1, o)[0])
                    o += t.itemsize
    except ValueError:
        raise MeshFileError(
            path, f"truncated: header declares {count} {name} records, file ends after {len(counts[props[0][0]])}"
        )
    res = {}
    for pname, ptype in props:
        res[pname] = _Polygons(counts[pname], cols[pname]) if isinstance(ptype, tuple) else np.array(cols[pname])
    return res, o


def _ply_ascii(path, body: bytes, elements, first_line: int):
    """Element values by property name, plus ``"#lines"``: each record's 1-based file line."""
    if b"\x00" in body[:65536]:
        raise MeshFileError(path, "binary content (NUL bytes) in an ascii PLY body")
    numbered = [(i, ln) for i, ln in enumerate(body.decode("utf-8", errors="replace").splitlines())
                if ln.strip()]
    lines = [ln for _, ln in numbered]
    line_of = np.array([i for i, _ in numbered], dtype=np.int64) + first_line
    out, pos = {}, 0
    for name, count, props in elements:
        block = lines[pos : pos + count]
        if len(block) < count:
            raise MeshFileError(
                path, f"truncated: header declares {count} {name} records, file holds {len(block)}"
            )
        pos += count
        has_list = any(isinstance(p[1], tuple) for p in props)
        if not has_list:
            arr = _number_block(block, float) if count else np.zeros((0, len(props)))
            if arr is None or arr.shape[1] != len(props):
                raise MeshFileError(path, f"{name} records do not have {len(props)} values each")
            out[name] = {p[0]: arr[:, j] for j, p in enumerate(props)}
            out[name]["#lines"] = line_of[pos - count : pos]
            continue
        cols = {p[0]: [] for p in props}
        counts = {p[0]: [] for p in props}
        for j, ln in enumerate(block):
            toks = ln.split()
            t = 0
            for pname, ptype in props:
                if isinstance(ptype, tuple):
                    k = int(toks[t])
                    vals = toks[t + 1 : t + 1 + k]
                    if len(vals) < k:
                        raise MeshFileError(
                            path,
                            f"line {int(line_of[pos - count + j])}: truncated or malformed: {name} "
                            f"record {j} declares {k} values, has {len(vals)}",
                        )
                    cols[pname].extend(int(v) for v in vals)
                    counts[pname].append(k)
                    t += 1 + k
                else:
                    cols[pname].append(float(toks[t]))
                    t += 1
        out[name] = {
            p[0]: (_Polygons(counts[p[0]], cols[p[0]]) if isinstance(p[1], tuple) else np.array(cols[p[0]]))
            for p in props
        }
        out[name]["#lines"] = line_of[pos - count : pos]
    return out


# -- STL


def _read_stl(path, data: bytes):
    if len(data) >= 84:
        n = struct.unpack("<I", data[80:84])[0]
        if len(data) == 84 + 50 * n:
            return _stl_binary(path, data, n)
    head = data[:5].lower()
    if head == b"solid" and b"\x00" not in data[:65536]:
        return _stl_ascii(path, data)
    if len(data) < 84:
        raise MeshFileError(path, f"truncated: {len(data)} bytes, a binary STL needs at least 84")
    n = struct.unpack("<I", data[80:84])[0]
    if len(data) < 84 + 50 * n:
        raise MeshFileError(
            path,
            f"truncated: header declares {n} triangles, file holds {(len(data) - 84) // 50} "
            f"({len(data)} bytes; not an STL file?)",
        )
    return _stl_binary(path, data[: 84 + 50 * n], n, ["trailing bytes after the triangles ignored"])


def _stl_binary(path, data, n, notes=None):
    dt = np.dtype([("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
    rec = np.frombuffer(data, dtype=dt, count=n, offset=84)
    return _stl_index(rec["corners"].astype(np.float64).reshape(-1, 3), "binary", notes or [])


def _stl_ascii(path, data):
    text = data.decode("utf-8", errors="replace")
    coords = re.findall(r"^\s*vertex\s+(\S+)\s+(\S+)\s+(\S+)", text, flags=re.MULTILINE)
    n_facets = len(re.findall(r"^\s*facet\b", text, flags=re.MULTILINE))
    if len(coords) != 3 * n_facets:
        raise MeshFileError(
            path, f"truncated or malformed: {n_facets} facets but {len(coords)} vertex lines"
        )
    try:
        corners = np.array(coords, dtype=np.float64).reshape(-1, 3)
    except ValueError as exc:
        raise MeshFileError(path, f"non-numeric vertex coordinate: {exc}")
    if not re.search(r"^\s*endsolid", text, flags=re.MULTILINE):
        raise MeshFileError(path, "truncated: no 'endsolid' line")
    return _stl_index(corners, "ascii", [])


def _stl_index(corners: np.ndarray, encoding, notes):
    if len(corners) == 0:
        return np.zeros((0, 3)), _Polygons([], []), encoding, notes, _StlWhere(np.zeros(0, np.int64))
    uniq, first, inverse = np.unique(corners, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # keep first-occurrence order
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    V = uniq[order]
    F = rank[inverse.reshape(-1)].reshape(-1, 3)
    notes = notes + [f"merged {len(corners)} STL corners into {len(V)} vertices (identical coordinates)"]
    return V, _Polygons.uniform(F), encoding, notes, _StlWhere(first[order])


# ----------------------------------------------------------------------------------------------
# writing


def check_output_path(path, *, mkdir: bool = False, hint: str = "") -> Path:
    """Check, before any work is done, that a mesh can be written to ``path``.

    Parameters
    ----------
    path : str or Path
        The file to write; its extension must name a supported format.
    mkdir : bool
        Create the missing folders; otherwise a missing folder is an error (nothing is created
        behind the caller's back).
    hint : str
        Appended to the missing-folder message (the CLI names its ``--mkdir`` flag).

    Returns
    -------
    Path

    Raises
    ------
    MeshFileError
        Unknown extension, ``path`` is a folder, its folder is missing (without ``mkdir``), is
        not a folder, or cannot be written into.
    """
    path = Path(path)
    format_of(path)
    if path.is_dir():
        raise MeshFileError(path, "is a folder; give a file name with a mesh extension")
    folder = path.parent
    if not folder.exists():
        if not mkdir:
            raise MeshFileError(path, f"folder {str(folder)!r} does not exist{hint}")
        try:
            folder.mkdir(parents=True)
        except OSError as exc:
            raise MeshFileError(path, f"cannot create folder {str(folder)!r}: "
                                      f"{exc.strerror or exc}") from exc
    if not folder.is_dir():
        raise MeshFileError(path, f"{str(folder)!r} is not a folder")
    # Try it: permission bits say nothing for root or on a read-only file system.
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".remeshbench-write-check-"):
            pass
    except OSError as exc:
        raise MeshFileError(path, f"cannot write into folder {str(folder)!r}: "
                                  f"{exc.strerror or exc}") from exc
    if path.exists() and not os.access(path, os.W_OK):
        raise MeshFileError(path, "exists and is not writable")
    return path


def write_mesh(path, vertices, faces, *, ascii: bool = False) -> Path:
    """Write a triangle mesh; the format comes from the extension (obj, ply, off, stl).

    Parameters
    ----------
    path : str or Path
    vertices : (n, 3) float
    faces : (m, 3) int
    ascii : bool
        PLY and STL only: write text instead of binary.

    Returns
    -------
    Path
        The file written (its directory is created if needed).

    Raises
    ------
    MeshFileError
        Unknown extension, bad array shapes, face indices out of range, or the file cannot be written.
    """
    path = Path(path)
    fmt = format_of(path)
    V = np.asarray(vertices, dtype=np.float64)
    F = np.asarray(faces)
    if V.ndim != 2 or V.shape[1] != 3:
        raise MeshFileError(path, f"vertices must have shape (n, 3), got {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3 or (F.size and not np.issubdtype(F.dtype, np.integer)):
        raise MeshFileError(path, f"faces must be integer with shape (m, 3), got {F.shape} {F.dtype}")
    F = F.astype(np.int64)
    if F.size and (F.min() < 0 or F.max() >= len(V)):
        raise MeshFileError(path, f"face index out of range [0, {len(V)})")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        with open(tmp, "wb") as fh:
            if fmt == "obj":
                _write_text(fh, V, F, "v", "f", 1)
            elif fmt == "off":
                fh.write(f"OFF\n{len(V)} {len(F)} 0\n".encode())
                _write_text(fh, V, F, "", "3", 0)
            elif fmt == "ply":
                _write_ply(fh, V, F, ascii)
            else:
                _write_stl(fh, V, F, ascii)
        os.replace(tmp, path)  # never leave a half-written file under the real name
    except OSError as exc:
        raise MeshFileError(path, f"cannot write: {exc.strerror or exc}") from exc
    return path


def _write_text(fh, V, F, vtag, ftag, base):
    vp = f"{vtag} " if vtag else ""
    fh.write("".join(f"{vp}{x!r} {y!r} {z!r}\n" for x, y, z in V.tolist()).encode())
    fh.write("".join(f"{ftag} {a} {b} {c}\n" for a, b, c in (F + base).tolist()).encode())


def _write_ply(fh, V, F, ascii):
    enc = "ascii" if ascii else "binary_little_endian"
    fh.write(
        (
            f"ply\nformat {enc} 1.0\ncomment written by remeshbench\nelement vertex {len(V)}\n"
            "property double x\nproperty double y\nproperty double z\n"
            f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n"
        ).encode()
    )
    if ascii:
        _write_text(fh, V, F, "", "3", 0)
        return
    fh.write(V.astype("<f8").tobytes())
    rec = np.empty(len(F), dtype=np.dtype([("n", "u1"), ("i", "<i4", (3,))]))
    rec["n"] = 3
    rec["i"] = F
    fh.write(rec.tobytes())


def _write_stl(fh, V, F, ascii):
    tri = V[F]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)
    if ascii:
        out = ["solid remeshbench\n"]
        for nn, t in zip(n.tolist(), tri.tolist()):
            out.append(f" facet normal {nn[0]!r} {nn[1]!r} {nn[2]!r}\n  outer loop\n")
            out.extend(f"   vertex {p[0]!r} {p[1]!r} {p[2]!r}\n" for p in t)
            out.append("  endloop\n endfacet\n")
        out.append("endsolid remeshbench\n")
        fh.write("".join(out).encode())
        return
    dt = np.dtype([("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
    rec = np.zeros(len(F), dtype=dt)
    rec["normal"] = n
    rec["corners"] = tri
    fh.write(b"remeshbench binary STL".ljust(80, b" "))
    fh.write(struct.pack("<I", len(F)))
    fh.write(rec.tobytes())
