"""Which of the paper's claims hold in a run: every sentence is computed from the records.

Two sections (docs/reports.md, "Claims"):

- **against the paper's comparison set** -- each of the paper's claims judged as the paper made
  it: ours (``csf``) against Adaptive [13], CVT [49], Particle [43] and Delaunay-GPU [28]
  (:data:`~.paper_values.PAPER_SET`, the labels that stand for them), with the counts behind
  the verdict;
- **among every method that ran** -- where ours stands in the whole field (information: the
  paper made no claim about methods it did not run).

Counts are over the common successful meshes of the compared methods (:mod:`.claim_counts`),
and every verdict names its data (the paper's models or stand-ins). A :class:`Claim` is one line
(verdict, the numbers); the paper's words and the long lists are its folded ``details``.
"""

from __future__ import annotations

import dataclasses
import html
import statistics

from ..bench.summary import common_medians
from .claim_counts import compare, data_text, paper_share, wide, wins
from .figures import PAPER_TRACE_LINE, timing_points, traces
from .paper_values import PAPER_SET, comparison_set
from .selection import (QUALITY_GROUP, VALUE_STATUSES, finite, group_records, summarise,
                        timing_records)
from .tables import DISTANCE_COLUMNS, table5

__all__ = ["Claim", "PAPER_SECTION", "ALL_SECTION", "SECTION_TITLES", "paper_claims",
           "claims_markdown", "claims_html", "claim_lines"]

HOLDS, FAILS, NO_DATA, INFO = "holds", "does not hold", "no data", "information"
PAPER_SECTION, ALL_SECTION = "paper", "all"
SECTION_TITLES = {
    PAPER_SECTION: ("Against the paper's comparison set (Adaptive [13], CVT [49], Particle [43], "
                    "Delaunay-GPU [28]; adaptive-dunyach, cvt-lloyd and particle are our "
                    "implementations after them, Delaunay-GPU has none here)"),
    ALL_SECTION: "Ours among every method that ran (information: the paper ran none of the others)",
}


@dataclasses.dataclass
class Claim:
    """One claim of the paper and what this run says about it.

    Attributes
    ----------
    topic : str
    paper : str
        The paper's words (and where).
    finding : str
        The numbers behind the verdict, one line.
    verdict : str
        ``holds``, ``does not hold``, ``no data`` or ``information``.
    section : str
        :data:`PAPER_SECTION` or :data:`ALL_SECTION`.
    data : str
        Which data the counts are on (``on 12 stand-ins``).
    details : list of str
        What a reader unfolds: the compared methods, those left out and why, per-mesh results.
    """

    topic: str
    paper: str
    finding: str
    verdict: str
    section: str = PAPER_SECTION
    data: str = ""
    details: list = dataclasses.field(default_factory=list)


def _pct(a: int, b: int) -> str:
    return f"{a} of {b} ({100.0 * a / b:.0f}%)" if b else f"{a} of {b}"


@dataclasses.dataclass
class _Inputs:
    """What every claim reads: the run, its quality records and their summary."""

    run: object
    records: object
    summary: object
    ours: str
    hd: str
    md: str
    distance: str


def paper_claims(run, *, ours: str = "csf", adaptive: str = "adaptive-dunyach",
                 one_thread: str = "csf-1thread", distance: str = "sampled",
                 value_statuses=VALUE_STATUSES, group: str = QUALITY_GROUP) -> list:
    """The paper's claims checked against a run's records (list of :class:`Claim`): first those
    judged against the paper's comparison set, in the paper's order, then ours among every
    method that ran."""
    hd, md = DISTANCE_COLUMNS[(distance, "abs")]
    metrics = [hd, md, "Q_avg", "Q_min", "monotone_share", "spearman_area_curvature",
               "share_obtuse"]
    records = group_records(run.records, group)
    summary = summarise(records, metrics, value_statuses=value_statuses) if len(records) else None
    inputs = _Inputs(run, records, summary, ours, hd, md, distance)
    methods = list(dict.fromkeys(records["method"])) if len(records) else []  # spec order
    paper_set = comparison_set(methods) or list(PAPER_SET)
    everyone = [m for m in methods if m != ours]
    claims = [
        _distance_claim(inputs, paper_set),
        _quality_claim(inputs, paper_set),
        _monotonicity_claim(inputs, paper_set),
        _obtuse_claim(inputs, adaptive),
        _convergence_claim(run, ours, group, value_statuses),
        _speedup_claim(run, ours, one_thread),
        _fig16_claim(run, ours),
        _runtime_claim(run, ours),
    ]
    field = [dataclasses.replace(c, section=ALL_SECTION, verdict=INFO if c.verdict in
                                 (HOLDS, FAILS) else c.verdict)
             for c in (_distance_claim(inputs, everyone), _quality_claim(inputs, everyone),
                       _monotonicity_claim(inputs, everyone))]
    return claims + field + [_rank_claim(inputs, methods)]


