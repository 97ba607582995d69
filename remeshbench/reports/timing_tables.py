"""The timing tables: the paper's Table 5 (our remesher over input x output sizes, the paper's
seconds beside ours) and Figure 16's data (the paper's methods at ~10k output vertices over the
input sizes), from the records of the run's timing groups.

Times are the records' ``seconds``: the method's final run alone (not its size search, no file
I/O, no process start-up; docs/protocol.md); a cell combines its repeats by their median (or
minimum).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..errors import InvalidInputError
from ..results import Status
from .paper_values import method_title, paper_seconds, timing_header
from .protocol import PROTOCOL_DOC, count_text, target_text, window_of, window_text
from .selection import (VALUE_STATUSES, finite, groups_text, method_order, short_error,
                        standin_suites, timing_records)
from .styles import is_ours
from .table_model import Cell, Footnotes, Row, Table, fmt, size_text

__all__ = ["PAPER_INPUTS", "PAPER_OUTPUTS", "FIG16_OUTPUT", "table5", "fig16_table",
           "closest_target", "DELAUNAY_GPU_REMARK"]

PAPER_INPUTS = (5000, 10000, 50000, 100000)
PAPER_OUTPUTS = (1000, 5000, 10000, 50000)
#: Figure 16's output size: "controlled in 9000~13000".
FIG16_OUTPUT = 10000

#: Why Delaunay-GPU has no time here, in the paper's words and ours.
DELAUNAY_GPU_REMARK = ("unavailable: no implementation of Delaunay-GPU [28] runs here (no released "
                       "code, needs a GPU); the paper: \"The Delaunay-GPU achieves the fastest "
                       "speed for remeshing tasks. The reason is that it utilizes GPU-based "
                       "parallel computing\"")

_SECONDS_TEXT = ("`seconds`: one run at the kept size, the method's final run alone (csf's "
                 "input checks, field and sizing included, which every try shares; not the "
                 "other tries of its size search, no file I/O, no process start-up; "
                 f"{PROTOCOL_DOC})")


def _size_label(n) -> str:
    n = int(n)
    return f"{n // 1000}k" if n % 1000 == 0 and n >= 1000 else (f"{n / 1000:.1f}k" if n >= 1000
                                                                else str(n))


def _snap(n, sizes, tolerance):
    """The paper size within ``tolerance`` (relative) of ``n``, else ``n`` itself."""
    best = min(sizes, key=lambda s: abs(math.log(max(n, 1) / s)))
    return best if abs(n / best - 1.0) <= tolerance else int(n)


def closest_target(records, output: int = FIG16_OUTPUT):
    """The records' target vertex count closest to ``output`` (None without one)."""
    targets = sorted({int(t) for t in records["target_vertices"] if finite(t)}) if len(records) \
        else []
    return min(targets, key=lambda t: abs(math.log(t / output))) if targets else None


def _with_sizes(part, tolerance):
    part = part.copy()
    if len(part):
        part["in_size"] = [_snap(n, PAPER_INPUTS, tolerance) if finite(n) else -1
                           for n in part["mesh_vertices"]]
        part["out_size"] = [_snap(n, PAPER_OUTPUTS, tolerance) if finite(n) else -1
                            for n in part["target_vertices"]]
    return part


def _times(sel, statistic, value_statuses):
    """(seconds of the repeats with a value status, their statistic or NaN)."""
    good = sel[sel["status"].isin(value_statuses)] if len(sel) else sel
    seconds = pd.to_numeric(good["seconds"], errors="coerce").to_numpy(float) \
        if len(good) else np.array([])
    seconds = seconds[np.isfinite(seconds)]
    if not len(seconds):
        return seconds, float("nan")
    return seconds, float(np.median(seconds) if statistic == "median" else seconds.min())


def _failed_cell(sel, method, where, notes_fn) -> Cell:
    first = sel.iloc[0]
    if first["status"] == Status.UNAVAILABLE and method == "delaunay-gpu":
        return Cell(Status.UNAVAILABLE.value, mark=notes_fn.mark(DELAUNAY_GPU_REMARK, ""),
                    method=method, metric="s", source="ours")
    message = first["status"] + (f": {short_error(first['error'])}" if first["error"] else "")
    text = Status.UNAVAILABLE.value if first["status"] == Status.UNAVAILABLE else "Nan"
    return Cell(text, mark=notes_fn.mark(message, where), method=method, metric="s",
                source="ours")


