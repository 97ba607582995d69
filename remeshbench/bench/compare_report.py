"""What ``remeshbench compare`` prints: one summary line for a CI log, Markdown for a pull
request (verdict, thresholds, one row per method, the tasks that changed), JSON and HTML."""

from __future__ import annotations

import dataclasses
import html
import json
import math

from .._json import jsonable
from ..results import TIMES
from .compare import MARKS, Comparison
from .compare_stats import ALPHA, MIN_REPEATS

__all__ = ["summary_line", "thresholds_text", "render_markdown", "render_json", "render_html"]

#: The counts a summary line always shows, in this order (the others only when non-zero).
_ALWAYS = ("worse", "missing", "newly failing", "unchanged")


def summary_line(comparison: Comparison) -> str:
    """``3 worse, 1 missing, 0 newly failing, 40 unchanged; 1 better; 2 changed pairs (...)``:
    the one line a CI log shows (after the verdict)."""
    if comparison.fatal:
        return comparison.fatal
    counts = comparison.counts()
    parts = [", ".join(f"{counts[m]} {m}" for m in _ALWAYS)]
    others = [f"{counts[m]} {m}" for m in MARKS if m not in _ALWAYS and counts[m]]
    if others:
        parts.append(", ".join(others))
    changed = sum(1 for e in comparison.entries if e.changed)
    if changed:
        parts.append(f"{changed} changed pair{'s' if changed != 1 else ''} (version, parameters, "
                     "input or seed)")
    parts += comparison.problems
    return "; ".join(parts)


def thresholds_text(comparison: Comparison, limit: int = 6) -> str:
    """The thresholds used, grouped by value: ``Q_min 0.01; Q_avg 0.002; 5%: Hd, Md, ...``."""
    groups: dict[str, list[str]] = {}
    for metric, text in comparison.thresholds.items():
        if metric not in TIMES:
            groups.setdefault(text, []).append(metric)
    parts = []
    for text, names in groups.items():
        shown = ", ".join(names[:limit]) + (f" +{len(names) - limit} more" if len(names) > limit
                                            else "")
        parts.append(f"{shown} {text}" if len(names) == 1 else f"{text}: {shown}")
    times = [m for m in comparison.thresholds if m in TIMES]
    if times:
        factors = {comparison.thresholds[m] for m in times}
        parts.append(f"times ({', '.join(times)}): factor beyond {'/'.join(sorted(factors))}, "
                     f"one-sided Mann-Whitney p <= {ALPHA:g} and a 95% interval excluding 1, "
                     f">= {MIN_REPEATS} repeats a side (else 'noisy', not judged)")
    return "; ".join(parts)


def _run_line(side: str, d: dict) -> str:
    commit = d["commit"] + ("+dirty" if d.get("dirty") else "") if d["commit"] else "?"
    return f"{side}: `{d['path']}` (remeshbench {d['version'] or '?'} @ {commit}, {d['date'] or '?'})"


def _method_rows(comparison: Comparison):
    headline = list(comparison.methods[0]["mean_diff"]) if comparison.methods else []
    marks = ("newly failing", "missing", "worse", "at the limit", "fixed", "better", "skipped")
    header = ["method", "tasks", *marks, "time (geomean ratio)"] + [f"mean d{m}"
                                                                    for m in headline]
    rows = []
    for agg in comparison.methods:
        ratio = agg["time_ratio_geomean"]
        rows.append([agg["method"], str(agg["tasks"])] + [str(agg[m]) for m in marks] + [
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
        if e.mark == "unchanged" and not e.changed:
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
    unchanged = [e for e in comparison.entries if e.mark == "unchanged" and not e.changed]
    noisy = sum(any(c.mark == "noisy" for c in e.changes) for e in unchanged)
    return f"{len(unchanged)} unchanged task(s) not shown" + (
        f" ({noisy} with a time difference inside the noise, not judged)." if noisy else ".")


def _head(comparison: Comparison) -> list[str]:
    head = [_run_line("base", comparison.base), _run_line("new", comparison.new)]
    mode = "strict (every metric column bit for bit)" if comparison.strict else \
        "declared noise, `remeshbench compare --help`"
    head.append(f"thresholds ({mode}): {thresholds_text(comparison)}")
    if comparison.allow_missing:
        head.append("missing and new tasks allowed (--allow-missing)")
    return head


def render_markdown(comparison: Comparison) -> str:
    """Short Markdown for a pull request: summary, per-method table, changed tasks only."""
    lines = [f"**remeshbench compare: {comparison.verdict}** -- {summary_line(comparison)}", "",
             "  \n".join(_head(comparison))]  # Markdown line breaks: one paragraph, one line each
    notes = ([f"**problem:** {p}" for p in comparison.problems]
             + [f"**warning:** {w}" for w in comparison.warnings])
    if comparison.fatal:
        notes.insert(0, f"**could not compare:** {comparison.fatal}")
    if notes:
        lines += ["", "  \n".join(notes)]
    if comparison.fatal:
        return "\n".join(lines) + "\n"
    lines += [""] + _md_table(*_method_rows(comparison))
    header, rows = _change_rows(comparison)
    if rows:
        lines += [""] + _md_table(header, rows)
    lines += ["", _unchanged_line(comparison)]
    return "\n".join(lines) + "\n"


def render_json(comparison: Comparison) -> str:
    document = {"schema": "remeshbench.compare/2", "verdict": comparison.verdict,
                "failed": comparison.failed, "exit_code": comparison.exit_code,
                "summary": summary_line(comparison), "counts": comparison.counts(),
                "base": comparison.base, "new": comparison.new,
                "thresholds": comparison.thresholds, "strict": comparison.strict,
                "allow_missing": comparison.allow_missing, "problems": comparison.problems,
                "fatal": comparison.fatal, "warnings": comparison.warnings,
                "methods": comparison.methods,
                "entries": [dataclasses.asdict(e) for e in comparison.entries]}
    return json.dumps(jsonable(document, nan_to_none=True), indent=1)


def render_html(comparison: Comparison) -> str:
    def table(header, rows):
        head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>"
                       for row in rows)
        return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"

    parts = [f"<h1>remeshbench compare: {html.escape(comparison.verdict)}</h1>",
             f"<p>{html.escape(summary_line(comparison))}</p>",
             "<p>" + "<br>".join(html.escape(line) for line in _head(comparison)) + "</p>"]
    parts += [f"<p><b>problem:</b> {html.escape(p)}</p>" for p in comparison.problems]
    parts += [f"<p><b>warning:</b> {html.escape(w)}</p>" for w in comparison.warnings]
    if not comparison.fatal:
        parts.append(table(*_method_rows(comparison)))
        header, rows = _change_rows(comparison)
        if rows:
            parts.append(table(header, rows))
        parts.append(f"<p>{html.escape(_unchanged_line(comparison))}</p>")
    style = "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px}"
    return ("<!doctype html><html><head><meta charset='utf-8'><title>remeshbench compare</title>"
            f"<style>{style}</style></head><body>{''.join(parts)}</body></html>\n")