# --- quality claims ------------------------------------------------------------------------------

def _best_share_claim(inputs, rivals, topic, stated, measures, direction, paper_tables,
                      paper_metrics, threshold, also=None) -> Claim:
    """A "csf is best on X % of the meshes" claim: the share of (mesh, measure) pairs of the
    common successful meshes where ours has the best value among the compared, against
    ``threshold`` (the paper's number), with the share the paper's own tables give under the
    same count; ``also``: a second method whose share the paper states too."""
    ours = inputs.ours
    comparison = compare(inputs.records, inputs.summary, ours, rivals) \
        if inputs.summary is not None else None
    if comparison is None or not comparison.rivals:
        why = ("no records in the quality group" if inputs.summary is None else
               f"{ours} has no ok result" if comparison is None else
               f"no rival of {ours} has an ok result ({comparison.left_out()})")
        return Claim(topic, stated, f"No data: {why}.", NO_DATA)
    counts = [(wins(comparison.summary, column, ours, direction), text)
              for column, text in measures]
    w, n = sum(c[0] for c, _ in counts), sum(c[1] for c, _ in counts)
    pw, pn = paper_share(paper_tables, paper_metrics, direction=direction)
    data = data_text(inputs.run, inputs.records, comparison.meshes)
    if not n:
        return Claim(topic, stated, f"No data: no common successful mesh of {ours} and "
                                    f"{', '.join(comparison.rivals)}.", NO_DATA, data=data,
                     details=[comparison.left_out()] if comparison.not_compared else [])
    parts = ", ".join(f"{text} {c[0]}/{c[1]}" for c, text in counts)
    extra = ""
    if also is not None:
        a = [wins(comparison.summary, column, also, direction) for column, _ in measures]
        extra = (f"; {also} best on {_pct(sum(x[0] for x in a), sum(x[1] for x in a))}"
                 if sum(x[1] for x in a) else f"; {also}: no data")
    tables = " and ".join(str(t) for t in paper_tables)
    finding = (f"{ours} best on {_pct(w, n)} model-measure pairs ({parts}) against "
               f"{', '.join(comparison.rivals)}{extra}; threshold {threshold:.0%}, the paper's "
               f"own Tables {tables} give {ours} {_pct(pw, pn)}")
    details = [f"Paper: \"{stated}\".", f"Counted {comparison.over()}."]
    if comparison.not_compared:
        details.append(comparison.left_out().capitalize() + ".")
    for (_, _, winners), text in counts:
        details.append(f"{text}: " + "; ".join(f"{mesh} {', '.join(best)}"
                                               for mesh, best in winners.items()))
    return Claim(topic, stated, finding, HOLDS if w / n >= threshold else FAILS, data=data,
                 details=details)


def _distance_claim(inputs, rivals) -> Claim:
    """Tables 1 and 3: csf best on 70 % of the model-measure pairs of distances."""
    return _best_share_claim(
        inputs, rivals, "geometric consistency",
        "our method obtains smaller Hausdorff and mean distances for 70% test meshes "
        "(Sec. 5.2, Tables 1 and 3)", [(inputs.hd, f"Hd ({inputs.distance})"), (inputs.md, "Md")],
        "lower", (1, 3), ("Hd", "Md"), 0.70)


def _quality_claim(inputs, rivals) -> Claim:
    """Tables 2 and 4: csf best on 53 % of the model-measure pairs of Q, Delaunay-GPU on 22 %."""
    return _best_share_claim(
        inputs, rivals, "mesh quality",
        "our method obtains the best Q(t) values for 53% test meshes, Delaunay-GPU for only 22% "
        "(Sec. 5.2, Tables 2 and 4)", [("Q_avg", "Q_avg"), ("Q_min", "Q_min")],
        "higher", (2, 4), ("Q_avg", "Q_min"), 0.53, also="delaunay-gpu")


def _medians(summary, metric, methods) -> str:
    out = []
    for method in methods:
        values = [v for v in summary.loc[summary["method"] == method, metric] if finite(v)]
        if values:
            out.append(f"{method} {statistics.median(values):.3g}")
    return ", ".join(out)


