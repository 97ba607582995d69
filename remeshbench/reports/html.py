"""``index.html``: one page with the leaderboard, every table and figure of the report, the
gallery, the claims, the failures and the environment of the run. Charts are embedded; pictures
of meshes are files next to the page (``fig9.png``, ``pictures/...``), so it reads from disk
without a server and loads nothing from elsewhere."""

from __future__ import annotations

import base64
import html
import json
from collections import Counter

from ..results import Status
from .gallery import GALLERY_STYLE, gallery_html
from .leaderboard import leaderboard_html
from .selection import VALUE_STATUSES, short_error, standin_suites
from .tables import decorate

__all__ = ["table_html", "render_index"]

_STYLE = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:1.5em auto;max-width:1400px;
padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.5em}
h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table.rb{border-collapse:collapse;font-size:.82em;margin:.6em 0}
p.tcap{font-weight:600;margin:1.2em 0 .2em 0;font-size:.9em}
table.rb th,table.rb td{border:1px solid #ccc;padding:.2em .45em;text-align:right;
white-space:nowrap}
table.rb th{background:#f0f0f0}table.rb td.label,table.rb th.label{text-align:left}
table.rb tr.paper td{background:#f7f7fb;font-style:italic;color:#444}
td.notrun{color:#999}td.nan{color:#b00}
ul.notes{font-size:.8em;color:#333;margin:.2em 0 1em 0}
.wide{overflow-x:auto}
.banner{background:#fff3cd;border:1px solid #e0c060;padding:.5em .8em;margin:.8em 0}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.85em;color:#333}
.verdict{font-weight:600;padding:0 .3em;border-radius:3px}
.holds{background:#d4edda}.fails{background:#f8d7da}.nodata{background:#e2e3e5}
.info{background:#d1ecf1}
pre{background:#f6f6f6;padding:.6em;overflow-x:auto;font-size:.8em}
""" + GALLERY_STYLE

_FIGURE_CAPTIONS = {
    "fig12": ("Figure 12. Curve-based charts of remeshing results. X axis: curvature values "
              "computed by Equation 1; Y axis: triangle area (normalised to [0, 1] per output "
              "mesh), mean per equal-count curvature bin. The pooled panel averages the bins by "
              "curvature quantile over all meshes."),
    "fig13_histograms": ("Figure 13 (histograms). Interior-angle distributions of adaptive "
                         "remeshing [13] (adaptive-dunyach) and our method (csf): share of "
                         "angles per 5-degree bin, pooled and per mesh."),
    "leaderboard": ("Who is ahead: each method's median Q_min against its median Hd (fraction "
                    "of the bbox diagonal) over the common successful meshes, the Pareto front "
                    "dashed; thick markers: ours and the paper's methods."),
    "fig15": ("Figure 15. Convergence curves of the smooth processing for generating the CSF: "
              "mean |Δs| per iteration (info['field']['trace'] of csf), with the paper's 0.005 "
              "line."),
    "fig16": ("Figure 16. Run time against the number of input points (1k) per method: "
              "Ours-P = csf with all cores, Ours = csf-1thread."),
}


def _e(text) -> str:
    return html.escape(str(text), quote=True)


def table_html(table, *, max_rows: int = 200) -> str:
    """A :class:`~remeshbench.reports.tables.Table` as an HTML ``<table>`` with a two-row
    grouped header, the paper's rows styled apart, notes and footnotes below."""
    # the caption sits above the table, not in <caption>, which would wrap to the table's width
    out = [f'<p class="tcap">{_e(table.title)}</p>', '<div class="wide">',
           f'<table class="rb" id="{_e(table.name)}">', "<thead><tr>",
           f'<th class="label" rowspan="2">{_e(table.row_header)}</th>']
    for group, subs in table.groups:
        out.append(f'<th colspan="{len(subs)}">{_e(group)}</th>')
    out.append("</tr><tr>")
    for _, subs in table.groups:
        out.extend(f"<th>{_e(s)}</th>" for s in subs)
    out.append("</tr></thead><tbody>")
    for row in table.rows[:max_rows]:
        cls = ' class="paper"' if row.kind == "paper" else ""
        out.append(f'<tr{cls}><td class="label">{_e(row.label)}</td>')
        for cell in row.cells:
            text = decorate(cell, _e, "<strong>{}</strong>", "<sup>{}</sup>")
            klass = {"not run": ' class="notrun"', Status.UNAVAILABLE.value: ' class="notrun"',
                     "Nan": ' class="nan"'}.get(cell.text, "")
            out.append(f"<td{klass}>{text}</td>")
        out.append("</tr>")
    out.append("</tbody></table></div>")
    notes = list(table.notes)
    if len(table.rows) > max_rows:
        notes.insert(0, f"Only the first {max_rows} of {len(table.rows)} rows are shown here; "
                        f"{table.name}.md / .csv have them all.")
    out.append('<ul class="notes">')
    out.extend(f"<li>{_e(n)}</li>" for n in notes)
    out.extend(f"<li><sup>{_e(m)}</sup> {_e(t)}</li>" for m, t in table.footnotes)
    out.append("</ul>")
    return "\n".join(out)


def _img(png_bytes: bytes, alt: str) -> str:
    data = base64.b64encode(png_bytes).decode("ascii")
    return f'<img alt="{_e(alt)}" src="data:image/png;base64,{data}">'


def _verdict_class(verdict: str) -> str:
    return {"holds": "holds", "does not hold": "fails", "no data": "nodata"}.get(verdict, "info")


def _kv_table(mapping: dict, caption: str) -> str:
    rows = []
    for key, value in mapping.items():
        if isinstance(value, (dict, list)):
            value = json.dumps(value, sort_keys=True, default=str)
            if len(value) > 400:
                value = value[:399] + "…"
        rows.append(f'<tr><td class="label">{_e(key)}</td><td class="label">{_e(value)}</td></tr>')
    return (f'<p class="tcap">{_e(caption)}</p><table class="rb"><tbody>' + "".join(rows)
            + "</tbody></table>")


def _failures(run, value_statuses) -> str:
    records = run.records
    bad = records[records["status"] != Status.OK] if len(records) else records
    parts = []
    if len(bad):
        counts = Counter(bad["status"])
        parts.append("<p>" + _e(", ".join(f"{n} {s}" for s, n in counts.most_common()))
                     + f" of {len(records)} records.</p>")
        rows = ["<tr><th class=\"label\">group</th><th class=\"label\">mesh</th>"
                "<th class=\"label\">method</th><th class=\"label\">status</th>"
                "<th class=\"label\">error</th></tr>"]
        for r in bad.head(500).itertuples(index=False):
            shown = "shown" if r.status in value_statuses else "Nan in tables"
            rows.append(f'<tr><td class="label">{_e(r.group)}</td><td class="label">{_e(r.mesh)}'
                        f'</td><td class="label">{_e(r.method)}</td><td class="label">'
                        f'{_e(r.status)} ({shown})</td><td class="label">'
                        f"{_e(short_error(r.error, 300))}</td></tr>")
        parts.append('<div class="wide"><table class="rb" id="failures"><tbody>' + "".join(rows)
                     + "</tbody></table></div>")
        if len(bad) > 500:
            parts.append(f"<p>First 500 of {len(bad)} shown; records.csv has all.</p>")
    else:
        parts.append(f"<p>No failed task: all {len(records)} records have status ok.</p>")
    mesh_failures = (run.meta or {}).get("mesh_failures") or []
    if mesh_failures:
        parts.append("<p>Meshes that could not be loaded:</p><ul>" + "".join(
            f"<li>{_e(f.get('id', '?'))}: {_e(f.get('reason', '?'))}</li>" for f in mesh_failures)
            + "</ul>")
    return "\n".join(parts)


def _page_head(run, records, meta, spec) -> list[str]:
    """The page's head, title, run summary, stand-in banner and section links."""
    name = spec.get("name") or spec.get("preset") or getattr(run.path, "name", str(run.path))
    meshes = meta.get("meshes") or {}
    standins = standin_suites(records, meshes, meta.get("suites")) if len(records) else []
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>remeshbench report: {_e(name)}</title>", f"<style>{_STYLE}</style>",
           "</head><body>", f"<h1>remeshbench report: {_e(name)}</h1>"]
    groups = Counter(records["group"]) if len(records) else Counter()
    out.append(f"<p>{len(records)} records ("
               + _e(", ".join(f"{g or 'no group'}: {n}" for g, n in groups.items()) or "none")
               + f"), {len(meshes)} meshes; started {_e(meta.get('started', '?'))}, finished "
               f"{_e(meta.get('finished') or 'not finished')}. Every number below is read from "
               "records.csv of this run or, where marked 'paper', from the paper's tables.</p>")
    if standins:
        out.append(f'<div class="banner">Computed on stand-ins: suite(s) {_e(", ".join(standins))} '
                   "stand in for the paper's data sets; tables say so in their notes.</div>")
    sections = [("leaderboard", "Leaderboard"), ("claims", "Claims"), ("tables", "Tables"),
                ("gallery", "Gallery"), ("figures", "Figures"), ("failures", "Failures"),
                ("environment", "Environment")]
    out.append("<p>" + " · ".join(f'<a href="#{a}">{t}</a>' for a, t in sections) + "</p>")
    return out


def _claims_section(claims) -> list[str]:
    out = ['<h2 id="claims">Which of the paper\'s claims hold here</h2><ul>']
    for claim in claims:
        out.append(f'<li><span class="verdict {_verdict_class(claim.verdict)}">'
                   f"{_e(claim.verdict)}</span> <b>{_e(claim.topic)}</b>. Paper: "
                   f"“{_e(claim.paper)}”. Here: {_e(claim.finding)}</li>")
    out.append("</ul>")
    return out


def _tables_section(tables) -> list[str]:
    out = ['<h2 id="tables">Tables</h2>']
    main = [t for t in tables if t.name == f"table{t.number}"]
    extra = [t for t in tables if t.name != f"table{t.number}"]
    for table in main:
        out.append(table_html(table))
    for table in extra:
        out.append(f"<details><summary>{_e(table.name)}: {_e(table.title)} (other distance "
                   f"convention)</summary>{table_html(table)}</details>")
    return out


def _figures_section(figures_png: dict, mesh_figures) -> list[str]:
    out = ['<h2 id="figures">Figures</h2>']
    for figure in mesh_figures:
        files = ", ".join(p.name for p in figure.files)
        note = f" ({_e(figure.note)})" if figure.note else ""
        out.append(f'<figure id="{_e(figure.name)}"><a href="{_e(files.split(", ")[0])}">'
                   f'<img alt="{_e(figure.name)}" src="{_e(files.split(", ")[0])}"></a>'
                   f"<figcaption>{_e(figure.caption)}{note} Files: {_e(files)}."
                   "</figcaption></figure>")
    for key, png in figures_png.items():
        if key == "leaderboard":
            continue
        caption = _FIGURE_CAPTIONS.get(key, key)
        out.append(f'<figure id="{_e(key)}">{_img(png, caption)}<figcaption>{_e(caption)} '
                   f"Files: {_e(key)}.png, {_e(key)}.svg.</figcaption></figure>")
    return out


def _environment_section(meta, env, spec) -> list[str]:
    out = ['<h2 id="environment">Environment</h2>']
    flat = {k: v for k, v in env.items() if k != "packages"}
    out.append(_kv_table(flat, "run.json environment"))
    packages = env.get("packages") or {}
    if packages:
        out.append(_kv_table(packages, "package versions"))
    if spec:
        out.append("<p>Run specification (run.json spec):</p><pre>"
                   + _e(json.dumps(spec, indent=1, sort_keys=True, default=str)) + "</pre>")
    notes = meta.get("notes")
    if notes:
        out.append("<p>Notes of the run:</p><ul>" + "".join(
            f"<li>{_e(n)}</li>" for n in (notes if isinstance(notes, list) else [notes]))
            + "</ul>")
    return out


def render_index(run, tables, figures_png: dict, claims, *, value_statuses=VALUE_STATUSES,
                 leaderboard=None, styles=None, pictures=None, mesh_figures=()) -> str:
    """The whole page as one string.

    Parameters
    ----------
    run : results.RunData
    tables : list of Table
    figures_png : dict
        ``{"fig12": png bytes, ...}``: the charts, embedded as base64 data URIs.
    claims : list of claims.Claim
    leaderboard : leaderboard.Leaderboard, optional
        Shown at the top with the ``leaderboard`` chart of ``figures_png``.
    styles : styles.MethodStyles, optional
    pictures : pictures.PictureSet, optional
        The gallery (a section per model).
    mesh_figures : list of mesh_figures.MeshFigure
        Linked (files next to the page), with their captions.
    """
    meta = run.meta or {}
    env = meta.get("environment") or {}
    spec = meta.get("spec") if isinstance(meta.get("spec"), dict) else {}
    out = _page_head(run, run.records, meta, spec)
    if leaderboard is not None and styles is not None:
        out.append('<h2 id="leaderboard">Leaderboard</h2>')
        out.append(leaderboard_html(leaderboard, styles))
        if "leaderboard" in figures_png:
            out.append(f'<figure id="leaderboard-chart">{_img(figures_png["leaderboard"], "")}'
                       f"<figcaption>{_e(_FIGURE_CAPTIONS['leaderboard'])} Files: "
                       "leaderboard.png, leaderboard.svg.</figcaption></figure>")
    out += _claims_section(claims)
    out += _tables_section(tables)
    out.append('<h2 id="gallery">Gallery</h2>')
    if pictures is not None and styles is not None:
        out.append(gallery_html(pictures, tables, styles))
    else:
        out.append("<p>No gallery in this report.</p>")
    out += _figures_section(figures_png, mesh_figures)
    out.append('<h2 id="failures">Failures</h2>')
    out.append(_failures(run, value_statuses))
    out += _environment_section(meta, env, spec)
    out.append("</body></html>")
    return "\n".join(out) + "\n"
