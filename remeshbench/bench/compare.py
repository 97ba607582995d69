"""Compare two benchmark runs task by task, as asv's ``compare`` does.

Tasks are matched on (group, mesh, method, target_vertices) -- ``group`` only when both runs
record it (records written by hand may leave it empty). Each matched pair gets one mark:

``newly failing``  ok in BASE, any other status in NEW (``target_not_reached`` included);
``fixed``          the reverse;
``worse``          a metric moved in its bad direction beyond its threshold;
``better``         a metric moved in its good direction beyond its threshold, none got worse;
``unchanged``      nothing beyond a threshold (also: failing in both runs);
``not comparable`` input checksum, method version, parameters or seed differ, the method is
                   unavailable on one side, or the task exists in one run only.

Quality metrics are judged by their declared direction (:data:`remeshbench.metrics.METRICS`);
metrics without a direction (``vertices``, ``faces``...) only when a threshold names them, and
then a drift either way beyond it is ``worse``. Times (:data:`TIME_METRICS`) are judged against
the spread of the repeats: ``worse`` needs at least two samples on each side, a median ratio
beyond the threshold AND no overlap of the two ranges of samples; anything else beyond the
threshold is reported as ``noisy`` and does not change the mark. Choices: docs/track-regressions.md.
"""

from __future__ import annotations

import dataclasses
import html
import json
import math
import re
import shutil
from pathlib import Path

from .._json import jsonable
from ..errors import InvalidInputError
from ..results import HIGHER, ID_COLUMNS, LOWER, METRICS, RunData, RunWriter, Status, load_run

__all__ = ["Threshold", "parse_threshold", "compare_runs", "Comparison", "Entry", "MetricChange",
           "TIME_METRICS", "HEADLINE", "MARKS", "render_markdown", "render_json", "render_html",
           "write_baseline"]

#: Measured (noisy) quantities, judged against the spread of repeats; all lower-is-better.
TIME_METRICS = {"seconds": LOWER, "search_seconds": LOWER, "peak_rss_mb": LOWER}
#: Quality metrics summarised per method (mean difference NEW - BASE).
HEADLINE = ("Q_min", "Q_avg", "Hd", "Md", "min_angle_deg")
#: Marks, most urgent first (the order of the Markdown table).
MARKS = ("newly failing", "worse", "not comparable", "fixed", "better", "unchanged")
_FAILING = ("newly failing", "worse")


@dataclasses.dataclass(frozen=True)
class Threshold:
    """How large a change must be to count: beyond ``absolute`` and beyond ``relative`` x |BASE|
    (whichever are given). For times the relative part is the ratio: 0.1 = 10 % slower."""

    absolute: float | None = None
    relative: float | None = None

    def exceeded(self, base: float, new: float) -> bool:
        limit = max(self.absolute or 0.0, (self.relative or 0.0) * abs(base))
        return abs(new - base) > limit

    def __str__(self):
        parts = ([f"{self.absolute:g}"] if self.absolute is not None else []) + (
            [f"{100 * self.relative:g}%"] if self.relative is not None else [])
        return "+".join(parts) or "0"


#: Deterministic quality metrics: any change beyond float noise counts.
DEFAULT_QUALITY = Threshold(absolute=1e-12, relative=1e-6)
#: Times: 10 % (asv's default factor is 1.1).
DEFAULT_TIME = Threshold(relative=0.10)


def parse_threshold(text: str) -> tuple[str, Threshold]:
    """``"Q_min=0.05"`` (absolute) or ``"Hd=10%"`` (relative to BASE) -> (metric, Threshold).

    Raises
    ------
    InvalidInputError
        Not ``METRIC=VALUE[%]``, an unknown metric, or a negative value.
    """
    match = re.fullmatch(r"\s*([A-Za-z0-9_]+)\s*=\s*([0-9.eE+-]+)\s*(%?)\s*", text or "")
    if not match:
        raise InvalidInputError(f"threshold {text!r} is not METRIC=VALUE or METRIC=VALUE%")
    name, number, percent = match.groups()
    if name not in METRICS and name not in TIME_METRICS:
        raise InvalidInputError(f"threshold {text!r}: unknown metric {name!r}")
    try:
        value = float(number)
    except ValueError:
        raise InvalidInputError(f"threshold {text!r}: {number!r} is not a number") from None
    if not value >= 0:
        raise InvalidInputError(f"threshold {text!r}: must be >= 0")
    return name, (Threshold(relative=value / 100) if percent else Threshold(absolute=value))


