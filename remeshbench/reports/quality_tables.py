"""Tables 1-4 of the paper (Hd / Md, Q_avg / Q_min per model and method) from a run's records,
with the paper's values beside ours and the protocol in the caption.

Two layouts (docs/reports.md, "Tables"):

- ``wide``, the paper's: one row per model (the paper's row right below ours), a column group
  per method (its measures and ``v``, the output vertices);
- ``rows``, for many methods: one line per model and method, the paper's value in the same line
  as ours, so that a table of 20 methods fits a page.

``auto`` (the default) is ``wide`` up to :data:`WIDE_MAX_METHODS` methods.
"""

from __future__ import annotations

import dataclasses

import pandas as pd

from ..errors import InvalidInputError
from ..results import METRICS, Status
from .paper_values import (PAPER_DISTANCE_NOTE, PAPER_METHOD_TITLES, PAPER_METHODS,
                           method_header, method_title, paper_method, paper_model, paper_models,
                           paper_values)
from .protocol import (PROTOCOL_DOC, count_text, data_lines, iterations_text, model_kind,
                       target_text, window_of, window_text)
from .selection import (QUALITY_GROUP, VALUE_STATUSES, finite, group_records, groups_text,
                        is_standin, method_order, short_error, standin_suites, suite_family,
                        summarise)
from .styles import is_ours
from .table_model import Cell, Footnotes, Row, Table, bold_by_metric, fmt, size_text

__all__ = ["DISTANCE_COLUMNS", "QUALITY_TABLES", "WIDE_MAX_METHODS", "LAYOUTS", "quality_table"]

#: (distance convention, units) -> (Hd column, Md column) of the records.
DISTANCE_COLUMNS = {
    ("sampled", "abs"): ("Hd_abs", "Md_abs"),
    ("sampled", "diag"): ("Hd", "Md"),
    ("vertex", "abs"): ("Hd_vertex_abs", "Md_vertex_abs"),
    ("vertex", "diag"): ("Hd_vertex", "Md_vertex"),
}

_CONVENTION_TEXT = {
    "sampled": ("sampled (Metro-style): Hd = symmetric Hausdorff distance over seeded area-uniform "
                "samples plus the vertices of both surfaces; Md = mean distance from the samples "
                "of the remeshed surface to the original"),
    "vertex": ("vertex (the paper's Eqs. 7-8): Hd = symmetric vertex-to-surface Hausdorff "
               "distance; Md = mean distance from the remeshed vertices to the original surface"),
}
_UNITS_TEXT = {"abs": "absolute model units", "diag": "fractions of the original's bounding-box "
                                                       "diagonal"}

#: number -> (suite family, metric kind, the paper's caption).
QUALITY_TABLES = {
    1: ("shrec", "distance",
        "Geometric consistency measurements (Hd and Md) of different methods for SHREC models."),
    2: ("shrec", "quality",
        "Mesh quality measurements (Q_avg and Q_min) of different methods for SHREC models."),
    3: ("modelnet", "distance",
        "Geometric consistency measurements (Hd and Md) of different methods for ModelNet models."),
    4: ("modelnet", "quality",
        "Mesh quality measurements (Q_avg and Q_min) of the remeshing results for ModelNet "
        "models."),
}

#: Up to this many methods a quality table has the paper's layout; with more, methods are rows.
WIDE_MAX_METHODS = 8
LAYOUTS = ("auto", "wide", "rows")

#: The metric title of the output-vertices cells.
VERTICES = "v"

_LONG_COLUMNS = ["table", "suite", "model", "paper_model", "source", "method", "metric", "value",
                 "status", "note", "bold", "input_vertices", "target_vertices",
                 "output_vertices"]


def _meshes_meta(run) -> dict:
    return (run.meta or {}).get("meshes") or {}


