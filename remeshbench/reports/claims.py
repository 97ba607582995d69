"""Which of the paper's claims hold in a run: every sentence is computed from the records.

Each claim is a :class:`Claim` with the paper's statement, what the records say (a sentence built
from counts and medians of the records) and a verdict: ``holds``, ``does not hold``, ``no data``
or ``information`` (a comparison the paper makes without a threshold). The thresholds a verdict
uses are the paper's own numbers (70 %, 53 %, "most" = more than half, ...): docs/reports.md.
"""

from __future__ import annotations

import dataclasses
import math
import statistics

import numpy as np
import pandas as pd

from .figures import PAPER_TRACE_LINE, plural, timing_points, traces
from .paper_values import paper_values
from .selection import QUALITY_GROUP, VALUE_STATUSES, finite, group_records, summarise
from .tables import DISTANCE_COLUMNS, table5

__all__ = ["Claim", "paper_claims", "claims_markdown"]

HOLDS, FAILS, NO_DATA, INFO = "holds", "does not hold", "no data", "information"


@dataclasses.dataclass
class Claim:
    """One claim of the paper and what this run says about it."""

    topic: str
    paper: str
    finding: str
    verdict: str


def _pct(a: int, b: int) -> str:
    return f"{a} of {b} ({100.0 * a / b:.0f}%)" if b else f"{a} of {b}"


def _wide(summary, metric):
    """mesh x method table of one metric (NaN where missing or not finite)."""
    values = pd.to_numeric(summary[metric], errors="coerce").replace([np.inf, -np.inf], np.nan)
    frame = pd.DataFrame({"mesh": summary["mesh"].tolist(), "method": summary["method"].tolist(),
                          "v": values.tolist()})
    return frame.pivot_table(index="mesh", columns="method", values="v", aggfunc="first",
                             dropna=False)


def _wins(summary, metric: str, ours: str, direction: str):
    """(meshes where ``ours`` has the best value of ``metric``, meshes compared, rivals seen).

    A mesh counts when ``ours`` and at least one other method have a finite value; ties count
    as wins (the tables bold them all)."""
    if metric not in summary.columns or not len(summary):
        return 0, 0, set()
    wide = _wide(summary, metric)
    if ours not in wide.columns:
        return 0, 0, set()
    rows = wide[wide[ours].notna() & (wide.notna().sum(axis=1) >= 2)]
    best = rows.min(axis=1) if direction == "lower" else rows.max(axis=1)
    rivals = {m for m in rows.columns if m != ours and rows[m].notna().any()}
    return int((rows[ours] == best).sum()), len(rows), rivals


def _paper_share(tables, metrics, method="csf", direction="lower"):
    """The share of (model, measure) cells of the paper's own tables where ``method`` is best."""
    frame = pd.concat([paper_values(t) for t in tables])
    wide = frame[frame["metric"].isin(metrics)].pivot_table(
        index=["table", "model", "metric"], columns="method", values="value")
    best = wide.idxmin(axis=1) if direction == "lower" else wide.idxmax(axis=1)
    return int((best == method).sum()), len(best)


def _medians(summary, metric, methods):
    out = []
    for method in methods:
        values = summary.loc[summary["method"] == method, metric]
        values = [v for v in values if finite(v)]
        if values:
            values.sort()
            mid = len(values) // 2
            median = values[mid] if len(values) % 2 else 0.5 * (values[mid - 1] + values[mid])
            out.append(f"{method} {median:.3g}")
    return ", ".join(out)


def _best_share_claim(summary, ours, topic, stated, measures, direction, paper_tables,
                      paper_metrics, threshold, also=None) -> Claim:
    """A "csf is best on X % of the meshes" claim: the share of (mesh, measure) pairs where
    ``ours`` has the best value, against ``threshold`` (the paper's number), with the share the
    paper's own tables give under the same count; ``also``: a second method whose share the
    paper states too."""
    if summary is None or not len(summary):
        return Claim(topic, stated, "No data: no records in the quality group.", NO_DATA)
    counts = [(_wins(summary, column, ours, direction), text) for column, text in measures]
    w = sum(c[0] for c, _ in counts)
    n = sum(c[1] for c, _ in counts)
    if not n:
        return Claim(topic, stated, f"No data: {ours} and another method never both have a "
                                    f"value of {', '.join(c for c, _ in measures)} on the same "
                                    "mesh.", NO_DATA)
    rivals = sorted(set().union(*(c[2] for c, _ in counts)))
    parts = " and ".join(f"the {text} on {c[0]} of {plural(c[1], 'model')}" for c, text in counts)
    extra = ""
    if also is not None:
        a_w = sum(_wins(summary, column, also, direction)[0] for column, _ in measures)
        a_n = sum(_wins(summary, column, also, direction)[1] for column, _ in measures)
        extra = (f"; {also} is best on {_pct(a_w, a_n)}" if a_n else
                 f"; {also}: no data (not run or unavailable here)")
    pw, pn = _paper_share(paper_tables, paper_metrics, direction=direction)
    tables = " and ".join(str(t) for t in paper_tables)
    return Claim(topic, stated,
                 f"{ours} has {parts}, i.e. {_pct(w, n)} model-measure pairs (compared with "
                 f"{', '.join(rivals)}){extra}; the paper's own Tables {tables} give {ours} "
                 f"{_pct(pw, pn)}.", HOLDS if w / n >= threshold else FAILS)


