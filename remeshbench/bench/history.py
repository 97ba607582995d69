"""One metric over many runs (``remeshbench history``), for tracking a method across versions.

Each run becomes one point per series (a method, or a (method, mesh) pair with ``per_mesh``):
the median over the repeats of each task that finished ``ok``, then over the meshes the
arithmetic mean (the geometric mean for times, which are ratios at heart). The meshes are the
common successful ones (:mod:`.summary`): those where every method shown is ``ok`` in every run,
so that a version that fails on the hard meshes does not look better for it; each point's
failures are counted beside it. Runs are ordered by
remeshbench version (numerically: 0.10 after 0.9), then date, then commit, all read from the
environment in ``run.json``; ``order="given"`` keeps the command line's order.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re
import statistics
from collections import Counter
from pathlib import Path

import pandas as pd

from .._json import jsonable
from ..errors import InvalidInputError
from ..results import METRICS, Status, load_run
from .summary import case_keys, common_meshes, failures_text

try:  # optional third-party: orders pre-releases and post-releases right; else numbers only
    from packaging.version import InvalidVersion, Version
except ImportError:
    Version = None

__all__ = ["History", "load_history", "render_table", "plot_history"]

_GEOMETRIC = {"seconds", "search_seconds", "wall_seconds", "peak_rss_mb"}


@dataclasses.dataclass
class History:
    """``runs``: one dict per run (label, path, version, commit, date), in order; ``series``:
    name -> list of values (NaN where the run has no ok task), aligned with ``runs``;
    ``counts``: name -> list of the number of meshes behind each value; ``failures``: name ->
    list of the series' failures in each run (``"1 crash"``, "" for none); ``note``: what the
    values are over."""

    metric: str
    runs: list
    series: dict
    counts: dict
    failures: dict = dataclasses.field(default_factory=dict)
    note: str = ""


def _version_key(text: str):
    if Version is not None:
        try:
            return (0, Version(text))
        except InvalidVersion:
            pass
    numbers = tuple(int(n) for n in re.findall(r"\d+", text or ""))
    return (1, numbers) if numbers else (2, ())


def _sort_key(run: dict):
    return (_version_key(run["version"]), run["date"], run["commit"])


def _aggregate(values, geometric: bool) -> float:
    values = [v for v in values if math.isfinite(v)]
    if not values:
        return float("nan")
    if geometric and all(v > 0 for v in values):
        return math.exp(sum(math.log(v) for v in values) / len(values))
    return sum(values) / len(values)


def load_history(paths, metric: str, *, method: str | None = None, mesh: str | None = None,
                 per_mesh: bool = False, order: str = "version") -> History:
    """Read ``metric`` from every run of ``paths``.

    Parameters
    ----------
    paths : iterable of path-like
        Run directories or result files (:func:`remeshbench.results.load_run`).
    metric : str
        A column of the records (a metric of :data:`remeshbench.metrics.METRICS` or ``seconds``,
        ``search_seconds``, ``wall_seconds``, ``peak_rss_mb``).
    method, mesh : str, optional
        Keep only this method label / mesh id.
    per_mesh : bool
        One series per (method, mesh) instead of per method.
    order : {"version", "date", "given"}

    Raises
    ------
    InvalidInputError
        A run does not load, the metric is not a column, or nothing matches the filters.
    """
    if order not in ("version", "date", "given"):
        raise InvalidInputError(f"order must be version, date or given, not {order!r}")
    loaded = []
    for path in paths:
        run = load_run(path)
        if metric not in run.records.columns:
            raise InvalidInputError(f"{path}: no column {metric!r} in its records")
        loaded.append(run)
    if not loaded:
        raise InvalidInputError("no runs given")
    described = []
    for index, run in enumerate(loaded):
        d = run.describe()
        d["label"] = run.path.parent.name if run.path.is_file() else run.path.name
        d["index"] = index
        described.append(d)
    if order == "version":
        pairs = sorted(zip(described, loaded), key=lambda p: (_sort_key(p[0]), p[0]["index"]))
    elif order == "date":
        pairs = sorted(zip(described, loaded), key=lambda p: (p[0]["date"], p[0]["index"]))
    else:
        pairs = list(zip(described, loaded))

    frames = []
    for index, (_, run) in enumerate(pairs):
        frame = run.records
        if method is not None:
            frame = frame[frame["method"] == method]
        if mesh is not None:
            frame = frame[frame["mesh"] == mesh]
        frame = frame.assign(_run=index)
        frame["_series"] = (frame["method"] + " / " + frame["mesh"]) if per_mesh else frame["method"]
        frames.append(frame)
    combined = pd.concat(frames, ignore_index=True)
    names = list(dict.fromkeys(combined["_series"]))
    # one compared unit per (run, series): a mesh counts only where every one of them is ok
    combined["_unit"] = combined["_run"].astype(str) + "\t" + combined["_series"]
    selection = common_meshes(combined, unit="_unit")
    # a per-mesh series aggregates nothing across meshes: its points are its mesh where ok
    ok = combined[(combined["status"] == Status.OK) if per_mesh else selection.mask(combined)]
    per_run = [{} for _ in pairs]
    for (index, name, _key), rows in ok.groupby(["_run", "_series", case_keys(ok)], sort=False):
        values = [float(v) for v in rows[metric] if isinstance(v, (int, float))
                  and math.isfinite(float(v))]
        if values:
            per_run[index].setdefault(name, []).append(statistics.median(values))
    if not len(combined) or not any(per_run):
        raise InvalidInputError(
            f"no mesh where every method is ok in every run has a finite {metric!r}"
            + (f" (method {method!r})" if method else "") + (f" (mesh {mesh!r})" if mesh else ""))
    names = [n for n in names if any(n in p for p in per_run)]  # no value anywhere: no series
    geometric = metric in _GEOMETRIC
    series = {n: [_aggregate(p.get(n, []), geometric) for p in per_run] for n in names}
    counts = {n: [len(p.get(n, [])) for p in per_run] for n in names}
    failures = {n: [failures_text(selection.failures.get(f"{i}\t{n}", Counter()), empty="")
                    for i in range(len(pairs))] for n in names}
    note = (f"per mesh: each value is its mesh's median over the ok repeats" if per_mesh else
            f"{'arithmetic' if not geometric else 'geometric'} means over the "
            f"{len(selection.cases)} of {selection.total} meshes where every method shown is ok "
            "in every run (common successful meshes)")
    return History(metric, [d for d, _ in pairs], series, counts, failures, note)


def render_table(history: History, fmt: str = "md") -> str:
    """The history as Markdown (``md``), CSV (``csv``) or JSON (``json``)."""
    if fmt == "json":
        return json.dumps(jsonable(dataclasses.asdict(history), nan_to_none=True), indent=1) + "\n"
    header = ["run", "version", "commit", "date"] + list(history.series)
    rows = []
    for i, run in enumerate(history.runs):
        cells = [run["label"], run["version"] or "?", run["commit"] or "?", run["date"][:19]]
        for name, values in history.series.items():
            v, n = values[i], history.counts[name][i]
            failed = (history.failures.get(name) or [""] * len(history.runs))[i]
            extra = ", ".join(x for x in (f"n={n}" if n > 1 else "",
                                          f"failed: {failed}" if failed else "") if x)
            cells.append(("-" if not math.isfinite(v) else f"{v:.6g}")
                         + (f" ({extra})" if extra and fmt == "md" else ""))
        rows.append(cells)
    if fmt == "csv":
        buf = io.StringIO()
        writer = csv.writer(buf)
        writer.writerow(header)
        writer.writerows([[c.split(" (")[0] for c in row] for row in rows])
        return buf.getvalue()
    if fmt != "md":
        raise InvalidInputError(f"format must be md, csv or json, not {fmt!r}")
    lines = [f"{history.metric} over {len(history.runs)} runs", "",
             "| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    if history.note:
        lines += ["", f"({history.note}; n: meshes behind a value; failed: the series' meshes "
                      "that are not ok in that run)"]
    return "\n".join(lines) + "\n"


def plot_history(history: History, out) -> Path:
    """Line plot of every series over the runs, saved to ``out`` (.png or .svg)."""
    out = Path(out)
    if out.suffix.lower() not in (".png", ".svg"):
        raise InvalidInputError(f"plot file {out} must end in .png or .svg")
    import matplotlib  # start-up cost (~1 s): only a plot needs it, not `history` tables

    matplotlib.use("Agg")  # files only, never a display
    import matplotlib.pyplot as plt

    info = METRICS.get(history.metric)
    x = list(range(len(history.runs)))
    fig, ax = plt.subplots(figsize=(max(5.0, 1.1 * len(x) + 2), 3.6))
    for name, values in history.series.items():
        ax.plot(x, values, marker="o", label=name)
    ax.set_xticks(x)
    ax.set_xticklabels([f"{r['version'] or '?'}\n{(r['commit'] or '?')[:7]}" for r in history.runs],
                       fontsize=8)
    label = history.metric + (f" [{info.unit}]" if info and info.unit not in ("1", "") else "")
    if info and info.direction:
        label += f" ({info.direction} is better)"
    elif history.metric in _GEOMETRIC:
        label += " (lower is better)"
    ax.set_ylabel(label)
    ax.set_xlabel("remeshbench version / commit")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out