def quality_table(run, number: int, *, distance: str = "sampled", units: str = "abs",
                  value_statuses=VALUE_STATUSES, name: str | None = None,
                  group: str = QUALITY_GROUP, layout: str = "auto") -> Table:
    """Table 1, 2, 3 or 4 of the paper from a run.

    Parameters
    ----------
    run : results.RunData
    number : {1, 2, 3, 4}
    distance : {"sampled", "vertex"}
        Distance convention of Tables 1 and 3 (``Hd``/``Md`` or ``Hd_vertex``/``Md_vertex``).
    units : {"abs", "diag"}
        Absolute distances (the default: the paper's values sit closer to them) or divided by
        the original's bounding-box diagonal.
    value_statuses : tuple of str
        Statuses whose metrics are shown; any other status shows ``Nan`` with a footnote.
    name : str, optional
        File stem (default ``table<number>``).
    group : str
        The records' group (spec section) to read.
    layout : {"auto", "wide", "rows"}
        The paper's layout (``wide``), methods as rows (``rows``), or ``wide`` up to
        :data:`WIDE_MAX_METHODS` methods (``auto``).

    Raises
    ------
    InvalidInputError
        An unknown table number, distance convention, units or layout.
    """
    if number not in QUALITY_TABLES:
        raise InvalidInputError(f"quality tables are 1-4, not {number!r}")
    if (distance, units) not in DISTANCE_COLUMNS:
        raise InvalidInputError(f"distance must be 'sampled' or 'vertex' and units 'abs' or "
                                f"'diag', not {distance!r}, {units!r}")
    if layout not in LAYOUTS:
        raise InvalidInputError(f"layout must be one of {', '.join(LAYOUTS)}, not {layout!r}")
    ctx = _Context.build(run, number, distance, units, value_statuses, group)
    frame = ctx.frame
    wide = layout == "wide" or (layout == "auto" and len(frame.methods) <= WIDE_MAX_METHODS)
    rows = _wide_rows(ctx) if wide else _method_rows(ctx)
    title = f"Table {number}. {QUALITY_TABLES[number][2]}"
    if ctx.kind == "distance":  # the convention belongs in the caption, not only in the notes
        title += (f" [ours: {distance} distances, "
                  f"{'absolute units' if units == 'abs' else 'fraction of bbox diagonal'}]")
    lead = ["input v", "data"] + (["target"] if ctx.varying_targets else [])
    if wide:
        groups = [(method_header(m), ctx.titles + [VERTICES]) for m in frame.methods]
        highlight = [method_header(m) for m in frame.methods if is_ours(m)]
    else:
        groups = [("ours", [VERTICES] + ctx.titles)] + (
            [("paper", list(ctx.titles))] if any(frame.matched.values()) else [])
        lead, highlight = lead + ["method"], []
    long = pd.DataFrame(ctx.long_rows, columns=_LONG_COLUMNS)
    return Table(number, name or f"table{number}", title, groups, "Model", rows,
                 _quality_notes(ctx, wide), ctx.footnotes.items(), long,
                 protocol=_protocol(ctx), lead_headers=lead, highlight=highlight,
                 models=data_lines(frame.meshes, frame.matched, frame.standin_meshes,
                                   {m: {**_meshes_meta(run).get(m, {}), "vertices": ctx.sizes.get(m)}
                                    for m in frame.meshes}))


class _QualityLayout:
    """Rows and columns of a quality table: the run's methods in the paper's order (plus the
    paper's methods no run method stands for, as "not run" columns, when some mesh has a paper
    row), its meshes with their paper model (paper rows first, in the paper's order), and the
    meshes that are stand-ins."""

    def __init__(self, run, part, number: int):
        meta = _meshes_meta(run)
        models = paper_models(number)
        run_methods = list(dict.fromkeys(part["method"])) if len(part) else []
        # paper columns no method of the run stands for: kept, with "not run" for ours
        covered = {paper_method(m) for m in run_methods}
        reverse = {v: k for k, v in PAPER_METHODS.items()}
        missing = [reverse.get(p, p) for p in PAPER_METHOD_TITLES if p not in covered]
        meshes = list(dict.fromkeys(part["mesh"])) if len(part) else []
        self.matched = {m: paper_model(m, meta.get(m), models) for m in meshes}
        if meshes and not any(self.matched.values()):
            missing = []  # no paper row to sit beside: columns of "not run" would only be noise
        self.methods = method_order(run_methods + missing)
        suites_meta = (run.meta or {}).get("suites")
        self.standin_meshes = (
            {m for s, m in set(zip(part["suite"].tolist(), part["mesh"].tolist()))
             if is_standin(s, meta.get(m), suites_meta)} if len(part) else set())
        order = {model: i for i, model in enumerate(models)}
        meshes.sort(key=lambda m: (0, order[self.matched[m]]) if self.matched[m] else (1, 0))
        self.meshes = meshes