def _out_of_window(sel) -> bool:
    return bool(len(sel)) and bool((sel["status"] == Status.TARGET_NOT_REACHED).any())


_OUT_TEXT = ("target_not_reached: output outside the window; its time is shown but is not one of "
             "the protocol's (vertex counts here)")


def _seconds_cell(part, size, out, method, statistic, value_statuses, notes_fn, long_rows,
                  repeats) -> Cell:
    """Our seconds of one (input size, output size, method) cell of Table 5: the median (or
    the best) of its repeats with a value status, "not run", or the failed status with a
    footnote; a time of an output outside the window is marked."""
    sel = part[(part["in_size"] == size) & (part["out_size"] == out)
               & (part["method"] == method)] if len(part) else part
    seconds, value = _times(sel, statistic, value_statuses)
    where = f"{method}, {_size_label(size)} -> {_size_label(out)}"
    if not len(sel):
        cell = Cell("not run", method=method, metric="s", source="ours")
    elif not len(seconds):
        cell = _failed_cell(sel, method, where, notes_fn)
    else:
        cell = Cell(fmt(value, "seconds"), value, method=method, metric="s", source="ours")
        repeats.append(len(seconds))
        if _out_of_window(sel):
            vertices = pd.to_numeric(sel["vertices"], errors="coerce").median() \
                if "vertices" in sel.columns else float("nan")
            cell.mark = notes_fn.mark(_OUT_TEXT, f"{where}: {count_text(vertices)} v")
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
        cell = Cell(f"{value:g}", float(value), method="csf", metric="s", source="paper")
    elif (size, out) in paper:
        cell = Cell("-" if "not run" in note else ">300", mark=notes_fn.mark(
            f"paper: {note}", ""), method="csf", metric="s", source="paper")
    else:
        cell = Cell("", method="csf", metric="s", source="paper")
    long_rows.append({"table": 5, "input": size, "output": out, "source": "paper",
                      "method": "csf", "metric": "seconds", "value": cell.value, "n": 0,
                      "statistic": "", "min": float("nan"), "max": float("nan"),
                      "note": note})
    return cell


def table5(run, *, methods=("csf", "csf-1thread"), statistic: str = "median",
           tolerance: float = 0.2, value_statuses=VALUE_STATUSES, group: str | None = None
           ) -> Table:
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
    group : str, optional
        The records' group; default: every timing group of the run (the paper preset's
        ``timing``, for the 10k row, and ``timing-grid``, for the others).
    """
    if statistic not in ("median", "best"):
        raise InvalidInputError(f"statistic must be 'median' or 'best', not {statistic!r}")
    records = timing_records(run, group)
    present = [m for m in methods if len(records) and (records["method"] == m).any()]
    shown = present or [methods[0]]
    part = _with_sizes(records[records["method"].isin(shown)] if len(records) else records,
                       tolerance)
    inputs = sorted(set(PAPER_INPUTS) | (set(part["in_size"]) if len(part) else set()))
    outputs = sorted(set(PAPER_OUTPUTS) | (set(part["out_size"]) if len(part) else set()))
    paper = paper_seconds()
    notes_fn = Footnotes()
    rows, long_rows, repeats = [], [], []
    for out in outputs:
        cells = []
        for size in inputs:
            for method in shown:
                cells.append(_seconds_cell(part, size, out, method, statistic, value_statuses,
                                           notes_fn, long_rows, repeats))
            cells.append(_paper_seconds_cell(paper, size, out, notes_fn, long_rows))
        rows.append(Row(_size_label(out), "ours", cells))
    notes = _table5_notes(run, part, methods, present, shown, statistic, repeats, tolerance)
    stat = "median" if statistic == "median" else "minimum"
    return Table(5, "table5", "Table 5. Runtime statistics (seconds) of our method with "
                 "different numbers of input and output points. [ours: seconds of the final "
                 f"run alone, {stat} of the repeats]",
                 [(_size_label(s), [timing_header(m) for m in shown] + ["paper"])
                  for s in inputs],
                 "output \\ input", rows, notes, notes_fn.items(), pd.DataFrame(long_rows),
                 protocol=_timing_protocol(run, part, statistic, repeats))


def _timing_protocol(run, part, statistic, repeats) -> list:
    """The caption's protocol sentences of a timing table."""
    if not len(part):
        return [f"Times: {_SECONDS_TEXT}."]
    groups = sorted(set(part["group"])) if "group" in part.columns else []
    targets = sorted({int(t) for t in part["target_vertices"] if finite(t)})
    stat = "median" if statistic == "median" else "minimum (best)"
    n = f"{min(repeats)}-{max(repeats)}" if repeats and min(repeats) != max(repeats) else (
        str(repeats[0]) if repeats else "0")
    return [target_text(run, part, groups, several="the rows"),
            window_text(window_of(run, groups), targets, mark="its time marked, its size in "
                        "a footnote (Figure 16 leaves it out)"),
            f"Times: {_SECONDS_TEXT}; the {stat} of {n} repeats per cell, each task run one "
            "at a time after the other groups (so that timings do not compete)."]


