"""The paper's pictures of meshes, from a run's kept meshes: Figs. 4, 9/10, 11, 13, 14 and 17.

Each is a PNG (pictures of meshes are raster by nature; no SVG) with its title and caption in
the image, written by :func:`write_mesh_figures`. They are made of the gallery's pictures
(:mod:`.pictures`: one camera per model, one colour scale per model and map) except Fig. 4
(the CSF field, computed by a function the caller passes: the reports never import methods)
and Fig. 17 (its own renders with the defects drawn on top).

Without pictures (a run without kept meshes, or no VTK here) each figure is still written,
saying why it is empty, so a report always has the same files.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..metrics import Reference
from ..metrics.validity import defects
from ..results import Status
from ..results.outputs import load_original, load_output
from .mesh_maps import face_values
from .pictures import ORIGINAL, cell_label
from .render import Camera, ColorMap, Overlay, without_bar
from .selection import QUALITY_GROUP, finite, group_records, short_error, suite_family
from .sheets import Tile, sheet
from .styles import is_ours

__all__ = ["MeshFigure", "write_mesh_figures", "defect_overlays", "worst_spot",
           "DEFECT_COLORS", "FIGURE_CAPTIONS"]

#: Colours (RGB in [0, 1]) of the highlighted defects of Fig. 17.
DEFECT_COLORS = {"nonmanifold_edges": (0.9, 0.0, 0.0), "nonmanifold_vertices": (0.85, 0.0, 0.85),
                 "boundary_edges": (0.0, 0.35, 1.0), "flipped_faces": (1.0, 0.55, 0.0),
                 "degenerate_faces": (0.0, 0.75, 0.2), "duplicate_faces": (0.0, 0.8, 0.8)}
_DEFECT_NAMES = {"nonmanifold_edges": ("non-manifold edge", "non-manifold edges"),
                 "nonmanifold_vertices": ("non-manifold vertex", "non-manifold vertices"),
                 "boundary_edges": ("boundary edge", "boundary edges"),
                 "flipped_faces": ("flipped face", "flipped faces"),
                 "degenerate_faces": ("zero-area face", "zero-area faces"),
                 "duplicate_faces": ("duplicate face", "duplicate faces")}
#: Half the width of a close-up, in median edge lengths of the output.
CLOSE_UP_EDGES = 3.0
#: Which defect a close-up looks at first.
_WORST_FIRST = ("nonmanifold_vertices", "nonmanifold_edges", "degenerate_faces",
                "duplicate_faces", "flipped_faces", "boundary_edges")

_CAMERA_TEXT = ("One camera per model, chosen from its original's principal axes and the same "
                "for every method; flat shading, edges drawn")
FIGURE_CAPTIONS = {
    "fig4": ("Figure 4. The curvature field of Eq. 1 (left) and the curvature smoothed field, "
             "CSF, after Eqs. 2-4 (right) on {model} (of the models where csf is ok, the one "
             "whose curvature varies most), same colour scale; per vertex, shown per face as "
             "the mean of its vertices, edges not drawn. Computed at report time by csf's field "
             "function with the run's csf parameters ({params}) on the kept prepared "
             "original."),
    "fig9": ("Figure 9. Every method's result on each {family} model of the run: rows are "
             "methods (with the original first), columns models; each picture is labelled with "
             "the method, its output's vertices, Q_min and Hd (sampled, fraction of the bbox "
             "diagonal); a failed task shows its status in red (its mesh too when it has one), "
             "an unavailable method its reason. adaptive-dunyach, cvt-lloyd and particle are "
             "our implementations after [13], [49] and [43]; csf is ours. " + _CAMERA_TEXT
             + "."),
    "fig11": ("Figure 11. Triangle quality Q (Eq. 9) per face, red = sliver, on [0, 1]: the "
              "original, the best competitor of each model by Q_min (any method but the csf variants; "
              "isotropic-ours and adaptive-dunyach are baselines built on our engine and count "
              "as competitors), and ours (csf). " + _CAMERA_TEXT + "."),
    "fig13": ("Figure 13. Adaptive remeshing after [13] (adaptive-dunyach, our implementation) "
              "against ours (csf): each "
              "model's two results and, under each, its interior-angle histogram (share of "
              "angles per 5-degree bin, details['angle_histogram'] of its record; dotted: 60 "
              "degrees). " + _CAMERA_TEXT + "."),
    "fig14": "Figure 14. The original and ours (csf) on every model. " + _CAMERA_TEXT + ".",
    "fig17": ("Figure 17. Failure cases: every output of a failed or invalid task that has a "
              "mesh, whole (left, the model's camera) and a close-up at its worst spot (right), "
              "with non-manifold edges (red), non-manifold vertices (magenta), zero-area faces "
              "(green dots), duplicate faces (cyan), flipped faces (orange; against the "
              "original's normal at the closest point) and boundary edges (blue) drawn on top."),
}


@dataclasses.dataclass
class MeshFigure:
    """A written mesh figure: ``name`` (``fig9``), its ``caption``, the ``files`` written and a
    ``note`` when it is empty or partial."""

    name: str
    caption: str
    files: list
    note: str = ""


def _save(image, out_dir: Path, name: str) -> list:
    path = Path(out_dir) / f"{name}.png"
    image.save(path, format="PNG", compress_level=3)
    return [path]


def _empty(out_dir, name: str, title: str, caption: str, note: str) -> MeshFigure:
    image = sheet(title, [], caption=f"Not drawn: {note}")
    return MeshFigure(name, caption, _save(image, out_dir, name), note)


def _picture(out_dir: Path, cell, kind: str = "plain"):
    """A gallery picture of a cell (a plain one without its empty colour-bar band)."""
    from PIL import Image

    path = cell.files.get(kind) if cell is not None else None
    if not path:
        return None
    pixels = np.asarray(Image.open(Path(out_dir) / path).convert("RGB"))
    return without_bar(pixels) if kind == "plain" else pixels


def _tile(out_dir, cell, kind: str = "plain") -> Tile:
    if cell is None:
        return Tile(None, [("not run", False)], center="not run")
    pixels = _picture(out_dir, cell, kind)
    if pixels is not None:
        return Tile(pixels, cell_label(cell))
    if cell.failed:
        return Tile(None, cell_label(cell), center=cell.status)
    return Tile(None, cell_label(cell), center="no picture", center_failed=False)


def _family_models(pictures, run):
    """{"fig9": [models not of ModelNet], "fig10": [ModelNet models]} (only non-empty ones;
    fig9 always)."""
    suites = {}
    for mesh, suite in zip(run.records["mesh"], run.records["suite"]):
        suites.setdefault(mesh, suite)
    out = {"fig9": [], "fig10": []}
    for model in pictures.models:
        key = "fig10" if suite_family(suites.get(model.mesh, "")) == "modelnet" else "fig9"
        out[key].append(model)
    return {k: v for k, v in out.items() if v or k == "fig9"}


def _unavailable(run) -> dict:
    """label -> why, of the methods that are unavailable here (run.json)."""
    out = {}
    for entries in (run.meta.get("methods") or {}).values():
        for m in entries:
            if not m.get("available", True):
                out[m.get("label")] = m.get("why") or "unavailable"
    return out


def figure9(out_dir, run, pictures, styles, name: str, models) -> MeshFigure:
    """Figs. 9 / 10: rows = the original and every method, columns = models."""
    family = "ModelNet" if name == "fig10" else "SHREC (or stand-in)"
    caption = FIGURE_CAPTIONS["fig9"].format(family=family).replace(
        "Figure 9", "Figure 10" if name == "fig10" else "Figure 9")
    title = f"{caption.split('.')[0]}: results of every method"
    if not models:
        return _empty(out_dir, name, title, caption, "no model of this family in the run")
    why = _unavailable(run)
    rows = []
    for method in [ORIGINAL] + list(pictures.methods):
        tiles = []
        for model in models:
            cell = model.cell(method)
            if cell is None and method in why:
                tiles.append(Tile(None, [(method, False), ("unavailable", True),
                                         (short_error(why[method], 40), True)],
                                  center="unavailable"))
            else:
                tiles.append(_tile(out_dir, cell))
        rows.append((method, tiles))
    image = sheet(title, rows, columns=[m.mesh for m in models], row_colors=styles.colors(),
                  caption=caption + (f" Note: {pictures.note}." if pictures.note else ""),
                  tile=200, label_width=150)
    return MeshFigure(name, caption, _save(image, out_dir, name), pictures.note)


def _ours(methods) -> str | None:
    return "csf" if "csf" in methods else next((m for m in methods if is_ours(m)), None)


def figure11(out_dir, pictures, styles) -> MeshFigure:
    """Fig. 11: Q per face of the original, the best competitor by Q_min, ours."""
    caption = FIGURE_CAPTIONS["fig11"]
    ours = _ours(pictures.methods)
    rows = []
    for model in pictures.models:
        rivals = [c for c in model.cells if c.method not in (ORIGINAL,) and not is_ours(c.method)
                  and c.status == Status.OK and finite(c.numbers.get("Q_min"))]
        best = max(rivals, key=lambda c: c.numbers["Q_min"]) if rivals else None
        rows.append((model.mesh, [_tile(out_dir, model.cell(ORIGINAL), "quality"),
                                  _tile(out_dir, best, "quality"),
                                  _tile(out_dir, model.cell(ours) if ours else None, "quality")]))
    image = sheet("Figure 11: triangle quality per face", rows,
                  columns=["original", "best competitor by Q_min", f"ours ({ours or 'none'})"],
                  caption=caption, tile=260, label_width=150)
    return MeshFigure("fig11", caption, _save(image, out_dir, "fig11"), pictures.note)


def figure14(out_dir, pictures) -> MeshFigure:
    """Fig. 14: the original and ours on every model."""
    caption = FIGURE_CAPTIONS["fig14"]
    ours = _ours(pictures.methods)
    rows = [(model.mesh, [_tile(out_dir, model.cell(ORIGINAL)),
                          _tile(out_dir, model.cell(ours) if ours else None)])
            for model in pictures.models]
    image = sheet("Figure 14: original and ours", rows,
                  columns=["original", f"ours ({ours or 'none'})"], caption=caption, tile=300,
                  label_width=150)
    return MeshFigure("fig14", caption, _save(image, out_dir, "fig14"), pictures.note)


def figure13(out_dir, run, pictures, styles, methods=("adaptive-dunyach", "csf"),
             per_row: int = 2) -> MeshFigure:
    """Fig. 13: adaptive vs ours, renders with their angle histograms under each (matplotlib,
    as the histograms are charts)."""
    from matplotlib.figure import Figure

    caption = FIGURE_CAPTIONS["fig13"]
    details = dict(zip(run.records["task_key"], run.records["details"]))
    models = [m for m in pictures.models if any(m.cell(x) is not None for x in methods)]
    if not models:
        return _empty(out_dir, "fig13", "Figure 13: adaptive vs ours", caption,
                      f"neither {' nor '.join(methods)} ran on a model of this run")
    blocks = -(-len(models) // per_row)
    # a fixed grid: the constrained layout would cost seconds over a dozen pictures
    height = 4.6 * blocks + 0.9
    fig = Figure(figsize=(3.2 * len(methods) * per_row, height), dpi=100)
    grid = fig.add_gridspec(2 * blocks, len(methods) * per_row, height_ratios=[3, 1.4] * blocks,
                            left=0.05, right=0.98, bottom=0.5 / height, top=1 - 1.0 / height,
                            hspace=0.55, wspace=0.3)
    for index, model in enumerate(models):
        row, col0 = 2 * (index // per_row), (index % per_row) * len(methods)
        hist_axes = []
        for j, method in enumerate(methods):
            cell = model.cell(method)
            _render_axes(fig.add_subplot(grid[row, col0 + j]), out_dir, model, cell, method)
            hist_axes.append(fig.add_subplot(grid[row + 1, col0 + j]))
            _histogram_axes(hist_axes[-1], cell, method, styles,
                            details.get(cell.task_key) if cell is not None else None)
        top = max(ax.get_ylim()[1] for ax in hist_axes)  # one scale per model: comparable
        for ax in hist_axes:
            ax.set_ylim(0, top)
    fig.suptitle("Figure 13: adaptive remeshing after [13] (our implementation) vs ours, with "
                 "interior-angle histograms"
                 + (f" ({pictures.note})" if pictures.note else ""), fontsize=11,
                 y=1 - 0.25 / height)
    path = Path(out_dir) / "fig13.png"
    fig.savefig(path, format="png", dpi=100, metadata={"Software": None})
    return MeshFigure("fig13", caption, [path], pictures.note)


def _render_axes(ax, out_dir, model, cell, method):
    ax.set_axis_off()
    pixels = _picture(out_dir, cell)
    if pixels is not None:
        ax.imshow(pixels)
    else:
        ax.text(0.5, 0.5, cell.status if cell is not None else "not run", ha="center",
                va="center", color="#c81414", fontsize=12, transform=ax.transAxes)
    lines = cell_label(cell) if cell is not None else [(method, False)]
    ax.set_title(f"{model.mesh}\n" + " · ".join(t for t, _ in lines), fontsize=7.5,
                 color="#c81414" if cell is not None and cell.failed else "black")


def _histogram_axes(ax, cell, method, styles, details):
    hist = (details or {}).get("angle_histogram") if isinstance(details, dict) else None
    ax.tick_params(labelsize=6)
    ax.set_xlim(0, 150)
    ax.axvline(60.0, color="0.5", lw=0.7, ls=":")
    ax.set_xlabel("interior angle (deg)", fontsize=7)
    if not isinstance(hist, dict):
        ax.text(0.5, 0.5, "no histogram", ha="center", va="center", fontsize=8,
                transform=ax.transAxes)
        return
    color = styles[method].color
    edges, share = np.asarray(hist["edges"], float), np.asarray(hist["share"], float)
    ax.stairs(share, edges, color=color, lw=1.4)
    ax.stairs(share, edges, color=color, alpha=0.2, fill=True)
    ax.set_ylabel("share", fontsize=7)


# --- Fig. 4 ------------------------------------------------------------------------------------

def _csf_params(run) -> dict:
    for entries in (run.meta.get("methods") or {}).values():
        for m in entries:
            if m.get("name") == "csf" and m.get("label") == "csf":
                return dict(m.get("params") or {})
    return {}


def _spread(values) -> float:
    """How much a curvature field varies (its coefficient of variation): Fig. 4 shows the model
    where smoothing has most to show."""
    mean = float(np.mean(values)) if len(values) else 0.0
    return float(np.std(values)) / mean if mean > 0 else 0.0


def figure4(out_dir, run, pictures, renderer, field) -> MeshFigure:
    """Fig. 4: Eq. 1 and the CSF on one model: of the models where csf is ok, the one whose
    original's curvature varies most."""
    caption = FIGURE_CAPTIONS["fig4"]
    title = "Figure 4: curvature (Eq. 1) and the curvature smoothed field"
    if field is None:
        return _empty(out_dir, "fig4", title, caption.format(model="-", params="-"),
                      "no CSF field function was given (remeshbench report passes csf's)")
    if renderer is None or not pictures.models:
        return _empty(out_dir, "fig4", title, caption.format(model="-", params="-"),
                      pictures.note or "no model")
    candidates = [m for m in pictures.models if m.camera is not None
                  and getattr(m.cell("csf"), "status", "") == Status.OK]
    if not candidates:
        return _empty(out_dir, "fig4", title, caption.format(model="-", params="-"),
                      "csf is ok on no model with a kept original")
    originals = {m.mesh: load_original(run, m.sha256) for m in candidates}
    model = max(candidates, key=lambda m: _spread(face_values("curvature", *originals[m.mesh])))
    params = _csf_params(run)
    vertices, faces, raw, smoothed = field(*originals[model.mesh], params)
    top = float(np.percentile(raw, 98)) or 1.0
    scale = ColorMap("YlOrRd", 0.0, top, title="curvature, Eq. 1 (rad)")
    tiles = []
    for values, name in ((raw, "Eq. 1 (raw)"), (smoothed, "CSF (smoothed, Eqs. 2-4)")):
        per_face = np.asarray(values, float)[np.asarray(faces)].mean(axis=1)
        pixels = renderer.draw(vertices, faces, model.camera, values=per_face, colormap=scale,
                               edges=False)
        tiles.append(Tile(pixels, [(name, False)]))
    text = caption.format(model=model.mesh, params=params or "defaults")
    image = sheet(title, [(model.mesh, tiles)], caption=text, tile=420)
    return MeshFigure("fig4", text, _save(image, out_dir, "fig4"))