def paper_claims(run, *, ours: str = "csf", adaptive: str = "adaptive-dunyach",
                 one_thread: str = "csf-1thread", distance: str = "sampled",
                 value_statuses=VALUE_STATUSES, group: str = QUALITY_GROUP) -> list:
    """The paper's claims checked against a run's records (list of :class:`Claim`), one
    function per claim, in the paper's order."""
    hd, md = DISTANCE_COLUMNS[(distance, "abs")]
    metrics = [hd, md, "Q_avg", "Q_min", "monotone_share", "spearman_area_curvature",
               "share_obtuse"]
    records = group_records(run.records, group)
    summary = summarise(records, metrics, value_statuses=value_statuses) if len(records) else None
    return [
        _distance_claim(summary, ours, hd, md, distance),
        _quality_claim(summary, ours),
        _monotonicity_claim(summary, ours),
        _obtuse_claim(summary, ours, adaptive, hd),
        _convergence_claim(run, ours, group, value_statuses),
        _speedup_claim(run, ours, one_thread),
        _runtime_claim(run, ours),
    ]


def _distance_claim(summary, ours, hd, md, distance) -> Claim:
    """Tables 1 and 3: csf best on 70 % of the model-measure pairs of distances."""
    return _best_share_claim(
        summary, ours, "geometric consistency",
        "our method obtains smaller Hausdorff and mean distances for 70% test meshes "
        "(Sec. 5.2, Tables 1 and 3)", [(hd, f"smallest Hd ({distance})"), (md, "smallest Md")],
        "lower", (1, 3), ("Hd", "Md"), 0.70)


def _quality_claim(summary, ours) -> Claim:
    """Tables 2 and 4: csf best on 53 % of the model-measure pairs of Q, Delaunay-GPU on 22 %."""
    return _best_share_claim(
        summary, ours, "mesh quality",
        "our method obtains the best Q(t) values for 53% test meshes, Delaunay-GPU for only 22% "
        "(Sec. 5.2, Tables 2 and 4)", [("Q_avg", "best Q_avg"), ("Q_min", "best Q_min")],
        "higher", (2, 4), ("Q_avg", "Q_min"), 0.53, also="delaunay-gpu")


def _monotonicity_claim(summary, ours) -> Claim:
    """Figure 12: better monotonicity of the area-curvature curve."""
    stated = ("the curves generated by our method have better monotonicity, i.e. better "
              "curvature sensitivity (Sec. 5.3, Figure 12)")
    w, n, rivals = (_wins(summary, "monotone_share", ours, "higher") if summary is not None
                    else (0, 0, set()))
    if not n:
        return Claim("curvature sensitivity", stated,
                     f"No data: no mesh with monotone_share of {ours} and another method.",
                     NO_DATA)
    methods = [ours] + sorted(rivals)
    rho = _medians(summary, "spearman_area_curvature", methods)
    return Claim(
        "curvature sensitivity", stated,
        f"{ours}'s curve is the most monotone (highest share of decreasing consecutive bins) "
        f"on {_pct(w, n)} meshes; median monotone_share: "
        f"{_medians(summary, 'monotone_share', methods)}"
        + (f"; median Spearman rho(area, curvature): {rho}." if rho else "."),
        HOLDS if w > n / 2 else FAILS)


def _both(summary, metric, ours, other) -> list:
    """(ours, other) values of ``metric`` on the meshes where both have one."""
    if summary is None or not len(summary):
        return []
    wide = _wide(summary, metric)
    if ours not in wide.columns or other not in wide.columns:
        return []
    both = wide[[ours, other]].dropna()
    return list(zip(both[ours].tolist(), both[other].tolist()))


def _obtuse_claim(summary, ours, adaptive, hd) -> Claim:
    """Figure 13 / abstract: fewer obtuse triangles than the adaptive remeshing, features kept."""
    stated = ("compared with adaptive remeshing [13], our method avoids obtuse triangles as much "
              "as possible and keeps geometric features better (abstract, Figure 13)")
    obtuse, dist = _both(summary, "share_obtuse", ours, adaptive), _both(summary, hd, ours, adaptive)
    if not obtuse:
        return Claim("obtuse triangles", stated,
                     f"No data: no mesh with values of both {ours} and {adaptive}.", NO_DATA)
    fewer = sum(a < b for a, b in obtuse)
    closer = sum(a < b for a, b in dist)
    return Claim(
        "obtuse triangles", stated,
        f"{ours} has a smaller share of obtuse faces than {adaptive} on "
        f"{_pct(fewer, len(obtuse))} meshes and a smaller Hd on {_pct(closer, len(dist))}.",
        HOLDS if fewer > len(obtuse) / 2 and closer > len(dist) / 2 else FAILS)