def _table5_notes(run, part, methods, present, shown, statistic, repeats, tolerance) -> list:
    """Table 5's notes: what "ours" is (statistic, repeats, machine), the run's timing notes,
    what was not run, the inputs, how to read the grid, the methods' labels."""
    env = (run.meta or {}).get("environment") or {}
    notes = []
    if not len(part):
        notes.append("Not computed: this run has no timing records of "
                     f"{' or '.join(methods)}; only the paper's seconds are shown.")
    else:
        stat = "median" if statistic == "median" else "minimum (best)"
        notes.append(f"Ours: the {stat} of {min(repeats) if repeats else 0}-"
                     f"{max(repeats) if repeats else 0} repeats per cell of `seconds`, one "
                     "run at the kept size (the final run alone, csf's shared setup included; "
                     "`search_seconds` has the whole search), group(s) "
                     f"{groups_text(part)}, on {env.get('cpu', 'an unrecorded CPU')} with "
                     f"{env.get('cores', '?')} cores; on a shared machine timings are "
                     "indicative, ratios within one run less so.")
        # how the timing tasks were scheduled is the runner's to say (run.json notes)
        run_notes = (run.meta or {}).get("notes") or []
        notes += [f"Run note: {n}" for n in (run_notes if isinstance(run_notes, list)
                                             else [run_notes])
                  if isinstance(n, str) and "timing" in n.lower()]
        missing = [m for m in methods if m not in present]
        if missing:
            notes.append(f"Not run: {', '.join(missing)}.")
        notes.append(_inputs_note(run, part, tolerance))
    notes.append("Columns: input vertices (the paper's top row); rows: output vertices asked "
                 "for (the paper's left column). Paper: the paper's Table 5 in seconds "
                 "('-': not run in the paper; '>300': the paper says > 5 min).")
    notes.append("Methods: " + "; ".join(method_title(m) for m in shown) + ".")
    return notes


def _inputs_note(run, part, tolerance) -> str:
    suites = ", ".join(sorted(set(part["suite"]))) if len(part) else ""
    standins = standin_suites(part, (run.meta or {}).get("meshes") or {},
                              (run.meta or {}).get("suites"))
    sizes = sorted({int(n) for n in part["mesh_vertices"] if finite(n)}) if len(part) else []
    return (f"Inputs: meshes of suite(s) {suites} ({', '.join(count_text(n) for n in sizes)} "
            f"vertices); a size within {tolerance:.0%} of one of the paper's counts is shown "
            "as that count." + (f" Stand-ins: {', '.join(standins)}." if standins else ""))


# --- Figure 16's table ---------------------------------------------------------------------------

def _fig16_cells(sel, method, statistic, value_statuses, notes_fn, where) -> list:
    """The (seconds, output vertices) cells of one method at one input size."""
    v_cell = Cell("", method=method, metric="v", source="ours")
    if not len(sel):
        return [Cell("not run", method=method, metric="s", source="ours"), v_cell]
    ok = sel[sel["status"] == Status.OK]
    seconds, value = _times(ok, statistic, (Status.OK,))
    vertices = pd.to_numeric(ok["vertices"], errors="coerce").median() \
        if len(ok) and "vertices" in ok.columns else float("nan")
    if len(seconds):
        cell = Cell(fmt(value, "seconds"), value, method=method, metric="s", source="ours")
        v_cell.text, v_cell.value = size_text(vertices) or "?", float(vertices)
        bad = sel[sel["status"] != Status.OK]
        if len(bad):
            cell.mark = notes_fn.mark(f"{len(bad)} of {len(sel)} repeats not ok "
                                      f"({', '.join(sorted(set(bad['status'])))}), left out",
                                      where)
        return [cell, v_cell]
    out = sel[sel["status"] == Status.TARGET_NOT_REACHED]
    if len(out):
        sizes = pd.to_numeric(out["vertices"], errors="coerce").median() \
            if "vertices" in out.columns else float("nan")
        v_cell.text, v_cell.value = "out", float(sizes)
        v_cell.mark = notes_fn.mark(_OUT_TEXT, f"{where}: {count_text(sizes)} v")
        return [Cell("-", method=method, metric="s", source="ours"), v_cell]
    return [_failed_cell(sel, method, where, notes_fn), v_cell]