# --- Fig. 17 -----------------------------------------------------------------------------------

def defect_overlays(vertices, faces, found: dict) -> list:
    """The :class:`~.render.Overlay` list highlighting ``found`` (:func:`metrics.validity.
    defects`) on a mesh."""
    v, f = np.asarray(vertices, float), np.asarray(faces, np.int64)
    out = []
    for key, width in (("boundary_edges", 2.0), ("nonmanifold_edges", 5.0)):
        if len(found[key]):
            out.append(Overlay("lines", v[found[key]], DEFECT_COLORS[key], width))
    for key, kind in (("flipped_faces", "faces"), ("duplicate_faces", "faces")):
        if len(found[key]):
            out.append(Overlay(kind, v[f[found[key]]], DEFECT_COLORS[key]))
    if len(found["degenerate_faces"]):
        out.append(Overlay("points", v[f[found["degenerate_faces"]]].mean(axis=1),
                           DEFECT_COLORS["degenerate_faces"], 14.0))
    if len(found["nonmanifold_vertices"]):
        out.append(Overlay("points", v[found["nonmanifold_vertices"]],
                           DEFECT_COLORS["nonmanifold_vertices"], 12.0))
    return out


def _defect_points(vertices, faces, found, key):
    v, f = np.asarray(vertices, float), np.asarray(faces, np.int64)
    if key.endswith("_edges"):
        return v[found[key]].mean(axis=1)
    if key.endswith("_faces"):
        return v[f[found[key]]].mean(axis=1)
    return v[found[key]]