@dataclasses.dataclass
class _Context:
    """What every part of one quality table reads: the records, their summary per (mesh,
    method), the paper's values, the protocol (window, sizes, targets), the footnotes and the
    long-format rows being collected."""

    run: object
    number: int
    kind: str
    distance: str
    units: str
    group: str
    part: object
    frame: _QualityLayout
    columns: list
    titles: list
    cell_of: dict
    paper: object
    value_statuses: tuple
    window: tuple | None
    sizes: dict
    targets: dict
    footnotes: Footnotes = dataclasses.field(default_factory=Footnotes)
    long_rows: list = dataclasses.field(default_factory=list)

    @classmethod
    def build(cls, run, number, distance, units, value_statuses, group) -> _Context:
        family, kind, _ = QUALITY_TABLES[number]
        records = group_records(run.records, group)
        families = records["suite"].map(suite_family) if len(records) else records["suite"]
        # SHREC tables also take suites that are neither SHREC nor ModelNet (builtin, real, ...),
        # so a default run still gets Tables 1-2; the caption names the suites.
        wanted = {"shrec", "other"} if family == "shrec" else {"modelnet"}
        part = records[families.isin(wanted)] if len(records) else records
        if kind == "distance":
            columns, titles = list(DISTANCE_COLUMNS[(distance, units)]), ["Hd", "Md"]
        else:
            columns, titles = ["Q_avg", "Q_min"], ["Q_avg", "Q_min"]
        summary = summarise(part, columns + ["vertices"], value_statuses=value_statuses)
        cell_of = {(r.mesh, r.method): r for r in summary.itertuples(index=False)}
        paper = paper_values(number).set_index(["model", "method", "metric"])["value"]
        groups = sorted(set(part["group"])) if len(part) and "group" in part.columns else [group]
        return cls(run, number, kind, distance, units, group, part,
                   _QualityLayout(run, part, number), columns, titles, cell_of, paper,
                   tuple(value_statuses), window_of(run, groups), _first_per_mesh(
                       part, "mesh_vertices", _meshes_meta(run)), _targets(part))

    @property
    def varying_targets(self) -> bool:
        return len({t for ts in self.targets.values() for t in ts}) > 1

    def lead(self, mesh: str, paper: bool = False) -> list:
        """The label columns after the model: input vertices, data, target (when it varies)."""
        if paper:
            return ["", "paper"] + ([""] if self.varying_targets else [])
        kind = model_kind(mesh, self.frame.matched.get(mesh), mesh in self.frame.standin_meshes)
        targets = self.targets.get(mesh, [])
        return ([count_text(self.sizes.get(mesh)), kind]
                + ([", ".join(count_text(t) for t in targets)] if self.varying_targets else []))


def _first_per_mesh(part, column, meta) -> dict:
    """mesh -> the first finite value of ``column`` (the run.json mesh meta's ``vertices`` when
    the records have none)."""
    out = {}
    if len(part) and column in part.columns:
        for mesh, value in zip(part["mesh"], part[column]):
            if mesh not in out and finite(value):
                out[mesh] = float(value)
    for mesh in (set(part["mesh"]) if len(part) else set()) - set(out):
        value = (meta.get(mesh) or {}).get("vertices")
        if finite(value):
            out[mesh] = float(value)
    return out