def fig16_table(run, *, output: int = FIG16_OUTPUT, statistic: str = "median",
                tolerance: float = 0.2, value_statuses=VALUE_STATUSES,
                group: str | None = None) -> Table:
    """Figure 16's numbers: per input size (rows) and method (columns), the seconds and the
    output vertices at the output size closest to ``output``; only ``ok`` repeats (inside the
    window) count, as the paper's chart is of outputs "controlled in 9000~13000".

    Parameters
    ----------
    output : int
        The output size asked (the records' target closest to it is shown).
    statistic : {"median", "best"}
    group : str, optional
        The records' group (default: every timing group of the run).
    """
    if statistic not in ("median", "best"):
        raise InvalidInputError(f"statistic must be 'median' or 'best', not {statistic!r}")
    records = timing_records(run, group)
    target = closest_target(records, output)
    part = _with_sizes(records[records["target_vertices"] == target] if target else
                       records.iloc[0:0], tolerance)
    methods = method_order(list(dict.fromkeys(part["method"]))) if len(part) else []
    inputs = sorted(set(part["in_size"])) if len(part) else []
    notes_fn, rows, long_rows = Footnotes(), [], []
    for size in inputs:
        here = part[part["in_size"] == size]
        actual = sorted({int(n) for n in here["mesh_vertices"] if finite(n)})
        cells = []
        for method in methods:
            sel = here[here["method"] == method]
            pair = _fig16_cells(sel, method, statistic, value_statuses, notes_fn,
                                f"{method} at {_size_label(size)}")
            cells += pair
            long_rows += [{"table": 16, "input": size, "output": target, "source": "ours",
                           "method": method, "metric": "seconds" if c.metric == "s" else
                           "vertices", "value": c.value, "statistic": statistic,
                           "n": int((sel["status"] == Status.OK).sum()) if len(sel) else 0,
                           "status": ",".join(sorted(set(sel["status"]))) if len(sel) else
                           "not run"} for c in pair]
        rows.append(Row(_size_label(size), "ours", cells,
                        [", ".join(count_text(n) for n in actual)]))
    repeats = [int(n) for n in pd.DataFrame(long_rows)["n"]] if long_rows else []
    repeats = [n for n in repeats if n]
    title = ("Figure 16 (its numbers). Run time of the paper's methods against the number of "
             f"input points, at {count_text(target)} output vertices [ours: seconds of the "
             "final run alone]" if target else "Figure 16 (its numbers). Run time against the "
             "number of input points")
    notes = _fig16_notes(run, part, methods, tolerance)
    return Table(16, "table_fig16", title, [(timing_header(m), ["s", "v"]) for m in methods],
                 "input", rows, notes, notes_fn.items(), pd.DataFrame(long_rows),
                 protocol=_timing_protocol(run, part, statistic, repeats) if len(part) else [],
                 lead_headers=["input v"],
                 highlight=[timing_header(m) for m in methods if is_ours(m)])


def _fig16_notes(run, part, methods, tolerance) -> list:
    if not len(part):
        return ["Not computed: this run has no timing records."]
    env = (run.meta or {}).get("environment") or {}
    return [f"s: median seconds of the ok repeats (outputs inside the window); v: their median "
            "output vertices ('out': no repeat inside the window, its count in a footnote). On "
            f"{env.get('cpu', 'an unrecorded CPU')} with {env.get('cores', '?')} cores, group(s) "
            f"{groups_text(part)}; on a shared machine timings are indicative.",
            _inputs_note(run, part, tolerance),
            "The paper's Figure 16 is a chart without printed numbers: no paper values here.",
            "Methods: " + "; ".join(method_title(m) for m in methods) + "."]