def _convergence_claim(run, ours, group, value_statuses) -> Claim:
    """Figure 15: mean |ds| < 0.005 after 8 iterations for most models."""
    stated = ("most test models achieve a mean |Δs| < 0.005 after 8 iterations (Sec. 5.4, "
              "Figure 15)")
    data = traces(run, method=ours, group=group, value_statuses=value_statuses)
    if not data:
        return Claim("CSF convergence", stated,
                     f"No data: no {ours} record with a smoothing trace.", NO_DATA)
    reached = sum(any(x < PAPER_TRACE_LINE for x in trace[:8]) for _, trace in data.values())
    lengths = sorted(len(trace) for _, trace in data.values())
    return Claim(
        "CSF convergence", stated,
        f"The smoothing trace of {ours} falls below {PAPER_TRACE_LINE:g} within 8 "
        f"iterations on {_pct(reached, len(data))} meshes (iterations run: "
        f"{lengths[0]}-{lengths[-1]}).", HOLDS if reached > len(data) / 2 else FAILS)


def _speedup_claim(run, ours, one_thread) -> Claim:
    """Figure 16: parallel acceleration (Ours-P faster than Ours); Delaunay-GPU the fastest."""
    stated = ("our method with parallel acceleration (Ours-P) is faster than without (Ours); "
              "Delaunay-GPU is the fastest (Sec. 5.4, Figure 16)")
    target, points = timing_points(run)
    if ours not in points or one_thread not in points:
        missing = [m for m in (ours, one_thread) if m not in points]
        return Claim("parallel speed-up", stated,
                     f"No data: no timing records of {', '.join(missing)}.", NO_DATA)
    a = {p[0]: p[1] for p in points[ours]}
    b = {p[0]: p[1] for p in points[one_thread]}
    common = sorted(set(a) & set(b))
    faster = sum(a[s] < b[s] for s in common)
    speedups = [b[s] / a[s] for s in common if a[s] > 0]
    median = statistics.median(speedups) if speedups else float("nan")
    gpu = "delaunay-gpu"
    if gpu in points:
        medians = {m: {p[0]: p[1] for p in v} for m, v in points.items()}
        sizes = sorted(medians[gpu])
        fastest = sum(medians[gpu][s] <= min(v.get(s, math.inf) for v in medians.values())
                      for s in sizes)
        gpu_text = f"; {gpu} is the fastest method at {_pct(fastest, len(sizes))} input sizes"
    else:
        gpu_text = f"; {gpu}: no data (not run or unavailable here)"
    return Claim(
        "parallel speed-up", stated,
        f"At {target:,} output vertices, {ours} (all cores) is faster than {one_thread} at "
        f"{_pct(faster, len(common))} input sizes (median speed-up {median:.2f}x; "
        f"{run.meta.get('environment', {}).get('cores', '?')} cores){gpu_text}.",
        HOLDS if common and faster > len(common) / 2 else FAILS)


def _runtime_claim(run, ours) -> Claim:
    """Table 5: run time grows with the input size; the paper's seconds beside ours."""
    stated = ("more time is required for larger inputs and outputs; the method is not real-time "
              "(Sec. 5.4, Table 5: 26 s to > 5 min)")
    grid = table5(run).long
    ours_grid = grid[(grid["source"] == "ours") & (grid["method"] == ours)]
    ours_grid = ours_grid[[finite(v) for v in ours_grid["value"]]]
    if not len(ours_grid):
        return Claim("run time", stated, f"No data: no timing records of {ours}.", NO_DATA)
    rows = grown = 0
    for _, row in ours_grid.groupby("output"):
        series = row.sort_values("input")["value"].tolist()
        if len(series) >= 2:
            rows += 1
            grown += all(x <= y for x, y in zip(series, series[1:]))
    paper = grid[(grid["source"] == "paper")].set_index(["input", "output"])["value"]
    ratios = [paper.get((i, o)) / v for i, o, v in
              zip(ours_grid["input"], ours_grid["output"], ours_grid["value"])
              if finite(paper.get((i, o))) and v > 0]
    ratio_text = (f"; the paper's seconds are {statistics.median(ratios):.0f}x ours "
                  f"(median over the {len(ratios)} cells both have; other machine and "
                  "implementation)" if ratios else "; no cell in common with the paper")
    growth = (f"{ours}'s seconds grow with the input size in {grown} of {rows} output rows"
              if rows else "only one input size per output row was timed")
    return Claim("run time", stated, growth + ratio_text + ".",
                 (HOLDS if grown == rows else FAILS) if rows else INFO)


def claims_markdown(claims) -> str:
    """The claims as a Markdown list (also written as claims.md)."""
    lines = ["**Which of the paper's claims hold here** (every sentence computed from the "
             "records)", ""]
    for claim in claims:
        lines.append(f"- **{claim.topic}: {claim.verdict}.** Paper: \"{claim.paper}\". "
                     f"Here: {claim.finding}")
    return "\n".join(lines) + "\n"