def worst_spot(vertices, faces, found: dict):
    """``(point (3,), radius, kind)`` of the close-up: among the most serious kind of defect
    present (non-manifold first, boundary last), the one with the most defects around it; the
    radius shows a few rings of faces. None when nothing is wrong."""
    kind = next((k for k in _WORST_FIRST if len(found[k])), None)
    if kind is None:
        return None
    v, f = np.asarray(vertices, float), np.asarray(faces, np.int64)
    edge = np.linalg.norm(v[f[:, 0]] - v[f[:, 1]], axis=1)
    radius = max(CLOSE_UP_EDGES * float(np.median(edge)), 1e-9)
    points = _defect_points(v, f, found, kind)[:2000]
    every = np.vstack([_defect_points(v, f, found, k) for k in _WORST_FIRST if len(found[k])])
    near = [(np.linalg.norm(every - p, axis=1) < radius).sum() for p in points]
    return points[int(np.argmax(near))], radius, kind


def _local_normal(vertices, faces, point, radius):
    v, f = np.asarray(vertices, float), np.asarray(faces, np.int64)
    centroids = v[f].mean(axis=1)
    close = np.linalg.norm(centroids - point, axis=1) < radius
    cross = np.cross(v[f[close, 1]] - v[f[close, 0]], v[f[close, 2]] - v[f[close, 0]])
    return cross.sum(axis=0) if close.any() else None


