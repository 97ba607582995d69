"""The bad-input corpus: files that break a mesh reader or a remesher in every way we know of.

Generated, never downloaded: ``python tests/bad_inputs.py DIR`` writes the corpus into DIR, and
the tests call :func:`generate`. Each case names what it is and what a user must get: a typed
error naming the problem (``error``), or a mesh that loads and that a remesher must either handle
or reject with a typed error (``loads``). docs/reliability.md tables what every command does.

Files found by fuzzing are added to ``tests/corpus/`` (small text files) and picked up here too.
"""

from __future__ import annotations

import dataclasses
import os
import stat
import struct
import sys
from pathlib import Path

import numpy as np

__all__ = ["Case", "generate", "CASES"]

CORPUS_DIR = Path(__file__).resolve().parent / "corpus"


@dataclasses.dataclass(frozen=True)
class Case:
    """One corpus entry.

    Attributes
    ----------
    name : str
        Short id, also the file's stem.
    filename : str
        File name inside the corpus folder (its extension picks the reader).
    expect : str
        ``"error"``: reading must raise a typed error; ``"loads"``: reading gives arrays (the
        problem is in the mesh itself: a remesher must reject it with a typed error or handle it);
        ``"either"``: a typed error or a mesh, never anything else.
    words : tuple of str
        Lower-case words of which at least one must appear in the error message (names the
        problem), for ``error`` cases.
    """

    name: str
    filename: str
    expect: str
    words: tuple = ()


def _tetra():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, f


def _obj(v, f, extra: str = "") -> str:
    lines = [f"v {x!r} {y!r} {z!r}" if isinstance(x, str) else f"v {x} {y} {z}" for x, y, z in v]
    lines += ["f " + " ".join(str(i + 1) for i in face) for face in f]
    return "\n".join(lines) + "\n" + extra


def _grid(n=6):
    xs, ys = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    v = np.c_[xs.ravel(), ys.ravel(), np.zeros(n * n)]
    f = []
    for i in range(n - 1):
        for j in range(n - 1):
            a = i * n + j
            f += [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]
    return v, np.array(f)


def _text_cases() -> dict:
    """name -> (filename, expect, words, content: str | bytes)."""
    v, f = _tetra()
    gv, gf = _grid()
    cases = {}
    cases["empty"] = ("empty.obj", "error", ("empty", "no vertices", "no faces"), "")
    cases["garbage"] = ("garbage.ply", "error", ("ply", "header", "magic", "format"),
                        bytes(range(256)) * 8)
    cases["garbage-obj"] = ("garbage-obj.obj", "error", ("binary", "text", "line", "malformed"),
                            "\x00\x01hello world\nthis is not a mesh\n")
    cases["off-wrong-counts"] = ("off-wrong-counts.off", "error", ("count", "expected", "declares",
                                                                   "truncated", "lines"),
                                 "OFF\n10 20 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    cases["nan-coords"] = ("nan-coords.obj", "error", ("nan", "finite"),
                           _obj([[0, 0, 0], [1, 0, 0], [float("nan"), 1, 0], [0, 0, 1]], f))
    cases["inf-coords"] = ("inf-coords.obj", "error", ("inf", "finite"),
                           _obj([[0, 0, 0], [1, 0, 0], [float("inf"), 1, 0], [0, 0, 1]], f))
    cases["huge-coords"] = ("huge-coords.obj", "either", ("huge", "finite", "large", "overflow"),
                            _obj([[0, 0, 0], [1e300, 0, 0], [0, 1e300, 0], [0, 0, 1e300]], f))
    cases["index-out-of-range"] = ("index-out-of-range.obj", "error", ("range", "index", "refers"),
                                   _obj(v, [[0, 1, 2], [0, 1, 9]]))
    cases["index-negative-bad"] = ("index-negative-bad.obj", "error", ("range", "index", "refers"),
                                   _obj(v, []) + "f -1 -2 -9\n")
    cases["index-zero"] = ("index-zero.obj", "error", ("range", "index", "0", "1-based"),
                           _obj(v, []) + "f 0 1 2\n")
    cube = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
    cases["quads"] = ("quads.obj", "loads", (), _obj(cube, []) + "".join(
        "f " + " ".join(str(i) for i in q) + "\n" for q in
        ([1, 4, 3, 2], [5, 6, 7, 8], [1, 2, 6, 5], [2, 3, 7, 6], [3, 4, 8, 7], [4, 1, 5, 8])))
    cases["polygons"] = ("polygons.off", "loads", (),
                         "OFF\n6 1 0\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 2 0\n-1 1 0\n6 0 1 2 3 4 5\n")
    cases["isolated-vertices"] = ("isolated-vertices.obj", "loads", (),
                                  _obj(np.r_[v, [[5, 5, 5], [6, 6, 6]]], f))
    # bowtie: two triangles sharing only a vertex
    cases["bowtie"] = ("bowtie.obj", "loads", (), _obj(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], [[0, 1, 2], [0, 3, 4]]))
    cases["three-faces-on-edge"] = ("three-faces-on-edge.obj", "loads", (), _obj(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]],
        [[0, 1, 2], [1, 0, 3], [0, 1, 4]]))
    cases["duplicated-faces"] = ("duplicated-faces.obj", "loads", (),
                                 _obj(v, np.r_[f, f[:2]]))
    flipped = f.copy()
    flipped[1] = flipped[1][::-1]
    cases["inconsistent-winding"] = ("inconsistent-winding.obj", "loads", (), _obj(v, flipped))
    cases["zero-area-faces"] = ("zero-area-faces.obj", "loads", (), _obj(
        np.r_[gv, [[0.5, 0.0, 0.0]]], np.r_[gf, [[0, 1, len(gv)]]]))
    cases["single-triangle"] = ("single-triangle.obj", "loads", (), _obj(v[:3], [[0, 1, 2]]))
    cases["disjoint-components"] = ("disjoint-components.obj", "loads", (), _obj(
        np.r_[v, v + 3.0], np.r_[f, f + 4]))
    cases["huge-declared-faces"] = ("huge-declared-faces.off", "error",
                                    ("count", "declares", "truncated", "expected", "lines"),
                                    "OFF\n4 1000000000 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n")
    cases["huge-declared-ply"] = ("huge-declared-ply.ply", "error",
                                  ("count", "truncated", "declares", "expected", "short", "bytes"),
                                  b"ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
                                  b"property float x\nproperty float y\nproperty float z\n"
                                  b"element face 1000000000\nproperty list uchar int vertex_indices\n"
                                  b"end_header\n" + struct.pack("<12f", *np.eye(4, 3).ravel())
                                  + struct.pack("<B3i", 3, 0, 1, 2))
    body = struct.pack("<12f", *np.r_[np.eye(3), [[0, 0, 0]]].ravel()) + struct.pack("<B3i", 3, 0, 1, 2)
    cases["truncated-ply"] = ("truncated-ply.ply", "error", ("truncated", "short", "bytes", "expected"),
                              b"ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
                              b"property float x\nproperty float y\nproperty float z\n"
                              b"element face 4\nproperty list uchar int vertex_indices\n"
                              b"end_header\n" + body[:-7])
    return cases