def _monotonicity_claim(inputs, rivals) -> Claim:
    """Figure 12: better monotonicity of the area-curvature curve."""
    stated = ("the curves generated by our method have better monotonicity, i.e. better "
              "curvature sensitivity (Sec. 5.3, Figure 12)")
    ours = inputs.ours
    comparison = compare(inputs.records, inputs.summary, ours, rivals) \
        if inputs.summary is not None else None
    w, n, winners = (wins(comparison.summary, "monotone_share", ours, "higher")
                     if comparison is not None and comparison.rivals else (0, 0, {}))
    if not n:
        return Claim("curvature sensitivity", stated, f"No data: no common successful mesh "
                     f"with monotone_share of {ours} and a rival.", NO_DATA)
    methods = [ours] + comparison.rivals
    rho = _medians(comparison.summary, "spearman_area_curvature", methods)
    finding = (f"{ours}'s curve the most monotone (share of decreasing consecutive bins) on "
               f"{_pct(w, n)} meshes against {', '.join(comparison.rivals)}; median "
               f"monotone_share: {_medians(comparison.summary, 'monotone_share', methods)}")
    details = [f"Paper: \"{stated}\".", f"Counted {comparison.over()}."]
    if rho:
        details.append(f"Median Spearman rho(area, curvature): {rho}.")
    if comparison.not_compared:
        details.append(comparison.left_out().capitalize() + ".")
    details.append("Most monotone per mesh: " + "; ".join(
        f"{mesh} {', '.join(best)}" for mesh, best in winners.items()))
    return Claim("curvature sensitivity", stated, finding, HOLDS if w > n / 2 else FAILS,
                 data=data_text(inputs.run, inputs.records, comparison.meshes), details=details)


def _both(summary, metric, ours, other) -> list:
    """(ours, other) values of ``metric`` on the meshes where both have one."""
    if summary is None or not len(summary):
        return []
    table = wide(summary, metric)
    if ours not in table.columns or other not in table.columns:
        return []
    both = table[[ours, other]].dropna()
    return list(zip(both[ours].tolist(), both[other].tolist()))


def _obtuse_claim(inputs, adaptive) -> Claim:
    """Figure 13 / abstract: fewer obtuse triangles than the adaptive remeshing, features kept."""
    stated = ("compared with adaptive remeshing [13], our method avoids obtuse triangles as much "
              "as possible and keeps geometric features better (abstract, Figure 13)")
    ours = inputs.ours
    comparison = compare(inputs.records, inputs.summary, ours, [adaptive]) \
        if inputs.summary is not None else None
    summary = comparison.summary if comparison is not None and comparison.rivals else None
    obtuse = _both(summary, "share_obtuse", ours, adaptive)
    dist = _both(summary, inputs.hd, ours, adaptive)
    if not obtuse:
        return Claim("obtuse triangles", stated, f"No data: no common successful mesh of {ours} "
                     f"and {adaptive} (our implementation after [13]).", NO_DATA)
    fewer = sum(a < b for a, b in obtuse)
    closer = sum(a < b for a, b in dist)
    return Claim(
        "obtuse triangles", stated,
        f"{ours} has fewer obtuse faces than {adaptive} on {_pct(fewer, len(obtuse))} meshes "
        f"and a smaller Hd on {_pct(closer, len(dist))}",
        HOLDS if fewer > len(obtuse) / 2 and closer > len(dist) / 2 else FAILS,
        data=data_text(inputs.run, inputs.records, comparison.meshes),
        details=[f"Paper: \"{stated}\".", f"Counted {comparison.over()}; {adaptive} is our "
                 "implementation after [13]."])


# --- csf's own claims and the timing claims ------------------------------------------------------

def _convergence_claim(run, ours, group, value_statuses) -> Claim:
    """Figure 15: mean |ds| < 0.005 after 8 iterations for most models."""
    stated = ("most test models achieve a mean |Δs| < 0.005 after 8 iterations (Sec. 5.4, "
              "Figure 15)")
    data = traces(run, method=ours, group=group, value_statuses=value_statuses)
    if not data:
        return Claim("CSF convergence", stated,
                     f"No data: no {ours} record with a smoothing trace.", NO_DATA)
    reached = {mesh: any(x < PAPER_TRACE_LINE for x in trace[:8])
               for mesh, (_, trace) in data.items()}
    lengths = sorted(len(trace) for _, trace in data.values())
    records = group_records(run.records, group)
    return Claim(
        "CSF convergence", stated,
        f"{ours}'s smoothing trace below {PAPER_TRACE_LINE:g} within 8 iterations on "
        f"{_pct(sum(reached.values()), len(data))} meshes (iterations run: "
        f"{lengths[0]}-{lengths[-1]})", HOLDS if sum(reached.values()) > len(data) / 2 else FAILS,
        data=data_text(run, records, list(data)),
        details=[f"Paper: \"{stated}\".", "Not below within 8: " + (
            ", ".join(m for m, ok in reached.items() if not ok) or "none") + "."])


