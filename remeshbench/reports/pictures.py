"""Pictures of a run's kept meshes: one file per (model, method, colour map), drawn once and
used by the mesh figures (Figs. 9/10, 11, 13, 14) and the gallery of ``index.html``.

Each model's camera is chosen from its prepared original (:meth:`.render.Camera.from_mesh`) and
used for the original and every method's output, and each colour map has one scale per model
(:mod:`.mesh_maps`), so pictures of one model compare directly. Files go to
``<report>/pictures/<model>/<method>-<map>.png``.

Which record of a (model, method) is drawn: the quality group's (:func:`.selection.group_records`),
at the model's most frequent target, an ``ok`` one with a kept output first, else any with a
kept output, else the first (a failed task without a mesh shows its status, no picture).
"""

from __future__ import annotations

import dataclasses
import re
import time
from pathlib import Path

import numpy as np

from ..errors import ResultStoreError
from ..metrics import Reference
from ..results import Status
from ..results.outputs import load_original, load_output, missing_reason
from .mesh_maps import MAPS, colormap, face_values, model_scale
from .render import Camera, RenderUnavailable, Renderer, save_png
from .selection import QUALITY_GROUP, finite, group_records, short_error

__all__ = ["ORIGINAL", "Cell", "Model", "PictureSet", "draw_pictures", "open_renderer",
           "cell_label", "slug"]

#: The method name of a model's original in a :class:`Model`'s cells.
ORIGINAL = "original"
#: Pixel size of every picture of the gallery (figures scale them down).
PICTURE_SIZE = (400, 400)


def slug(text: str) -> str:
    """A file name for a mesh id or method label (``cgal/hand`` -> ``cgal__hand``)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", str(text).replace("/", "__")).strip("_") or "_"


@dataclasses.dataclass
class Cell:
    """One (model, method): its record's numbers and its pictures.

    Attributes
    ----------
    method : str
    status : str
        ``ok``, a failure status, or ``original``.
    error : str
        First line of the record's error or ``reason`` ("" if none).
    numbers : dict
        ``vertices``, ``Q_min``, ``Q_avg``, ``Hd``, ``Hd_abs`` of the record (NaN if none).
    task_key : str
    files : dict
        map name -> path relative to the report directory (only the maps drawn).
    mesh : tuple or None
        ``(vertices, faces)`` while drawing; dropped afterwards.
    """

    method: str
    status: str
    error: str = ""
    numbers: dict = dataclasses.field(default_factory=dict)
    task_key: str = ""
    files: dict = dataclasses.field(default_factory=dict)
    target: float = float("nan")

    @property
    def failed(self) -> bool:
        return self.status not in (Status.OK, ORIGINAL)


@dataclasses.dataclass
class Model:
    """One model of the gallery: its camera, curvature scale, original and method cells."""

    mesh: str
    sha256: str
    camera: Camera | None
    curvature_top: float
    cells: list

    def cell(self, method: str):
        return next((c for c in self.cells if c.method == method), None)


@dataclasses.dataclass
class PictureSet:
    """Every picture of a report.

    Attributes
    ----------
    models : list of Model
    methods : list of str
        The method order of the cells.
    note : str
        Why pictures are missing or partial ("" if none is).
    drawn : int
        Pictures written.
    seconds : float
        Time spent drawing and writing them.
    """

    models: list
    methods: list
    note: str = ""
    drawn: int = 0
    seconds: float = 0.0
    unreadable: list = dataclasses.field(default_factory=list)

    def model(self, mesh: str):
        return next((m for m in self.models if m.mesh == mesh), None)


def open_renderer(size=PICTURE_SIZE):
    """``(Renderer, "")`` or ``(None, why)`` when no picture can be drawn here."""
    try:
        return Renderer(size), ""
    except RenderUnavailable as exc:
        return None, str(exc)


def cell_label(cell: Cell) -> list:
    """The text under a picture: ``[(line, is_failure)]``: method; vertices, Q_min and Hd, or
    the failure status and its reason."""
    lines = [(cell.method, False)]
    if cell.failed:
        lines.append((cell.status, True))
        if cell.error:
            lines.append((short_error(cell.error, 60), True))
    n = cell.numbers
    if finite(n.get("vertices")):
        parts = [f"{int(n['vertices']):,} v"]
        if finite(n.get("Q_min")):
            parts.append(f"Q_min {n['Q_min']:.3f}")
        if finite(n.get("Hd")):
            parts.append(f"Hd {n['Hd']:.2e}")
        lines.append(("  ".join(parts), False))
    return lines


_NUMBERS = ("vertices", "Q_min", "Q_avg", "Hd", "Hd_abs")


def _choose(part):
    """The record speaking for a (model, method), and the model's target."""
    targets = part["target_vertices"]
    if targets.notna().any():
        target = targets.mode().iloc[0]
        part = part[targets == target]
    ranked = part.assign(_rank=(part["status"] != Status.OK).astype(int))
    return ranked.sort_values("_rank", kind="stable").iloc[0]