@dataclasses.dataclass
class MetricChange:
    """One metric of one task: BASE and NEW values (medians over repeats) and the judgement."""

    metric: str
    base: float
    new: float
    mark: str  # worse / better / noisy
    note: str = ""

    def describe(self) -> str:
        if self.metric in TIME_METRICS and self.base > 0 and math.isfinite(self.new):
            text = f"{self.metric} x{self.new / self.base:.2f}"
        else:
            text = f"{self.metric} {_fmt(self.base)} -> {_fmt(self.new)}"
            if math.isfinite(self.base) and math.isfinite(self.new):
                text += f" ({self.new - self.base:+.3g})"
        return text + (f" [{self.note}]" if self.note else "")


@dataclasses.dataclass
class Entry:
    """One task key compared: its mark, why, and the metrics that moved."""

    key: dict
    mark: str
    reason: str = ""
    base_status: str = ""
    new_status: str = ""
    changes: list = dataclasses.field(default_factory=list)
    n_base: int = 0
    n_new: int = 0

    def summary(self, limit: int = 4) -> str:
        shown = [c for c in self.changes if c.mark == "worse"] + [
            c for c in self.changes if c.mark != "worse"]
        text = "; ".join(c.describe() + ("" if c.mark in ("worse", "better") else f" {c.mark}")
                         for c in shown[:limit])
        if len(shown) > limit:
            text += f"; +{len(shown) - limit} more"
        return "; ".join(t for t in (self.reason, text) if t)


@dataclasses.dataclass
class Comparison:
    """Result of :func:`compare_runs`."""

    base: dict  # {"path", "label", "environment"}
    new: dict
    entries: list
    methods: list  # per-method aggregates (dicts)
    thresholds: dict
    warnings: list

    def counts(self) -> dict:
        out = {mark: 0 for mark in MARKS}
        for entry in self.entries:
            out[entry.mark] += 1
        return out

    @property
    def failed(self) -> bool:
        """True when a threshold is crossed (a ``worse`` task) or a task newly fails."""
        return any(e.mark in _FAILING for e in self.entries)


