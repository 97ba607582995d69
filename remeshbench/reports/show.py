"""One picture of one mesh (``remeshbench show``): a mesh file, or one task of a run.

For a task of a run the camera is that of the report (chosen from the model's kept original)
and the colour scales are the model's, so the picture matches the gallery's; ``--method
original`` shows the original itself.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..errors import InvalidInputError
from ..io import read_mesh
from ..metrics import Reference
from ..results import Status, load_run
from ..results.outputs import load_original, load_output, missing_reason
from .mesh_maps import MAPS, colormap, face_values, model_scale
from .pictures import ORIGINAL
from .render import Camera, Renderer, save_png
from .selection import finite

__all__ = ["Shown", "show"]


@dataclasses.dataclass
class Shown:
    """What :func:`show` drew: the ``path`` written, the ``title`` on the picture and the
    mesh's ``vertices`` / ``faces`` counts."""

    path: Path
    title: str
    vertices: int
    faces: int


def _match(values, wanted: str, what: str, run_dir) -> str:
    """The one value of ``values`` that is ``wanted`` or ends with ``/wanted``."""
    values = list(dict.fromkeys(values))
    if wanted in values:
        return wanted
    close = [v for v in values if v.split("/")[-1] == wanted or v.endswith("/" + wanted)]
    if len(close) == 1:
        return close[0]
    listed = ", ".join(values[:30]) + (" ..." if len(values) > 30 else "")
    problem = "matches several" if close else "is not one"
    raise InvalidInputError(f"{what} {wanted!r} {problem} of the run {run_dir}: {listed}")


def _task(run, mesh: str, method: str, target):
    """(record, output (vertices, faces), original (vertices, faces)) of a task of a run."""
    records = run.records
    if not len(records):
        raise InvalidInputError(f"{run.path}: the run has no records")
    mesh = _match(records["mesh"].tolist(), mesh, "--mesh", run.path)
    part = records[records["mesh"] == mesh]
    if target is not None:
        part = part[part["target_vertices"] == float(target)]
    why = missing_reason(run)
    if why:
        raise InvalidInputError(f"{run.path}: {why}")
    original = load_original(run, str(part["mesh_sha256"].iloc[0])) if len(part) else None
    if method == ORIGINAL:
        if original is None:
            raise InvalidInputError(f"{run.path}: no kept original of {mesh}")
        return None, original, original
    method = _match(part["method"].tolist() or records["method"].tolist(), method, "--method",
                    run.path)
    rows = part[part["method"] == method]
    if not len(rows):
        raise InvalidInputError(f"{method} has no task on {mesh}"
                                + (f" at target {target}" if target is not None else ""))
    rows = rows.assign(_bad=(rows["status"] != Status.OK).astype(int)).sort_values("_bad",
                                                                               kind="stable")
    for row in rows.itertuples(index=False):
        output = load_output(run, row.task_key)
        if output is not None:
            return row, output, original
    row = rows.iloc[0]
    raise InvalidInputError(f"{method} on {mesh}: status {row['status']}, no mesh kept "
                            f"({row['error'] or 'the task produced none'})")


def _title(mesh: str, method: str, record, vertices: int) -> str:
    parts = [p for p in (method, mesh) if p] + [f"{vertices:,} v"]
    if record is not None:
        if record.status != Status.OK:
            parts.append(record.status)
        if finite(getattr(record, "Q_min", None)):
            parts.append(f"Q_min {record.Q_min:.3f}")
        if finite(getattr(record, "Hd", None)):
            parts.append(f"Hd {record.Hd:.2e}")
    return " · ".join(parts)


def show(source, out, *, mesh: str | None = None, method: str | None = None, target=None,
         color: str = "plain", size=(800, 800), edges: bool = True) -> Shown:
    """Draw one mesh to a PNG.

    Parameters
    ----------
    source : path-like
        A mesh file (OBJ, PLY, OFF, STL) or a run directory.
    out : path-like
        The PNG to write.
    mesh, method : str, optional
        For a run: the mesh id (or its last part, ``hand`` for ``cgal/hand``) and the method
        label (``original`` for the original); both required.
    target : int, optional
        For a run with several targets per mesh.
    color : {"plain", "quality", "area", "curvature"}
    size : (width, height)
    edges : bool

    Raises
    ------
    InvalidInputError
        Unknown colour map, a run without kept meshes, no such mesh, method or task (the
        message lists what there is), or an output path that is not a ``.png``.
    MeshFileError
        The mesh file cannot be read.
    RenderUnavailable
        VTK is missing here.
    """
    if color not in MAPS:
        raise InvalidInputError(f"--color {color!r}: choose one of {', '.join(MAPS)}")
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise InvalidInputError(f"-o {out}: the picture is a PNG; give a name ending in .png")
    source = Path(source)
    record, reference = None, None
    if source.is_dir():
        if not mesh or not method:
            raise InvalidInputError("a run directory needs --mesh and --method (the method "
                                    "label, or 'original')")
        run = load_run(source)
        record, (vertices, faces), original = _task(run, mesh, method, target)
        reference = Reference(original) if original is not None else None
        frame = original[0] if original is not None else vertices
        name = record.mesh if record is not None else mesh
    else:
        vertices, faces = read_mesh(source)
        frame, name, method = vertices, source.name, method or ""
    with Renderer(size) as renderer:
        camera = Camera.from_mesh(frame, aspect=renderer.aspect)
        top = model_scale(reference) if reference is not None else model_scale(
            Reference((vertices, faces)))
        title = _title(name, method, record, len(vertices))
        pixels = renderer.draw(vertices, faces, camera,
                               values=face_values(color, vertices, faces, reference=reference),
                               colormap=colormap(color, top), edges=edges, title=title)
    out.parent.mkdir(parents=True, exist_ok=True)
    save_png(pixels, out)
    return Shown(out, title, len(vertices), len(faces))