def _targets(part) -> dict:
    """mesh -> its sorted target vertex counts."""
    out: dict = {}
    if len(part) and "target_vertices" in part.columns:
        for mesh, t in zip(part["mesh"], part["target_vertices"]):
            if finite(t):
                out.setdefault(mesh, set()).add(int(t))
    return {m: sorted(ts) for m, ts in out.items()}


# --- cells ---------------------------------------------------------------------------------------

_OUT_OF_WINDOW = ("target_not_reached: output outside the window (kept and measured; the values "
                  "are shown, its vertex count here)")


def _our_cell(ctx, record, method, column, title) -> Cell:
    """One measure of our record: the value, "not run", or the failed status with a footnote."""
    cell = Cell("not run", method=method, metric=title, source="ours", column=column)
    if record is None:
        return cell
    where = f"{method} on {record.mesh}"
    if record.status not in ctx.value_statuses:
        message = f"{record.status}" + (f": {record.error}" if record.error else "")
        cell.text = Status.UNAVAILABLE.value if record.status == Status.UNAVAILABLE else "Nan"
        cell.mark = ctx.footnotes.mark(message, where)
        return cell
    value = getattr(record, column)
    cell.text = fmt(value, ctx.kind)
    cell.value = float(value) if finite(value) else float("nan")
    if not finite(value):
        why = record.reason or "metric not computed"
        cell.mark = ctx.footnotes.mark(f"{record.status}, no value: {short_error(why)}", where)
    elif record.status != Status.OK:
        cell.mark = ctx.footnotes.mark(_OUT_OF_WINDOW, _out_where(ctx, record, method))
    return cell


def _out_where(ctx, record, method) -> str:
    targets = ctx.targets.get(record.mesh, [])
    asked = f" for {count_text(targets[0])}" if len(targets) == 1 else ""
    return f"{method} on {record.mesh}: {count_text(record.vertices)} v{asked}"


def _vertex_cell(ctx, record, method) -> Cell:
    """The output vertices of our record: its count, ``out`` (outside the window, the count in
    a footnote), ``-`` for a failed task, nothing when not run."""
    cell = Cell("", method=method, metric=VERTICES, source="ours")
    if record is None:
        return cell
    if record.status not in ctx.value_statuses:
        cell.text = "-"
        return cell
    value = getattr(record, "vertices", float("nan"))
    cell.value = float(value) if finite(value) else float("nan")
    if record.status == Status.OK:
        cell.text = size_text(value) or "?"
    else:
        cell.text = "out"
        cell.mark = ctx.footnotes.mark(_OUT_OF_WINDOW, _out_where(ctx, record, method))
    return cell


def _paper_cell(ctx, model, method, title) -> Cell:
    """The paper's value of (model, the method's paper column, measure), or nothing."""
    cell = Cell("", method=method, metric=title, source="paper", column=title)
    pm = paper_method(method)
    key = (model, pm, title)
    if model is None or pm is None or key not in ctx.paper.index:
        return cell
    value = ctx.paper.loc[key]
    cell.text = "Nan" if not finite(value) else f"{value:g}"
    cell.value = float(value) if finite(value) else float("nan")
    if not finite(value):
        cell.mark = ctx.footnotes.mark("Nan in the paper (crash or significant error)", "")
    return cell


def _ours_cells(ctx, mesh, method, vertices_first: bool) -> list:
    """Our cells of one (mesh, method): its measures and its output vertices."""
    record = ctx.cell_of.get((mesh, method))
    measures = [_our_cell(ctx, record, method, c, t) for c, t in zip(ctx.columns, ctx.titles)]
    vertices = _vertex_cell(ctx, record, method)
    return [vertices] + measures if vertices_first else measures + [vertices]


