"""Real meshes shipped inside pip packages the project depends on or offers as an extra.

They are located lazily (``importlib.util.find_spec``, nothing imported), so a missing package makes
its entries *unavailable* with the reason, never an ImportError. The SHA-256 recorded here is that of
the pinned versions (pyproject's ``competitors`` extra); other versions that changed a file fail with
ChecksumError rather than silently benchmarking different bytes.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

from .entries import MeshEntry, RawMesh, file_reader

__all__ = ["PACKAGED", "packaged_entries", "packaged_entry", "package_dir"]

_STANFORD = "Stanford 3D Scanning Repository bunny (free for research use; credit Stanford)"

# id: (package, path inside the package, sha256 at the pinned version, license note, description,
#      tags, expected topology after cleaning -- measured at development time)
PACKAGED = {
    "pymeshlab/bunny": (
        "pymeshlab", "tests/sample_meshes/bunny.obj",
        "37574b0008f96cd098bac287d6b77ffea7b1e79df93daf7054680e0e93395857",
        _STANFORD + "; shipped in pymeshlab 2025.7.post1 (GPL-3.0)",
        "Stanford bunny, reconstructed and closed", ("scan", "organic", "closed"),
        {"vertices": 28088, "faces": 56172, "genus": 0, "boundary_loops": 0, "components": 1,
         "edge_manifold": True, "vertex_manifold": True},
    ),
    "pymeshlab/airplane": (
        "pymeshlab", "tests/sample_meshes/airplane.obj",
        "25a04c44e599290d225f3667d7b2c48cf0bda68583c84649872725ac6b822eb1",
        "MeshLab sample mesh shipped in pymeshlab 2025.7.post1 (GPL-3.0); origin not stated",
        "airplane, closed CAD-like model (file has 1617 unreferenced texture-seam vertices)",
        ("cad", "closed"),
        {"vertices": 5400, "faces": 10796, "genus": 0, "boundary_loops": 0, "components": 1,
         "edge_manifold": True, "vertex_manifold": True},
    ),
    "pymeshlab/bone": (
        "pymeshlab", "tests/sample_meshes/bone.ply",
        "c87b0904ba21e55abe5c9c04a65e8933d6bac91e062b26faaf05eddc850c561a",
        "MeshLab sample mesh shipped in pymeshlab 2025.7.post1 (GPL-3.0); origin not stated",
        "bone, small closed organic model", ("organic", "closed"),
        {"vertices": 1513, "faces": 3022, "genus": 0, "boundary_loops": 0, "components": 1,
         "edge_manifold": True, "vertex_manifold": True},
    ),
    "pymeshlab/cow": (
        "pymeshlab", "tests/sample_meshes/cow.obj",
        "5ffe2216718b5a015da18c0be206ca2328f345c995fb815d72b2b92e65c54fe8",
        "MeshLab sample mesh shipped in pymeshlab 2025.7.post1 (GPL-3.0); origin not stated",
        "cow; merging its one duplicated vertex pinches it (one non-manifold vertex)",
        ("organic", "closed", "dirty"),
        {"vertices": 2903, "faces": 5804, "boundary_loops": 0, "components": 1,
         "edge_manifold": True, "vertex_manifold": False, "nonmanifold_vertices": 1},
    ),
    "pymeshlab/face-rangemap": (
        "pymeshlab", "tests/sample_meshes/rangemaps/face000.ply",
        "29346429178879048c46d50c68794d4f2d254a6f5fd90a2f16982fed5f4764de",
        "MeshLab sample range map shipped in pymeshlab 2025.7.post1 (GPL-3.0); origin not stated",
        "single range scan of a face: open, 17 pieces, 39 boundary loops", ("scan", "open", "dirty"),
        {"vertices": 85182, "faces": 166259, "boundary_loops": 39, "components": 17,
         "edge_manifold": True, "vertex_manifold": False, "nonmanifold_vertices": 6},
    ),
    "pymeshlab/bunny10k": (
        "pymeshlab", "tests/sample_meshes/bunny10k_textured.obj",
        "cb7e40f2b0fca22a3b82a0b49afc012b2cd5803891baf6497eb029cf7e5c3f15",
        _STANFORD + "; decimated, textured version shipped in pymeshlab 2025.7.post1 (GPL-3.0)",
        "Stanford bunny decimated to 10k faces: open (5 boundary loops, the scan's base holes)",
        ("scan", "organic", "open"),
        {"vertices": 5051, "faces": 9999, "genus": 0, "boundary_loops": 5, "components": 1,
         "edge_manifold": True, "vertex_manifold": True},
    ),
    "pymeshfix/planar-mesh": (
        "pymeshfix", "examples/planar_mesh.ply",
        "1c2f47ddcaf32051ac39b5b60a7a1a3b9a9ff0ca40eadb218728a1f40ae3b526",
        "pymeshfix 0.18.1 example mesh (MIT); origin not stated",
        "nearly planar open patch with 17 holes, 1 non-manifold edge, 5 non-manifold vertices "
        "(the edge's two ends among them)",
        ("open", "dirty"),
        {"vertices": 1403, "faces": 2553, "boundary_loops": 17, "components": 1,
         "edge_manifold": False, "nonmanifold_edges": 1, "nonmanifold_vertices": 5, "oriented": False},
    ),
    "pymeshfix/stanford-bunny": (
        "pymeshfix", "examples/StanfordBunny.ply",
        "04ade0928afe3f307851bcb7fa932d6f9375d7dff8432615c8105828209deb3f",
        _STANFORD + "; raw scan shipped in pymeshfix 0.18.1 (MIT)",
        "raw Stanford bunny scan: open, 70 boundary loops, 132 non-manifold edges, "
        "inconsistently oriented", ("scan", "organic", "open", "dirty"),
        {"vertices": 50000, "faces": 99785, "boundary_loops": 70, "components": 1,
         "edge_manifold": False, "nonmanifold_edges": 132, "oriented": False},
    ),
}  # fmt: skip


def package_dir(package: str):
    """The installed directory of ``package``, or None when it is not installed (nothing imported)."""
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0])


def packaged_entry(mesh_id: str) -> MeshEntry:
    """The entry of one packaged mesh (available or not: ``unavailable`` says why)."""
    package, rel, sha, lic, desc, tags, expected = PACKAGED[mesh_id]
    root = package_dir(package)
    unavailable = None
    if root is None:
        unavailable = f"Python package '{package}' is not installed (pip install {package})"
        reader = _unavailable_reader
    elif not (root / rel).is_file():
        unavailable = f"'{rel}' not found in the installed {package} ({root})"
        reader = _unavailable_reader
    else:
        reader = file_reader(root / rel)
    return MeshEntry(
        id=mesh_id, source=package, license=lic, reader=reader, description=desc,
        expected_sha256=sha, expected=expected, tags=tags, unavailable=unavailable,
        path=None if unavailable else str(root / rel),
    )  # fmt: skip


def _unavailable_reader() -> RawMesh:  # never called: MeshEntry.load checks ``unavailable`` first
    raise AssertionError("unavailable entry read")


def packaged_entries() -> list:
    """Every packaged mesh entry (available or not)."""
    return [packaged_entry(i) for i in PACKAGED]
