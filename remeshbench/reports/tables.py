"""The paper's Tables 1-5 from a run's records, with the paper's own values beside ours.

A table is built once as a :class:`Table` (rows of :class:`Cell`, footnotes, a long-format
DataFrame) and rendered to Markdown, LaTeX, CSV (here) or HTML (:mod:`.html`). Layout, bold,
``Nan`` and footnote rules: docs/reports.md.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd

from ..errors import InvalidInputError
from ..results import METRICS, Status
from .paper_values import (PAPER_DISTANCE_NOTE, PAPER_METHOD_TITLES, PAPER_METHODS, paper_method,
                           paper_model, paper_models, paper_seconds, paper_values)
from .selection import (QUALITY_GROUP, TIMING_GROUP, VALUE_STATUSES, finite, group_records,
                        groups_text, is_standin, method_order, short_error, standin_suites, suite_family,
                        summarise)

__all__ = ["Cell", "Row", "Table", "DISTANCE_COLUMNS", "QUALITY_TABLES", "quality_table",
           "table5", "all_tables", "decorate", "to_markdown", "to_latex", "to_csv"]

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


@dataclasses.dataclass
class Cell:
    """One table cell: its text ("0.0081", "Nan", "not run", "" = nothing to show), the value
    it shows (NaN if none), whether it is the best of its row, and its footnote mark."""

    text: str
    value: float = float("nan")
    bold: bool = False
    mark: str = ""


@dataclasses.dataclass
class Row:
    """A table row: ``kind`` is ``"ours"`` (our records) or ``"paper"`` (the paper's values)."""

    label: str
    kind: str
    cells: list


@dataclasses.dataclass
class Table:
    """A rendered-format-independent table.

    Attributes
    ----------
    number : int
        The paper's table number (1-5).
    name : str
        File stem (``table1``, ``table1_vertex``, ...).
    title : str
        The paper's caption (ours: what the table shows).
    groups : list of (str, list of str)
        Column groups (a method, or an input size) and their sub-columns (metrics, or methods).
    row_header : str
    rows : list of Row
    notes : list of str
        Conventions, stand-in warning, column legend.
    footnotes : list of (str, str)
        (mark, text) for the marks in the cells.
    long : pandas.DataFrame
        Every cell as one row (the CSV).
    """

    number: int
    name: str
    title: str
    groups: list
    row_header: str
    rows: list
    notes: list
    footnotes: list
    long: object


class _Footnotes:
    """Letters for distinct (status, message) pairs, with the cells each one marks."""

    def __init__(self):
        self.keys: dict = {}
        self.where: dict = {}  # text -> {place: None}, an ordered set

    def mark(self, text: str, where: str) -> str:
        if text not in self.keys:
            self.keys[text] = _letter(len(self.keys))
        places = self.where.setdefault(text, {})
        if where:
            places[where] = None
        return self.keys[text]

    def items(self) -> list:
        out = []
        for text, mark in self.keys.items():
            where = list(self.where[text])
            shown = ", ".join(where[:6]) + (f" and {len(where) - 6} more" if len(where) > 6 else "")
            out.append((mark, text + (f" ({shown})" if shown else "")))
        return out


def _letter(i: int) -> str:
    letters = "abcdefghijklmnopqrstuvwxyz"
    return letters[i] if i < 26 else letters[i // 26 - 1] + letters[i % 26]


def _fmt(value, kind: str) -> str:
    if not finite(value):
        return "Nan"
    if kind == "quality":
        return f"{value:.3f}"
    if kind == "seconds":
        return f"{value:.3g}"
    return f"{value:.3g}"


def _failed_text(status: str) -> str:
    """What a cell without a value says: ``unavailable`` for a method that cannot run here
    (not installed), the paper's ``Nan`` for every other failure."""
    return Status.UNAVAILABLE.value if status == Status.UNAVAILABLE else "Nan"


def _paper_fmt(value) -> str:
    return "Nan" if not finite(value) else f"{value:g}"


def _best(cells, direction: str):
    """Bold the best shown value(s) of ``cells`` (compared as displayed, so equal-looking values
    are bolded together). Only cells with a finite value compete."""
    shown = [(float(c.text), c) for c in cells if finite(c.value) and _is_number(c.text)]
    if len(shown) < 1:
        return
    pick = min if direction == "lower" else max
    best = pick(v for v, _ in shown)
    for v, c in shown:
        c.bold = v == best


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _meshes_meta(run) -> dict:
    return (run.meta or {}).get("meshes") or {}


def quality_table(run, number: int, *, distance: str = "sampled", units: str = "abs",
                  value_statuses=VALUE_STATUSES, name: str | None = None,
                  group: str = QUALITY_GROUP) -> Table:
    """Table 1, 2, 3 or 4 of the paper from a run.

    Parameters
    ----------
    run : store.RunData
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
    """
    if number not in QUALITY_TABLES:
        raise InvalidInputError(f"quality tables are 1-4, not {number!r}")
    if (distance, units) not in DISTANCE_COLUMNS:
        raise InvalidInputError(f"distance must be 'sampled' or 'vertex' and units 'abs' or "
                                f"'diag', not {distance!r}, {units!r}")
    family, kind, title = QUALITY_TABLES[number]
    records = group_records(run.records, group)
    families = records["suite"].map(suite_family) if len(records) else records["suite"]
    # SHREC tables also take suites that are neither SHREC nor ModelNet (builtin, real, ...), so a
    # default run still gets Tables 1-2; the caption names the suites.
    wanted = {"shrec", "other"} if family == "shrec" else {"modelnet"}
    part = records[families.isin(wanted)] if len(records) else records
    if kind == "distance":
        columns = list(DISTANCE_COLUMNS[(distance, units)])
        titles = ["Hd", "Md"]
    else:
        columns, titles = ["Q_avg", "Q_min"], ["Q_avg", "Q_min"]
    layout = _QualityLayout(run, part, number)
    summary = summarise(part, columns + ["vertices"], value_statuses=value_statuses)
    cell_of = {(r.mesh, r.method): r for r in summary.itertuples(index=False)}
    paper = paper_values(number).set_index(["model", "method", "metric"])["value"]
    notes_fn = _Footnotes()
    rows, long_rows = [], []
    for mesh in layout.meshes:
        model = layout.matched[mesh]
        rows.append(_our_row(number, mesh, model, layout.methods, columns, kind, cell_of,
                             value_statuses, notes_fn, long_rows))
        if model is not None:
            rows.append(_paper_row(number, mesh, model, layout, columns,
                                   dict(zip(columns, titles)), paper, notes_fn, long_rows))
    long = pd.DataFrame(long_rows, columns=["table", "suite", "model", "paper_model", "source",
                                            "method", "metric", "value", "status", "note",
                                            "bold"])
    notes = _quality_notes(run, part, number, kind, distance, units, layout.methods,
                           layout.meshes, layout.matched, value_statuses, group,
                           layout.standin_meshes)
    if kind == "distance":  # the convention belongs in the caption, not only in the notes
        title += (f" [ours: {distance} distances, "
                  f"{'absolute units' if units == 'abs' else 'fraction of bbox diagonal'}]")
    return Table(number, name or f"table{number}", f"Table {number}. {title}",
                 [(m, titles) for m in layout.methods], "Model", rows, notes, notes_fn.items(),
                 long)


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


def _our_cell(record, column, kind, value_statuses, notes_fn, where) -> Cell:
    """One cell of our row: the value, "not run", or the failed status with a footnote."""
    if record is None:
        return Cell("not run")
    if record.status not in value_statuses:
        message = f"{record.status}" + (f": {record.error}" if record.error else "")
        return Cell(_failed_text(record.status), mark=notes_fn.mark(message, where))
    value = getattr(record, column)
    cell = Cell(_fmt(value, kind), value if finite(value) else float("nan"))
    if not finite(value):
        why = record.reason or "metric not computed"
        cell.mark = notes_fn.mark(f"{record.status}, no value: {short_error(why)}", where)
    elif record.status != Status.OK:
        vertices = getattr(record, "vertices", float("nan"))
        cell.mark = notes_fn.mark(
            f"{record.status}: the result missed the asked vertex count (kept and measured)",
            where + (f", {vertices:.0f} v" if finite(vertices) else ""))
    return cell


def _our_row(number, mesh, model, methods, columns, kind, cell_of, value_statuses, notes_fn,
             long_rows) -> Row:
    """The row of our values for one mesh (best values bold); its cells go to ``long_rows``."""
    cells = []
    for method in methods:
        for column in columns:
            record = cell_of.get((mesh, method))
            cell = _our_cell(record, column, kind, value_statuses, notes_fn, f"{method} on {mesh}")
            cells.append(cell)
            long_rows.append({"table": number, "suite": getattr(record, "suite", ""),
                              "model": mesh, "paper_model": model or "",
                              "source": "ours", "method": method, "metric": column,
                              "value": cell.value,
                              "status": record.status if record is not None else "not run",
                              "note": record.error if record is not None else ""})
    _bold_row(cells, columns, len(methods), METRICS)
    _set_bold(long_rows[-len(cells):], cells)
    return Row(mesh, "ours", cells)


def _paper_row(number, mesh, model, layout, columns, paper_metric, paper, notes_fn,
               long_rows) -> Row:
    """The paper's row of ``model`` beside our row of ``mesh`` (labelled as a stand-in when
    it is one); its cells go to ``long_rows``."""
    pcells = []
    for method in layout.methods:
        pm = paper_method(method)
        for column in columns:
            key = (model, pm, paper_metric[column])
            if pm is None or key not in paper.index:
                pcells.append(Cell(""))
                continue
            value = paper.loc[key]
            cell = Cell(_paper_fmt(value), float(value) if finite(value) else float("nan"))
            if not finite(value):
                cell.mark = notes_fn.mark("Nan in the paper (crash or significant error)", "")
            pcells.append(cell)
            long_rows.append({"table": number, "suite": "paper", "model": mesh,
                              "paper_model": model, "source": "paper", "method": method,
                              "metric": paper_metric[column], "value": cell.value,
                              "status": "", "note": f"paper {PAPER_METHOD_TITLES[pm]}"})
    _bold_row(pcells, columns, len(layout.methods), METRICS)
    if mesh in layout.standin_meshes:
        label = f"{mesh} (paper: {model}; ours is a stand-in)"
    else:
        label = f"{mesh} (paper: {model})" if model != mesh else f"{mesh} (paper)"
    return Row(label, "paper", pcells)


def _bold_row(cells, columns, n_methods, metrics):
    width = len(columns)
    for j, column in enumerate(columns):
        info = metrics.get(column)
        direction = info.direction if info is not None else "lower"
        _best([cells[i * width + j] for i in range(n_methods)], direction)


def _set_bold(long_rows, cells):
    for row, cell in zip(long_rows, cells):
        row["bold"] = bool(cell.bold)


def _suites_text(part) -> str:
    suites = sorted(set(part["suite"])) if len(part) else []
    return ", ".join(s or "(no suite)" for s in suites)


def _quality_notes(run, part, number, kind, distance, units, methods, meshes, matched,
                   value_statuses, group, standin_meshes) -> list:
    family = QUALITY_TABLES[number][0]
    notes = []
    if not len(part):
        other = "SHREC (or a non-ModelNet)" if family == "shrec" else "ModelNet"
        notes.append(f"Not computed: this run has no {other} suite in group '{group}'; the "
                     "paper's values are listed in paper_tables.csv.")
        return notes
    standins = standin_suites(part, _meshes_meta(run), (run.meta or {}).get("suites"))
    names = {"shrec": "SHREC", "modelnet": "ModelNet"}
    suites = _suites_text(part)
    if standins:
        notes.append(f"COMPUTED ON STAND-INS: {len(standin_meshes)} of {len(meshes)} meshes "
                     f"(suite(s) {', '.join(standins)}) stand in for the paper's "
                     f"{names[family]} models, and are not those models; a paper row sits "
                     "beside a stand-in only where its name or card names the paper's model.")
    families = {suite_family(s) for s in part["suite"]}
    if family == "shrec" and "shrec" not in families:
        notes.append(f"No SHREC suite in this run: the table shows suite(s) {suites} in the "
                     "layout of the paper's SHREC table.")
    listed = sum(1 for m in meshes if matched[m])
    notes.append(f"Ours: {len(meshes)} mesh{'es' if len(meshes) != 1 else ''} of suite(s) "
                 f"{suites}, group {groups_text(part)}; {listed} of them "
                 f"{'is a model' if listed == 1 else 'are models'} the paper lists.")
    if kind == "distance":
        notes.append(f"Distances: {_CONVENTION_TEXT[distance]}; in {_UNITS_TEXT[units]}. "
                     f"Paper rows: the paper's Hd/Md ({PAPER_DISTANCE_NOTE}). The other "
                     "convention is in the table of the same number with suffix "
                     f"'_{'vertex' if distance == 'sampled' else 'sampled'}'.")
    else:
        notes.append("Q = 6/sqrt(3) S/(p h) per triangle (Eq. 9); Q_avg its mean, Q_min its "
                     "minimum over the faces.")
    notes.append("Bold: the best value of its row for each measure (our rows and the paper's "
                 "rows separately), compared as printed. "
                 f"Nan: the method failed (status not in {', '.join(value_statuses)}) or the "
                 "value could not be computed, with the reason in a footnote; 'not run': no "
                 "record of that method on that mesh.")
    legend = []
    for method in methods:
        pm = paper_method(method)
        legend.append(f"{method} = the paper's {PAPER_METHOD_TITLES[pm]}" if pm
                      else f"{method} (not in the paper)")
    notes.append("Columns: " + "; ".join(legend) + ".")
    n_records = part.groupby(["mesh", "method"]).size()
    if len(n_records) and n_records.max() > 1:
        notes.append(f"Several records per mesh and method (up to {n_records.max()}): the "
                     "median over those with a value.")
    return notes


# --- Table 5 -------------------------------------------------------------------------------------

_PAPER_INPUTS = (5000, 10000, 50000, 100000)
_PAPER_OUTPUTS = (1000, 5000, 10000, 50000)


def _size_label(n) -> str:
    n = int(n)
    return f"{n // 1000}k" if n % 1000 == 0 and n >= 1000 else (f"{n / 1000:.1f}k" if n >= 1000
                                                                else str(n))


def _snap(n, sizes, tolerance):
    """The paper size within ``tolerance`` (relative) of ``n``, else ``n`` itself."""
    best = min(sizes, key=lambda s: abs(math.log(max(n, 1) / s)))
    return best if abs(n / best - 1.0) <= tolerance else int(n)


def table5(run, *, methods=("csf", "csf-1thread"), statistic: str = "median",
           tolerance: float = 0.2, value_statuses=VALUE_STATUSES,
           group: str = TIMING_GROUP) -> Table:
    """Table 5: seconds of our remesher over input sizes (columns) x output sizes (rows), with
    the paper's seconds beside ours.

    Parameters
    ----------
    methods : tuple of str
        Method labels shown (those present in the run; ``csf`` if none is).
    statistic : {"median", "best"}
        How repeats of a cell combine: their median or their minimum.
    tolerance : float
        An input (output) size within this relative distance of one of the paper's sizes counts
        as that size (a 5,012-vertex mesh is "5k"); other sizes get their own column (row).
    """
    if statistic not in ("median", "best"):
        raise InvalidInputError(f"statistic must be 'median' or 'best', not {statistic!r}")
    records = group_records(run.records, group)
    present = [m for m in methods if len(records) and (records["method"] == m).any()]
    shown = present or [methods[0]]
    part = records[records["method"].isin(shown)] if len(records) else records
    part = part.copy()
    if len(part):
        part["in_size"] = [_snap(n, _PAPER_INPUTS, tolerance) if finite(n) else -1
                           for n in part["mesh_vertices"]]
        part["out_size"] = [_snap(n, _PAPER_OUTPUTS, tolerance) if finite(n) else -1
                            for n in part["target_vertices"]]
    inputs = sorted(set(_PAPER_INPUTS) | (set(part["in_size"]) if len(part) else set()))
    outputs = sorted(set(_PAPER_OUTPUTS) | (set(part["out_size"]) if len(part) else set()))
    paper = paper_seconds()
    notes_fn = _Footnotes()
    rows, long_rows, repeats = [], [], []
    for out in outputs:
        cells = []
        for size in inputs:
            for method in shown:
                cells.append(_seconds_cell(part, size, out, method, statistic, value_statuses,
                                           notes_fn, long_rows, repeats))
            cells.append(_paper_seconds_cell(paper, size, out, notes_fn, long_rows))
        rows.append(Row(_size_label(out), "ours", cells))
    notes = _table5_notes(run, part, methods, present, shown, statistic, repeats, tolerance,
                          group)
    return Table(5, "table5", "Table 5. Runtime statistics (seconds) of our method with "
                 "different numbers of input and output points.",
                 [(_size_label(s), list(shown) + ["paper"]) for s in inputs],
                 "output \\ input", rows, notes, notes_fn.items(), pd.DataFrame(long_rows))


def _seconds_cell(part, size, out, method, statistic, value_statuses, notes_fn, long_rows,
                  repeats) -> Cell:
    """Our seconds of one (input size, output size, method) cell: the median (or the best) of
    its repeats with a value status, "not run", or the failed status with a footnote."""
    sel = part[(part["in_size"] == size) & (part["out_size"] == out)
               & (part["method"] == method)] if len(part) else part
    good = sel[sel["status"].isin(value_statuses)] if len(sel) else sel
    seconds = pd.to_numeric(good["seconds"], errors="coerce").to_numpy(float) \
        if len(good) else np.array([])
    seconds = seconds[np.isfinite(seconds)]
    if not len(sel):
        cell = Cell("not run")
    elif not len(seconds):
        first = sel.iloc[0]
        message = first["status"] + (f": {short_error(first['error'])}"
                                     if first["error"] else "")
        where = f"{method}, {_size_label(size)} -> {_size_label(out)}"
        cell = Cell(_failed_text(first["status"]), mark=notes_fn.mark(message, where))
    else:
        value = float(np.median(seconds) if statistic == "median" else seconds.min())
        cell = Cell(_fmt(value, "seconds"), value)
        repeats.append(len(seconds))
    long_rows.append({"table": 5, "input": size, "output": out, "source": "ours",
                      "method": method, "metric": "seconds", "value": cell.value,
                      "n": int(len(seconds)), "statistic": statistic,
                      "min": float(seconds.min()) if len(seconds) else float("nan"),
                      "max": float(seconds.max()) if len(seconds) else float("nan"),
                      "note": cell.text if cell.text in ("not run",) else ""})
    return cell


def _paper_seconds_cell(paper, size, out, notes_fn, long_rows) -> Cell:
    """The paper's seconds of one (input size, output size) cell ("-" not run, ">300")."""
    value, note = paper.get((size, out), (None, "not in the paper"))
    if value is not None:
        cell = Cell(f"{value:g}", float(value))
    elif (size, out) in paper:
        cell = Cell("-" if "not run" in note else ">300", mark=notes_fn.mark(
            f"paper: {note}", ""))
    else:
        cell = Cell("")
    long_rows.append({"table": 5, "input": size, "output": out, "source": "paper",
                      "method": "csf", "metric": "seconds", "value": cell.value, "n": 0,
                      "statistic": "", "min": float("nan"), "max": float("nan"),
                      "note": note})
    return cell


def _table5_notes(run, part, methods, present, shown, statistic, repeats, tolerance,
                  group) -> list:
    """Table 5's notes: what "ours" is (statistic, repeats, machine), the run's timing notes,
    what was not run, the inputs, how to read the grid, the methods' labels."""
    env = (run.meta or {}).get("environment") or {}
    notes = []
    if not len(part):
        notes.append(f"Not computed: this run has no '{group}' records of "
                     f"{' or '.join(methods)}; only the paper's seconds are shown.")
    else:
        stat = "median" if statistic == "median" else "minimum (best)"
        notes.append(f"Ours: the {stat} of {min(repeats) if repeats else 0}-"
                     f"{max(repeats) if repeats else 0} repeats per cell of the method's remesh "
                     "call alone (no file I/O, no process start-up), group "
                     f"{groups_text(part)}, on {env.get('cpu', 'an unrecorded CPU')} with "
                     f"{env.get('cores', '?')} cores.")
        # how the timing tasks were scheduled is the runner's to say (run.json notes)
        run_notes = (run.meta or {}).get("notes") or []
        notes += [f"Run note: {n}" for n in (run_notes if isinstance(run_notes, list)
                                             else [run_notes])
                  if isinstance(n, str) and "timing" in n.lower()]
        missing = [m for m in methods if m not in present]
        if missing:
            notes.append(f"Not run: {', '.join(missing)}.")
        suites = _suites_text(part)
        standins = standin_suites(part, _meshes_meta(run), (run.meta or {}).get("suites"))
        notes.append(f"Inputs: meshes of suite(s) {suites}; a size within "
                     f"{tolerance:.0%} of one of the paper's counts is shown as that count."
                     + (f" Stand-ins: {', '.join(standins)}." if standins else ""))
    notes.append("Columns: input vertices (the paper's top row); rows: output vertices asked "
                 "for (the paper's left column). Paper: the paper's Table 5 in seconds "
                 "('-': not run in the paper; '>300': the paper says > 5 min).")
    labels = {"csf": "csf (all cores, the paper's Ours-P)",
              "csf-1thread": "csf-1thread (one thread, the paper's Ours)"}
    notes.append("Methods: " + "; ".join(labels.get(m, m) for m in shown) + ".")
    return notes


def all_tables(run, *, distance: str = "sampled", units: str = "abs", **options) -> list:
    """Tables 1-5, then Tables 1 and 3 in the other distance convention (``table1_vertex`` or
    ``table1_sampled``)."""
    other = "vertex" if distance == "sampled" else "sampled"
    tables = [quality_table(run, n, distance=distance, units=units) for n in (1, 2, 3, 4)]
    tables.append(table5(run, **options))
    tables += [quality_table(run, n, distance=other, units=units, name=f"table{n}_{other}")
               for n in (1, 3)]
    return tables


# --- renderers -----------------------------------------------------------------------------------

def _md_escape(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def decorate(cell: Cell, escape, bold: str, mark: str) -> str:
    """A cell's text escaped, then wrapped by the ``bold`` pattern and followed by the ``mark``
    pattern (both with ``{}`` for the text / mark) as the format needs."""
    text = escape(cell.text)
    if cell.bold:
        text = bold.format(text)
    if cell.mark:
        text += mark.format(cell.mark)
    return text


def _md_cell(cell: Cell) -> str:
    return decorate(cell, _md_escape, "**{}**", " [{}]")


def to_markdown(table: Table) -> str:
    """The table as GitHub Markdown: caption, one header row (``group sub``), paper rows in
    italics, notes and footnotes below."""
    header = [table.row_header] + [f"{g} {s}" if len(subs) > 1 or s != g else g
                                   for g, subs in table.groups for s in subs]
    lines = [f"**{table.title}**", ""]
    lines.append("| " + " | ".join(_md_escape(h) for h in header) + " |")
    lines.append("|---|" + "---:|" * (len(header) - 1))
    for row in table.rows:
        label = f"*{_md_escape(row.label)}*" if row.kind == "paper" else _md_escape(row.label)
        lines.append("| " + " | ".join([label] + [_md_cell(c) for c in row.cells]) + " |")
    lines.append("")
    for note in table.notes:
        lines.append(f"- {note}")
    for mark, text in table.footnotes:
        lines.append(f"- [{mark}] {_md_escape(text)}")
    return "\n".join(lines) + "\n"


_TEX_SPECIAL = {"&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_", "{": r"\{",
                "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
                "\\": r"\textbackslash{}", ">": r"$>$", "<": r"$<$"}


def _tex(text: str) -> str:
    return "".join(_TEX_SPECIAL.get(ch, ch) for ch in str(text))


def _tex_cell(cell: Cell) -> str:
    return decorate(cell, _tex, r"\textbf{{{}}}", r"$^{{\mathrm{{{}}}}}$")


def to_latex(table: Table) -> str:
    """The table as a LaTeX ``table`` float (needs ``\\usepackage{booktabs}``): grouped header
    with ``\\multicolumn``/``\\cmidrule``, paper rows in italics, notes as a footnote block."""
    widths = [len(subs) for _, subs in table.groups]
    spec = "l" + "".join(" " + "r" * w for w in widths)
    out = ["% remeshbench report; needs \\usepackage{booktabs}", r"\begin{table}[t]",
           r"\centering", r"\footnotesize", rf"\caption{{{_tex(table.title)}}}",
           rf"\label{{tab:remeshbench-{table.name}}}", rf"\begin{{tabular}}{{{spec}}}",
           r"\toprule"]
    out.append(" & ".join([""] + [rf"\multicolumn{{{w}}}{{c}}{{{_tex(g)}}}"
                                  for (g, _), w in zip(table.groups, widths)]) + r" \\")
    rules, col = [], 2
    for w in widths:
        rules.append(rf"\cmidrule(lr){{{col}-{col + w - 1}}}")
        col += w
    out.append(" ".join(rules))
    out.append(" & ".join([_tex(table.row_header)] + [_tex(s) for _, subs in table.groups
                                                       for s in subs]) + r" \\")
    out.append(r"\midrule")
    for row in table.rows:
        label = rf"\textit{{{_tex(row.label)}}}" if row.kind == "paper" else _tex(row.label)
        out.append(" & ".join([label] + [_tex_cell(c) for c in row.cells]) + r" \\")
    out.append(r"\bottomrule")
    out.append(r"\end{tabular}")
    if table.notes or table.footnotes:
        out.append(r"\par\smallskip\raggedright")
        for note in table.notes:
            out.append(_tex(note) + r"\\")
        for mark, text in table.footnotes:
            out.append(rf"$^{{\mathrm{{{mark}}}}}$ {_tex(text)}\\")
    out.append(r"\end{table}")
    return "\n".join(out) + "\n"


def to_csv(table: Table) -> str:
    """Every cell of the table as one line (long format, full precision): ours and the
    paper's values, status, note and whether the cell is bold in the rendered table."""
    return table.long.to_csv(index=False)