def _failed_with_mesh(run, methods, limit):
    records = group_records(run.records, QUALITY_GROUP)
    bad = records[(records["status"] != Status.OK) & records["method"].isin(methods)]
    kept = [r for r in bad.itertuples(index=False)
            if (Path(run.path) / "outputs" / f"{r.task_key}.npz").is_file()]
    return kept[:limit], len(kept)


def figure17(out_dir, run, pictures, styles, renderer, limit: int = 12) -> MeshFigure:
    """Fig. 17: each failed output with a mesh, whole and at its worst spot, defects on top."""
    caption = FIGURE_CAPTIONS["fig17"]
    title = "Figure 17: failure cases"
    if renderer is None:
        return _empty(out_dir, "fig17", title, caption, pictures.note or "no renderer")
    failed, total = _failed_with_mesh(run, pictures.methods, limit)
    if not failed:
        return _empty(out_dir, "fig17", title, caption,
                      "no failed or invalid task of the shown methods has a kept mesh")
    rows = [(record.method, _failure_tiles(run, renderer, record)) for record in failed]
    more = f" First {limit} of {total} shown." if total > limit else ""
    image = sheet(title, rows, columns=["whole (model camera)", "close-up at the worst spot"],
                  row_colors=styles.colors(), caption=caption + more, tile=360, label_width=150,
                  lines_per_tile=4)
    return MeshFigure("fig17", caption + more, _save(image, out_dir, "fig17"))