def _cells(records, methods):
    """{mesh: {method: record row}} of the quality group, meshes in order."""
    out: dict = {}
    for (mesh, method), part in records.groupby(["mesh", "method"], sort=False):
        if method in methods:
            out.setdefault(mesh, {})[method] = part
    return out


def draw_pictures(run, out_dir, methods, *, maps=MAPS, max_models: int = 24, renderer=None,
                  log=None) -> PictureSet:
    """Draw every picture of a run into ``out_dir/pictures``.

    Parameters
    ----------
    run : store.RunData
    out_dir : path-like
        The report directory.
    methods : list of str
        The methods shown, in order.
    maps : sequence of str
        Colour maps (:data:`.mesh_maps.MAPS`).
    max_models : int
        At most this many models (the first ones); the note says when more were left out.
    renderer : Renderer, optional
        Reused (default: one opened here).

    Returns
    -------
    PictureSet
        With the cells even when nothing could be drawn (their numbers and statuses still make
        the gallery's labels); ``note`` says why pictures are missing.
    """
    started = time.perf_counter()
    records = group_records(run.records, QUALITY_GROUP)
    by_mesh = _cells(records, set(methods))
    meshes = list(by_mesh)
    notes = []
    if len(meshes) > max_models:
        notes.append(f"pictures of the first {max_models} of {len(meshes)} models")
        meshes = meshes[:max_models]
    why = missing_reason(run)
    own = renderer is None and not why
    if own:
        renderer, why = open_renderer()
    if why:
        notes.insert(0, f"no pictures of meshes: {why}")
    out = Path(out_dir)
    pictures = PictureSet([], list(methods))
    try:
        for mesh in meshes:
            pictures.models.append(_model(run, out, mesh, by_mesh[mesh], methods, maps,
                                          None if why else renderer, pictures))
    finally:
        if own and renderer is not None:
            renderer.close()
    if pictures.unreadable:
        notes.append(f"{len(pictures.unreadable)} kept meshes could not be read and are not "
                     f"drawn (first: {pictures.unreadable[0]})")
    pictures.note = "; ".join(notes)
    pictures.seconds = time.perf_counter() - started
    if log and pictures.drawn:
        log(f"drew {pictures.drawn} pictures of {len(pictures.models)} models in "
            f"{pictures.seconds:.1f} s")
    return pictures


def _read(loader, run, key, pictures):
    """A kept mesh, or None (noted) when its file is unreadable: one bad file costs a picture,
    not the report."""
    try:
        return loader(run, key)
    except ResultStoreError as exc:
        pictures.unreadable.append(str(exc))
        return None


def _model(run, out, mesh, parts, methods, maps, renderer, pictures) -> Model:
    first = next(iter(parts.values())).iloc[0]
    sha = str(first.get("mesh_sha256", ""))
    original = _read(load_original, run, sha, pictures) if renderer is not None else None
    camera, top, reference = None, float(np.pi), None
    if original is not None:
        camera = Camera.from_mesh(original[0], aspect=renderer.aspect)
        reference = Reference(original)
        top = model_scale(reference)
    cells = [Cell(ORIGINAL, ORIGINAL, numbers={"vertices": float(len(original[0]))}
                  if original is not None else {"vertices": first.get("mesh_vertices")})]
    meshes = [original]
    for method in methods:
        if method not in parts:
            continue
        row = _choose(parts[method])
        cells.append(Cell(method, str(row["status"]),
                          short_error(row.get("error") or row.get("reason") or ""),
                          {k: row.get(k, float("nan")) for k in _NUMBERS},
                          str(row.get("task_key", "")), target=row.get("target_vertices")))
        meshes.append(_read(load_output, run, cells[-1].task_key, pictures)
                      if camera is not None else None)
    model = Model(mesh, sha, camera, top, cells)
    if camera is None:
        return model
    folder = out / "pictures" / slug(mesh)
    folder.mkdir(parents=True, exist_ok=True)
    for cell, arrays in zip(cells, meshes):
        if arrays is None:
            continue
        for kind in maps:
            pixels = renderer.draw(*arrays, camera,
                                   values=face_values(kind, *arrays, reference=reference),
                                   colormap=colormap(kind, top))
            path = folder / f"{slug(cell.method)}-{kind}.png"
            save_png(pixels, path)
            cell.files[kind] = path.relative_to(out).as_posix()
            pictures.drawn += 1
    return model