def _long(ctx, mesh, cell, record=None):
    """The CSV line of one cell (ours with the record's status and sizes, or the paper's)."""
    model = ctx.frame.matched.get(mesh) or ""
    if cell.source == "paper":
        if not cell.text:
            return
        ctx.long_rows.append({"table": ctx.number, "suite": "paper", "model": mesh,
                              "paper_model": model, "source": "paper", "method": cell.method,
                              "metric": cell.metric, "value": cell.value, "status": "",
                              "note": f"paper {PAPER_METHOD_TITLES[paper_method(cell.method)]}",
                              "bold": cell.bold})
        return
    targets = ctx.targets.get(mesh, [])
    ctx.long_rows.append({
        "table": ctx.number, "suite": getattr(record, "suite", ""), "model": mesh,
        "paper_model": model, "source": "ours", "method": cell.method,
        "metric": cell.column or "vertices", "value": cell.value,
        "status": record.status if record is not None else "not run",
        "note": record.error if record is not None else "", "bold": cell.bold,
        "input_vertices": ctx.sizes.get(mesh, float("nan")),
        "target_vertices": targets[0] if len(targets) == 1 else float("nan"),
        "output_vertices": getattr(record, "vertices", float("nan"))
        if record is not None else float("nan")})


def _collect(ctx, mesh, cells):
    for cell in cells:
        _long(ctx, mesh, cell, ctx.cell_of.get((mesh, cell.method)))


# --- layouts -------------------------------------------------------------------------------------

def _paper_label(ctx, mesh, model) -> str:
    if mesh in ctx.frame.standin_meshes:
        return f"{mesh} (paper: {model}; ours is a stand-in)"
    return f"{mesh} (paper: {model})" if model != mesh else f"{mesh} (paper)"


def _wide_rows(ctx) -> list:
    """The paper's layout: a row per model (ours), the paper's row below it where the model is
    one of the paper's (or stands in for one)."""
    rows = []
    for mesh in ctx.frame.meshes:
        cells = [c for m in ctx.frame.methods for c in _ours_cells(ctx, mesh, m, False)]
        bold_by_metric(cells, METRICS)
        _collect(ctx, mesh, cells)
        rows.append(Row(mesh, "ours", cells, ctx.lead(mesh), mesh))
        model = ctx.frame.matched[mesh]
        if model is None:
            continue
        pcells = []
        for method in ctx.frame.methods:
            pcells += [_paper_cell(ctx, model, method, t) for t in ctx.titles]
            pcells.append(Cell("", method=method, metric=VERTICES, source="paper"))
        bold_by_metric(pcells, METRICS)
        _collect(ctx, mesh, pcells)
        rows.append(Row(_paper_label(ctx, mesh, model), "paper", pcells, ctx.lead(mesh, True),
                        mesh))
    return rows


def _method_rows(ctx) -> list:
    """Methods as rows: per model one line per method, our output vertices and measures, then
    the paper's measures of the method's paper column; bold per model."""
    rows = []
    with_paper = any(ctx.frame.matched.values())
    for mesh in ctx.frame.meshes:
        model = ctx.frame.matched[mesh]
        block = []
        for i, method in enumerate(ctx.frame.methods):
            cells = _ours_cells(ctx, mesh, method, True)
            if with_paper:
                cells += [_paper_cell(ctx, model, method, t) for t in ctx.titles]
            label = "" if i else (f"{mesh} (paper: {model})" if model and model != mesh
                                  else mesh)
            lead = ctx.lead(mesh) if i == 0 else [""] * len(ctx.lead(mesh))
            block.append(Row(label, "ours", cells, lead + [method_header(method)], mesh,
                             highlight=is_ours(method)))
        bold_by_metric([c for r in block for c in r.cells], METRICS)
        for row in block:
            _collect(ctx, mesh, row.cells)
        rows += block
    return rows


# --- caption and notes ---------------------------------------------------------------------------

def _protocol(ctx) -> list:
    """The caption's protocol sentences."""
    part, frame = ctx.part, ctx.frame
    if not len(part):
        return []
    groups = sorted(set(part["group"])) if "group" in part.columns else [ctx.group]
    targets = sorted({t for ts in ctx.targets.values() for t in ts})
    paper_count = sum(1 for m in frame.meshes if frame.matched[m] and m not in frame.standin_meshes)
    standins = len(frame.standin_meshes)
    others = len(frame.meshes) - paper_count - standins
    lines = [target_text(ctx.run, part, groups), window_text(ctx.window, targets)]
    iterations = iterations_text(part, frame.methods)
    if iterations:
        lines.append(iterations)
    lines.append(f"Data: {paper_count} of the paper's models, {standins} stand-in"
                 f"{'s' if standins != 1 else ''}" + (f", {others} other" if others else "")
                 + " (the 'data' column; each model with its card below). "
                 f"Protocol (size search, window, seconds, repeats, seeds): {PROTOCOL_DOC}.")
    return lines