def _failure_tiles(run, renderer, record) -> list:
    vertices, faces = load_output(run, record.task_key)
    original = load_original(run, record.mesh_sha256)
    normals = None
    if original is not None:
        reference = Reference(original)
        _, hit, _ = reference.surface.closest(vertices[faces].mean(axis=1))
        normals = reference.normals[hit]
    found = defects(vertices, faces, reference_normals=normals)
    overlays = defect_overlays(vertices, faces, found)
    camera = Camera.from_mesh(original[0] if original is not None else vertices,
                              aspect=renderer.aspect)
    counts = ", ".join(f"{len(found[k])} {_DEFECT_NAMES[k][len(found[k]) != 1]}"
                       for k in _WORST_FIRST if len(found[k]))
    head = [(f"{record.mesh}", False), (f"{record.status}: {short_error(record.error, 48)}", True),
            (counts or "no defect found by the validity checks", False)]
    whole = Tile(renderer.draw(vertices, faces, camera, overlays=overlays), head)
    spot = worst_spot(vertices, faces, found)
    if spot is None:
        return [whole, Tile(None, [("a valid mesh: no defect to close in on", False)],
                            center="no defect")]
    point, radius, kind = spot
    close = camera.close_up(point, radius, _local_normal(vertices, faces, point, radius))
    zoom = Tile(renderer.draw(vertices, faces, close, overlays=overlays),
                [(f"at a {_DEFECT_NAMES[kind][0]}", False),
                 (f"radius {radius:.3g} ({CLOSE_UP_EDGES:g} median edge lengths)", False)])
    return [whole, zoom]


def write_mesh_figures(out_dir, run, pictures, styles, renderer=None, field=None) -> list:
    """Write Figs. 4, 9 (and 10 with ModelNet models), 11, 13, 14, 17; returns the
    :class:`MeshFigure` list, in that order."""
    out = []
    out.append(figure4(out_dir, run, pictures, renderer, field))
    for name, models in _family_models(pictures, run).items():
        out.append(figure9(out_dir, run, pictures, styles, name, models))
    if not pictures.models or renderer is None:
        note = pictures.note or "no model"
        for name, title in (("fig11", "Figure 11: triangle quality per face"),
                            ("fig13", "Figure 13: adaptive vs ours"),
                            ("fig14", "Figure 14: original and ours"),
                            ("fig17", "Figure 17: failure cases")):
            out.append(_empty(out_dir, name, title, FIGURE_CAPTIONS[name], note))
        return out
    out.append(figure11(out_dir, pictures, styles))
    out.append(figure13(out_dir, run, pictures, styles))
    out.append(figure14(out_dir, pictures))
    out.append(figure17(out_dir, run, pictures, styles, renderer))
    return out