#: The generated cases (a special file -- sparse, directory, unreadable -- comes from generate()).
CASES: list[Case] = [Case(name, fn, expect, words)
                     for name, (fn, expect, words, _) in _text_cases().items()]
CASES += [
    Case("sparse-2gb", "sparse-2gb.obj", "error", ("limit", "gib")),
    Case("directory", "directory.obj", "error", ("directory", "not a file", "is a dir")),
    Case("unreadable", "unreadable.obj", "error", ("permission", "readable", "cannot read")),
]


def generate(folder) -> list[tuple[Case, Path]]:
    """Write every case into ``folder``; returns ``(case, path)`` pairs (corpus files included).

    The sparse file takes no disk space (a hole of 2 GB); the unreadable file is mode 000 (root
    can still read it, so that case reads as 'either' when run as root).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for case in CASES:
        path = folder / case.filename
        if case.name == "sparse-2gb":
            with open(path, "wb") as fh:
                fh.truncate(2 * 1024**3)
        elif case.name == "directory":
            path.mkdir(exist_ok=True)
        elif case.name == "unreadable":
            path.write_text(_obj(*_tetra()))
            os.chmod(path, 0)
            if os.access(path, os.R_OK):  # root reads anything: then it is an ordinary mesh
                case = dataclasses.replace(case, expect="either")
        else:
            _, _, _, content = _text_cases()[case.name]
            path.write_bytes(content if isinstance(content, bytes) else content.encode())
        out.append((case, path))
    if CORPUS_DIR.is_dir():
        for path in sorted(CORPUS_DIR.iterdir()):
            if path.is_file():
                target = folder / path.name
                target.write_bytes(path.read_bytes())
                out.append((Case(f"corpus-{path.stem}", path.name, "either"), target))
    return out


def make_readable(folder) -> None:
    """Undo the mode 000 of the unreadable case, so the folder can be deleted."""
    for path in Path(folder).iterdir():
        if path.is_file() and not os.access(path, os.R_OK):
            os.chmod(path, stat.S_IRUSR | stat.S_IWUSR)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python tests/bad_inputs.py DIR")
    for case, path in generate(sys.argv[1]):
        print(f"{case.name:24s} {case.expect:6s} {path}")