def _fmt(value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "nan"
    return f"{value:.4g}"


def _finite(values) -> list[float]:
    out = []
    for v in values:
        try:
            f = float(v)
        except (TypeError, ValueError):
            continue
        if math.isfinite(f):
            out.append(f)
    return out


def _median(values: list[float]) -> float:
    if not values:
        return float("nan")
    s = sorted(values)
    mid = len(s) // 2
    return s[mid] if len(s) % 2 else 0.5 * (s[mid - 1] + s[mid])


def _judge_quality(metric: str, direction, base_rows, new_rows, threshold: Threshold):
    if metric not in base_rows.columns or metric not in new_rows.columns:
        return None
    b, n = _finite(base_rows[metric]), _finite(new_rows[metric])
    if not b and not n:
        return None
    if not b or not n:  # a value appeared or became NaN (not computable: the output broke)
        mark = "better" if not b else "worse"
        return MetricChange(metric, _median(b), _median(n), mark,
                            "became NaN" if not n else "was NaN")
    base, new = _median(b), _median(n)
    if not threshold.exceeded(base, new):
        return None
    if direction is None:  # judged only because a threshold names it: a drift either way
        return MetricChange(metric, base, new, "worse", f"drift beyond {threshold}")
    improved = new > base if direction == HIGHER else new < base
    return MetricChange(metric, base, new, "better" if improved else "worse")


def _judge_time(metric: str, base_rows, new_rows, threshold: Threshold, min_samples: int):
    if metric not in base_rows.columns or metric not in new_rows.columns:
        return None
    b, n = _finite(base_rows[metric]), _finite(new_rows[metric])
    if not b or not n:
        return None
    base, new = _median(b), _median(n)
    if not threshold.exceeded(base, new):
        return None
    if len(b) < min_samples or len(n) < min_samples:
        return MetricChange(metric, base, new, "noisy",
                            f"{len(b)} vs {len(n)} samples: not judged")
    slower = new > base
    separated = min(n) > max(b) if slower else max(n) < min(b)
    if not separated:
        return MetricChange(metric, base, new, "noisy", "inside the spread of repeats")
    return MetricChange(metric, base, new, "worse" if slower else "better",
                        f"{len(b)} vs {len(n)} samples, ranges apart")


def _first_line(text) -> str:
    text = str(text or "").strip()
    return text.splitlines()[0][:120] if text else ""


def _uniq(rows, column) -> list:
    if column not in rows.columns:
        return []
    out = []
    for value in rows[column]:
        value = json.dumps(value, sort_keys=True) if isinstance(value, (dict, list)) else value
        if value not in out:
            out.append(value)
    return out


def _not_comparable(base_rows, new_rows, ignore) -> str:
    checks = [("mesh_sha256", "input checksum"), ("method_version", "method version"),
              ("params", "parameters"), ("seed", "seed")]
    for column, what in checks:
        if column in ignore:
            continue
        b, n = _uniq(base_rows, column), _uniq(new_rows, column)
        if b != n and not (column == "seed" and (_nanlist(b) or _nanlist(n))):
            show = (lambda v: str(v[0])[:12] if len(v) == 1 else f"{len(v)} values")
            return f"{what} differs ({show(b)} vs {show(n)})"
    for side, rows in (("BASE", base_rows), ("NEW", new_rows)):
        if (rows["status"] == Status.UNAVAILABLE).any():
            return f"unavailable in {side}"
    return ""


def _nanlist(values) -> bool:
    return any(isinstance(v, float) and math.isnan(v) for v in values)


def _judge_pair(entry: Entry, rb, rn, judged, thresholds, ignore, min_samples) -> None:
    """Set ``entry``'s mark, reason and metric changes from its BASE and NEW rows."""
    why = _not_comparable(rb, rn, ignore)
    if why:
        entry.mark, entry.reason = "not comparable", why
        return
    base_ok, new_ok = (rb["status"] == Status.OK).all(), (rn["status"] == Status.OK).all()
    if base_ok and not new_ok:
        failing = rn[rn["status"] != Status.OK].iloc[0]
        entry.mark = "newly failing"
        entry.reason = f"{failing['status']}: {_first_line(failing.get('error', ''))}".rstrip(": ")
        return
    if new_ok and not base_ok:
        entry.mark, entry.reason = "fixed", f"was {entry.base_status}"
        return
    if not base_ok:
        entry.reason = f"failing in both ({entry.base_status} -> {entry.new_status})"
        return
    for metric in judged:
        if metric in TIME_METRICS:
            change = _judge_time(metric, rb, rn, thresholds.get(metric, DEFAULT_TIME), min_samples)
        else:
            change = _judge_quality(metric, METRICS[metric].direction, rb, rn,
                                    thresholds.get(metric, DEFAULT_QUALITY))
        if change is not None:
            entry.changes.append(change)
    marks = {c.mark for c in entry.changes}
    entry.mark = "worse" if "worse" in marks else ("better" if "better" in marks else "unchanged")


def compare_runs(base, new, *, thresholds: dict | None = None, metrics=None, ignore=(),
                 min_samples: int = 2) -> Comparison:
    """Compare run NEW against run BASE.

    Parameters
    ----------
    base, new : path-like or RunData
        Run directories or result files (anything :func:`remeshbench.results.load_run`
        reads), or already loaded runs.
    thresholds : dict, optional
        metric -> :class:`Threshold`, overriding :data:`DEFAULT_QUALITY` / :data:`DEFAULT_TIME`;
        a metric without a direction is judged only when named here.
    metrics : iterable of str, optional
        Judge only these metrics (default: every directional metric and :data:`TIME_METRICS`).
    ignore : iterable of str
        Comparability columns not to check, e.g. ``("method_version",)`` to compare across a
        version bump.
    min_samples : int
        Samples per side below which times are never judged (only reported as ``noisy``).
    """
    base_run = base if isinstance(base, RunData) else load_run(base)
    new_run = new if isinstance(new, RunData) else load_run(new)
    thresholds = dict(thresholds or {})
    if metrics is None:
        judged = [m for m, info in METRICS.items() if info.direction in (HIGHER, LOWER)]
        judged += [m for m in thresholds if m not in judged and m not in TIME_METRICS]
        judged += [m for m in TIME_METRICS]
    else:
        judged = list(metrics)
    unknown = [m for m in judged if m not in METRICS and m not in TIME_METRICS]
    if unknown:
        raise InvalidInputError(f"unknown metric(s): {', '.join(unknown)}")

    a, b = base_run.records, new_run.records
    # records without a group (written by hand): tasks match on the rest of the key
    use_group = bool(len(a) and len(b)) and all(
        "group" in r.columns and (r["group"] != "").any() for r in (a, b))
    key_columns = (["group"] if use_group else []) + ["mesh", "method", "target_vertices"]

    def groups(frame):
        out = {}
        if not len(frame):
            return out
        for key, rows in frame.groupby(key_columns, sort=False, dropna=False):
            key = key if isinstance(key, tuple) else (key,)
            out[tuple("" if isinstance(k, float) and math.isnan(k) else k for k in key)] = rows
        return out

    ga, gb = groups(a), groups(b)
    entries, pairs = [], []
    for key in list(ga) + [k for k in gb if k not in ga]:
        keyd = dict(zip(key_columns, key))
        if isinstance(keyd.get("target_vertices"), float) and math.isfinite(keyd["target_vertices"]):
            keyd["target_vertices"] = int(keyd["target_vertices"])
        if key not in gb or key not in ga:
            side, rows = ("BASE", ga[key]) if key in ga else ("NEW", gb[key])
            status = "/".join(_uniq(rows, "status"))
            entries.append(Entry(keyd, "not comparable", f"only in {side}",
                                 base_status=status if side == "BASE" else "",
                                 new_status=status if side == "NEW" else ""))
            continue
        rb, rn = ga[key], gb[key]
        entry = Entry(keyd, "unchanged", base_status="/".join(_uniq(rb, "status")),
                      new_status="/".join(_uniq(rn, "status")), n_base=len(rb), n_new=len(rn))
        _judge_pair(entry, rb, rn, judged, thresholds, set(ignore), min_samples)
        entries.append(entry)
        pairs.append((entry, rb, rn))

    warnings = []
    db, dn = base_run.describe(), new_run.describe()
    if db["machine"] != dn["machine"]:
        warnings.append("the runs come from different machines: times are not comparable")
    comparison = Comparison(db, dn, entries, [], {m: str(t) for m, t in thresholds.items()},
                            warnings)
    comparison.methods = _aggregate(entries, pairs, [m for m in judged if m not in TIME_METRICS])
    return comparison


def _aggregate(entries, pairs, quality_metrics) -> list[dict]:
    """Per method: counts of marks, geometric mean of the time ratios (median NEW / median
    BASE of ``seconds`` per task) and mean differences NEW - BASE of the headline metrics, over
    the tasks that are comparable and ok in both runs."""
    rows_of = {id(entry): (rb, rn) for entry, rb, rn in pairs}
    by_method: dict[str, dict] = {}
    headline = [m for m in HEADLINE if m in quality_metrics]
    for entry in entries:
        method = entry.key["method"]
        agg = by_method.setdefault(method, {"method": method, "tasks": 0,
                                            **{mark: 0 for mark in MARKS},
                                            "_log_ratios": [], "_diffs": {m: [] for m in headline}})
        agg["tasks"] += 1
        agg[entry.mark] += 1
        if entry.mark in ("not comparable", "newly failing", "fixed") or entry.reason:
            continue
        rb, rn = rows_of[id(entry)]
        if "seconds" in rb.columns:
            tb, tn = _median(_finite(rb["seconds"])), _median(_finite(rn["seconds"]))
            if tb > 0 and tn > 0:
                agg["_log_ratios"].append(math.log(tn / tb))
        for metric in headline:
            if metric in rb.columns and metric in rn.columns:
                vb, vn = _median(_finite(rb[metric])), _median(_finite(rn[metric]))
                if math.isfinite(vb) and math.isfinite(vn):
                    agg["_diffs"][metric].append(vn - vb)
    out = []
    for agg in by_method.values():
        logs = agg.pop("_log_ratios")
        diffs = agg.pop("_diffs")
        agg["time_ratio_geomean"] = math.exp(sum(logs) / len(logs)) if logs else float("nan")
        agg["time_pairs"] = len(logs)
        agg["mean_diff"] = {m: (sum(v) / len(v) if v else float("nan")) for m, v in diffs.items()}
        out.append(agg)
    return out


# --- rendering ------------------------------------------------------------------------------

def _headline_counts(comparison: Comparison) -> str:
    counts = comparison.counts()
    return ", ".join(f"{counts[m]} {m}" for m in MARKS if counts[m]) or "no tasks"


def _run_line(side: str, d: dict) -> str:
    commit = d["commit"] + ("+dirty" if d.get("dirty") else "") if d["commit"] else "?"
    return f"{side}: `{d['path']}` (remeshbench {d['version'] or '?'} @ {commit}, {d['date'] or '?'})"


def _method_rows(comparison: Comparison):
    headline = list(comparison.methods[0]["mean_diff"]) if comparison.methods else []
    header = ["method", "tasks", "newly failing", "worse", "fixed", "better", "not comparable",
              "time (geomean ratio)"] + [f"mean d{m}" for m in headline]
    rows = []
    for agg in comparison.methods:
        ratio = agg["time_ratio_geomean"]
        rows.append([agg["method"], str(agg["tasks"])] + [str(agg[m]) for m in (
            "newly failing", "worse", "fixed", "better", "not comparable")] + [
            f"x{ratio:.2f} (n={agg['time_pairs']})" if math.isfinite(ratio) else "-"] + [
            f"{agg['mean_diff'][m]:+.3g}" if math.isfinite(agg["mean_diff"][m]) else "-"
            for m in headline])
    return header, rows


def _change_rows(comparison: Comparison):
    header = ["mark", "mesh", "method", "target", "what changed"]
    if any("group" in e.key for e in comparison.entries):
        header.insert(1, "group")
    order = {m: i for i, m in enumerate(MARKS)}
    rows = []
    for e in sorted(comparison.entries, key=lambda e: order[e.mark]):
        if e.mark == "unchanged":
            continue
        target = e.key.get("target_vertices", "")
        row = [e.mark, str(e.key["mesh"]), str(e.key["method"]), str(target), e.summary()]
        if "group" in header:
            row.insert(1, str(e.key.get("group", "")))
        rows.append(row)
    return header, rows


def _md_table(header, rows) -> list[str]:
    def cell(text):
        return str(text).replace("|", "\\|")

    return (["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
            + ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows])


def _unchanged_line(comparison: Comparison) -> str:
    unchanged = [e for e in comparison.entries if e.mark == "unchanged"]
    noisy = sum(any(c.mark == "noisy" for c in e.changes) for e in unchanged)
    return f"{len(unchanged)} unchanged task(s) not shown" + (
        f" ({noisy} with a time difference inside the noise, not judged)." if noisy else ".")


def render_markdown(comparison: Comparison) -> str:
    """Short Markdown for a pull request: summary, per-method table, changed tasks only."""
    verdict = "FAIL" if comparison.failed else "ok"
    head = [_run_line("base", comparison.base), _run_line("new", comparison.new)]
    if comparison.thresholds:
        head.append("thresholds: " + ", ".join(f"{m}={t}" for m, t in comparison.thresholds.items()))
    head += [f"**warning:** {w}" for w in comparison.warnings]
    lines = [f"**remeshbench compare: {verdict}** -- {_headline_counts(comparison)}", "",
             "  \n".join(head)]  # Markdown line breaks: one paragraph, one line each
    lines += [""] + _md_table(*_method_rows(comparison))
    header, rows = _change_rows(comparison)
    if rows:
        lines += [""] + _md_table(header, rows)
    lines += ["", _unchanged_line(comparison)]
    return "\n".join(lines) + "\n"


def render_json(comparison: Comparison) -> str:
    document = {"schema": "remeshbench.compare/1", "failed": comparison.failed,
                "counts": comparison.counts(), "base": comparison.base, "new": comparison.new,
                "thresholds": comparison.thresholds, "warnings": comparison.warnings,
                "methods": comparison.methods,
                "entries": [dataclasses.asdict(e) for e in comparison.entries]}
    return json.dumps(jsonable(document, nan_to_none=True), indent=1)


def render_html(comparison: Comparison) -> str:
    def table(header, rows):
        head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>"
                       for row in rows)
        return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"

    verdict = "FAIL" if comparison.failed else "ok"
    parts = [f"<h1>remeshbench compare: {verdict}</h1>",
             f"<p>{html.escape(_headline_counts(comparison))}</p>",
             f"<p>{html.escape(_run_line('base', comparison.base))}<br>"
             f"{html.escape(_run_line('new', comparison.new))}</p>"]
    parts += [f"<p><b>warning:</b> {html.escape(w)}</p>" for w in comparison.warnings]
    parts.append(table(*_method_rows(comparison)))
    header, rows = _change_rows(comparison)
    if rows:
        parts.append(table(header, rows))
    parts.append(f"<p>{html.escape(_unchanged_line(comparison))}</p>")
    style = "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px}"
    return ("<!doctype html><html><head><meta charset='utf-8'><title>remeshbench compare</title>"
            f"<style>{style}</style></head><body>{''.join(parts)}</body></html>\n")