def _timing_data(run) -> str:
    records = timing_records(run)
    sizes = sorted({int(n) for n in records["mesh_vertices"] if finite(n)}) if len(records) \
        else []
    suites = ", ".join(sorted(set(records["suite"]))) if len(records) else ""
    return (f"on the timing inputs ({suites}: {', '.join(f'{n:,}' for n in sizes)} vertices; "
            "generated, not the paper's models)") if sizes else ""


def _speedup_claim(run, ours, one_thread) -> Claim:
    """Figure 16: parallel acceleration (Ours-P faster than Ours)."""
    stated = ("our method with parallel acceleration (Ours-P) is faster than without (Ours) "
              "(Sec. 5.4, Figure 16)")
    target, points = timing_points(run)
    if ours not in points or one_thread not in points:
        missing = [m for m in (ours, one_thread) if m not in points]
        return Claim("parallel speed-up", stated,
                     f"No data: no timing records inside the window of {', '.join(missing)}.",
                     NO_DATA)
    a = {p[0]: p[1] for p in points[ours]}
    b = {p[0]: p[1] for p in points[one_thread]}
    common = sorted(set(a) & set(b))
    faster = sum(a[s] < b[s] for s in common)
    speedups = [b[s] / a[s] for s in common if a[s] > 0]
    median = statistics.median(speedups) if speedups else float("nan")
    cores = (run.meta or {}).get("environment", {}).get("cores", "?")
    return Claim(
        "parallel speed-up", stated,
        f"at {target:,} output vertices {ours} (all cores) faster than {one_thread} at "
        f"{_pct(faster, len(common))} input sizes, median speed-up {median:.2f}x on {cores} "
        "cores (seconds: the final run alone)",
        HOLDS if common and faster > len(common) / 2 else FAILS, data=_timing_data(run),
        details=[f"Paper: \"{stated}\"."] + [f"{int(s):,} v: {ours} {a[s]:.3g} s, "
                                             f"{one_thread} {b[s]:.3g} s" for s in common])


def _fig16_claim(run, ours) -> Claim:
    """Figure 16: Delaunay-GPU the fastest; ours "a better balance" (times against the paper's
    methods at each input size)."""
    stated = ("The Delaunay-GPU achieves the fastest speed for remeshing tasks ... In contrast, "
              "our method can achieve a better balance (Sec. 5.4, Figure 16)")
    target, points = timing_points(run)
    gpu = "delaunay-gpu"
    if ours not in points:
        return Claim("run time against the paper's methods", stated,
                     f"No data: no timing records of {ours} inside the window.", NO_DATA)
    mine = {p[0]: p[1] for p in points[ours]}
    rivals = [m for m in comparison_set(points) if m != gpu]
    parts, details = [], [f"Paper: \"{stated}\"."]
    for rival in rivals:
        theirs = {p[0]: p[1] for p in points[rival]}
        common = sorted(set(mine) & set(theirs))
        faster = sum(mine[s] < theirs[s] for s in common)
        ratios = [theirs[s] / mine[s] for s in common if mine[s] > 0]
        parts.append(f"faster than {rival} at {faster}/{len(common)} inputs (median "
                     f"{statistics.median(ratios):.2g}x)" if ratios else f"{rival}: no common input")
        details.append(f"{rival}: " + ", ".join(f"{int(s):,} v {theirs[s]:.3g} s vs "
                                                f"{mine[s]:.3g} s" for s in common))
    gpu_text = ("Delaunay-GPU [28]: no data (no implementation runs here), so whether it is the "
                "fastest cannot be checked" if gpu not in points else
                f"{gpu} timed: see details")
    finding = (f"at {target:,} output vertices {ours} " + "; ".join(parts) + f". {gpu_text}"
               if parts else f"no paper method other than Delaunay-GPU timed. {gpu_text}")
    return Claim("run time against the paper's methods", stated, finding,
                 INFO if gpu in points else NO_DATA, data=_timing_data(run), details=details)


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
    ratio_text = (f"; the paper's seconds {statistics.median(ratios):.0f}x ours (median of "
                  f"{len(ratios)} shared cells; other machine and implementation)"
                  if ratios else "; no cell in common with the paper")
    growth = (f"{ours}'s seconds grow with the input size in {grown} of {rows} output rows"
              if rows else "only one input size per output row was timed")
    return Claim("run time", stated, growth + ratio_text,
                 (HOLDS if grown == rows else FAILS) if rows else INFO, data=_timing_data(run),
                 details=[f"Paper: \"{stated}\".", "Seconds: the final run alone, median of "
                          "the repeats (table5.csv has every cell)."])