def _quality_notes(ctx, wide: bool) -> list:
    """Below the table: the stand-in warning, which suites, the conventions, bold and Nan, the
    columns' honest names, repeats."""
    run, part, frame, number = ctx.run, ctx.part, ctx.frame, ctx.number
    family = QUALITY_TABLES[number][0]
    if not len(part):
        other = "SHREC (or a non-ModelNet)" if family == "shrec" else "ModelNet"
        return [f"Not computed: this run has no {other} suite in group '{ctx.group}'; the "
                "paper's values are listed in paper_tables.csv."]
    notes = []
    standins = standin_suites(part, _meshes_meta(run), (run.meta or {}).get("suites"))
    names = {"shrec": "SHREC", "modelnet": "ModelNet"}
    suites = ", ".join(s or "(no suite)" for s in sorted(set(part["suite"])))
    if standins:
        notes.append(f"COMPUTED ON STAND-INS: {len(frame.standin_meshes)} of {len(frame.meshes)} "
                     f"meshes (suite(s) {', '.join(standins)}) stand in for the paper's "
                     f"{names[family]} models, and are not those models; a paper row sits "
                     "beside a stand-in only where its name or card names the paper's model.")
    if family == "shrec" and "shrec" not in {suite_family(s) for s in part["suite"]}:
        notes.append(f"No SHREC suite in this run: the table shows suite(s) {suites} in the "
                     "layout of the paper's SHREC table.")
    listed = sum(1 for m in frame.meshes if frame.matched[m])
    notes.append(f"Ours: {len(frame.meshes)} mesh{'es' if len(frame.meshes) != 1 else ''} of "
                 f"suite(s) {suites}, group {groups_text(part)}; {listed} of them "
                 f"{'is a model' if listed == 1 else 'are models'} the paper lists.")
    if ctx.kind == "distance":
        other = "vertex" if ctx.distance == "sampled" else "sampled"
        notes.append(f"Distances: {_CONVENTION_TEXT[ctx.distance]}; in {_UNITS_TEXT[ctx.units]}. "
                     f"Paper rows: the paper's Hd/Md ({PAPER_DISTANCE_NOTE}). The other "
                     f"convention is in the table of the same number with suffix '_{other}'.")
    else:
        notes.append("Q = 6/sqrt(3) S/(p h) per triangle (Eq. 9); Q_avg its mean, Q_min its "
                     "minimum over the faces.")
    notes.append(_layout_note(wide, ctx.value_statuses))
    notes.append("Methods: " + "; ".join(method_title(m) for m in frame.methods) + ".")
    n_records = part.groupby(["mesh", "method"]).size()
    if len(n_records) and n_records.max() > 1:
        notes.append(f"Several records per mesh and method (up to {n_records.max()}): the "
                     "median over those with a value.")
    return notes


def _layout_note(wide: bool, value_statuses) -> str:
    how = ("Bold: the best value of its row for each measure (our rows and the paper's rows "
           "separately), compared as printed." if wide else
           f"Methods as rows (more than {WIDE_MAX_METHODS} methods, or asked for): per model "
           "one line per method, the paper's value of the method's paper column beside ours. "
           "Bold: the best value of the model for each measure (ours and the paper's "
           "separately), compared as printed.")
    return (how + " v: output vertices ('out': outside the window, its count in a footnote). "
            f"Nan: the method failed (status not in {', '.join(value_statuses)}) or the value "
            "could not be computed, with the reason in a footnote; 'not run': no record of "
            "that method on that mesh.")