# --- baselines ------------------------------------------------------------------------------

def write_baseline(run, out, columns) -> int:
    """Write a slim copy of ``run`` (identity columns, status and ``columns`` only) as a run
    directory at ``out``: small enough to commit, and loadable as BASE by :func:`compare_runs`.

    Returns the number of records written.
    """
    run = run if isinstance(run, RunData) else load_run(run)
    out = Path(out)
    if (out / "records.csv").exists():
        (out / "records.csv").unlink()
    if out.exists() and not any(out.iterdir()):
        shutil.rmtree(out)
    writer = RunWriter(out)
    meta = {k: v for k, v in run.meta.items() if k not in ("schema",)}
    meta["meshes"] = {m: {k: v for k, v in (meta.get("meshes", {}).get(m) or {}).items()
                          if k in ("source", "sha256_arrays", "sha256_bytes", "vertices", "faces")}
                      for m in meta.get("meshes", {})}
    meta["notes"] = (f"slim baseline of {run.path} (columns: {', '.join(columns)}); "
                     "regenerate with scripts/update-baseline")
    writer.write_meta(meta)
    keep = set(ID_COLUMNS) | {"status", "error"} | set(columns)
    count = 0
    for record in run.records.to_dict("records"):
        writer.append({k: (None if isinstance(v, float) and math.isnan(v) else v)
                       for k, v in record.items() if k in keep})
        count += 1
    return count