def _rank_claim(inputs, methods) -> Claim:
    """Ours among every method: its rank by each median over the common successful meshes."""
    stated = "(no claim of the paper: where ours stands among every method that ran)"
    if inputs.summary is None or inputs.ours not in methods:
        return Claim("rank among all methods", stated, "No data: no quality records of ours.",
                     NO_DATA, section=ALL_SECTION)
    columns = (("Q_min", True), ("Q_avg", True), ("Hd", False), ("Md", False))
    table, selection = common_medians(inputs.records, [c for c, _ in columns], methods)
    compared = table[table["compared"]]
    if inputs.ours not in set(compared["method"]) or not selection.cases:
        return Claim("rank among all methods", stated, "No data: no common successful mesh of "
                     "every method that ran.", NO_DATA, section=ALL_SECTION,
                     details=[selection.note()])
    parts = []
    for column, higher in columns:
        values = compared.set_index("method")[column]
        values = values[[finite(v) for v in values]]
        if inputs.ours in values.index:
            rank = int((values > values[inputs.ours]).sum() if higher else
                       (values < values[inputs.ours]).sum()) + 1
            parts.append(f"{column} {rank}/{len(values)}")
    meshes = list(dict.fromkeys(case[1] for case in selection.cases))
    return Claim("rank among all methods", stated,
                 f"{inputs.ours}'s rank by median over the common successful meshes: "
                 + ", ".join(parts) + " (Hd, Md: fractions of the bbox diagonal)", INFO,
                 section=ALL_SECTION, data=data_text(inputs.run, inputs.records, meshes),
                 details=[selection.note()])


# --- rendering -----------------------------------------------------------------------------------

def claim_lines(claims, section: str = PAPER_SECTION) -> list:
    """One plain line per claim of ``section`` (what ``remeshbench run`` prints)."""
    return [f"{c.verdict}: {c.topic}" + (f" ({c.data})" if c.data else "")
            + f": {c.finding.rstrip('.')}"
            for c in claims if c.section == section]


def claims_markdown(claims) -> str:
    """The claims as Markdown (claims.md): one line per claim (verdict, topic, data, the
    numbers), the paper's words and the long lists folded under it; two sections."""
    lines = ["**Which of the paper's claims hold here** (every sentence computed from the "
             "records; counts over the common successful meshes of the compared methods)", ""]
    for section in (PAPER_SECTION, ALL_SECTION):
        part = [c for c in claims if c.section == section]
        if not part:
            continue
        lines += [f"### {SECTION_TITLES[section]}", ""]
        for c in part:
            data = f" · {c.data}" if c.data else ""
            lines.append(f"- **{c.verdict}** · {c.topic}{data}: {c.finding.rstrip('.')}.")
            if c.details:
                lines.append("  <details><summary>details</summary>")
                lines.append("")
                lines += [f"  - {d}" for d in c.details if d]
                lines.append("")
                lines.append("  </details>")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def _verdict_class(verdict: str) -> str:
    return {"holds": "holds", "does not hold": "fails", "no data": "nodata"}.get(verdict, "info")


def claims_html(claims) -> list:
    """The claims section of index.html: one line per claim, details folded."""
    e = lambda text: html.escape(str(text), quote=True)  # noqa: E731
    out = ['<h2 id="claims">Which of the paper\'s claims hold here</h2>',
           "<p>Every sentence computed from the records; counts over the common successful "
           "meshes of the compared methods.</p>"]
    for section in (PAPER_SECTION, ALL_SECTION):
        part = [c for c in claims if c.section == section]
        if not part:
            continue
        out.append(f'<h3 id="claims-{section}">{e(SECTION_TITLES[section])}</h3><ul class="claims">')
        for c in part:
            data = f" <i>{e(c.data)}</i>" if c.data else ""
            folded = (f"<details><summary>details</summary><ul>"
                      + "".join(f"<li>{e(d)}</li>" for d in c.details if d)
                      + "</ul></details>") if c.details else ""
            out.append(f'<li><span class="verdict {_verdict_class(c.verdict)}">{e(c.verdict)}'
                       f"</span> <b>{e(c.topic)}</b>{data}: {e(c.finding.rstrip('.'))}.{folded}</li>")
        out.append("</ul>")
    return out
