"""The paper's Tables 1-5 (and Figure 16's numbers) from a run's records, with the paper's own
values beside ours, rendered to Markdown, LaTeX and CSV (HTML: :mod:`.html`).

A table is built once as a :class:`~.table_model.Table` (:mod:`.quality_tables` for Tables 1-4,
:mod:`.timing_tables` for Table 5 and Figure 16's numbers) and rendered here. Layout, bold,
``Nan``, footnote and caption rules: docs/reports.md.
"""

from __future__ import annotations

from .quality_tables import DISTANCE_COLUMNS, LAYOUTS, QUALITY_TABLES, WIDE_MAX_METHODS, quality_table
from .table_model import Cell, Row, Table
from .timing_tables import fig16_table, table5

__all__ = ["Cell", "Row", "Table", "DISTANCE_COLUMNS", "QUALITY_TABLES", "WIDE_MAX_METHODS",
           "LAYOUTS", "quality_table", "table5", "fig16_table", "all_tables", "decorate",
           "to_markdown", "to_latex", "to_csv", "header_cells"]


def all_tables(run, *, distance: str = "sampled", units: str = "abs", layout: str = "auto",
               statistic: str = "median") -> list:
    """Tables 1-5, Figure 16's numbers (``table_fig16``), then Tables 1 and 3 in the other
    distance convention (``table1_vertex`` or ``table1_sampled``)."""
    other = "vertex" if distance == "sampled" else "sampled"
    tables = [quality_table(run, n, distance=distance, units=units, layout=layout)
              for n in (1, 2, 3, 4)]
    tables.append(table5(run, statistic=statistic))
    tables.append(fig16_table(run, statistic=statistic))
    tables += [quality_table(run, n, distance=other, units=units, name=f"table{n}_{other}",
                             layout=layout) for n in (1, 3)]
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


def header_cells(table: Table) -> list:
    """One header text per column for a one-row header: the label columns, then ``group
    sub`` per sub-column (the group alone when it has one sub-column of its own name)."""
    return ([table.row_header] + list(table.lead_headers)
            + [f"{g} {s}" if len(subs) > 1 or s != g else g
               for g, subs in table.groups for s in subs])


def to_markdown(table: Table) -> str:
    """The table as GitHub Markdown: caption and its protocol sentences, one header row
    (``group sub``), paper rows in italics, then notes, the models (the paper's or stand-ins,
    with their cards) and footnotes."""
    header = header_cells(table)
    lines = [f"**{table.title}**", ""]
    if table.protocol:
        lines += [" ".join(table.protocol), ""]
    lines.append("| " + " | ".join(_md_escape(h) for h in header) + " |")
    lines.append("|---|" + "---|" * len(table.lead_headers)
                 + "---:|" * (len(header) - 1 - len(table.lead_headers)))
    for row in table.rows:
        label = f"*{_md_escape(row.label)}*" if row.kind == "paper" else _md_escape(row.label)
        lead = [_md_escape(x) for x in row.lead]
        lines.append("| " + " | ".join([label] + lead + [_md_cell(c) for c in row.cells]) + " |")
    lines.append("")
    for note in table.notes:
        lines.append(f"- {note}")
    if table.models:
        lines.append("- Models (the paper's, or stand-ins with their cards):")
        lines += [f"  - {_md_escape(m)}" for m in table.models]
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
    """The table as a LaTeX ``table`` float (needs ``\\usepackage{booktabs}``): the caption with
    its protocol sentences, grouped header with ``\\multicolumn``/``\\cmidrule``, paper rows in
    italics, notes, models and footnotes below."""
    widths = [len(subs) for _, subs in table.groups]
    lead = len(table.lead_headers)
    spec = "l" * (1 + lead) + "".join(" " + "r" * w for w in widths)
    caption = " ".join([table.title] + list(table.protocol))
    out = ["% remeshbench report; needs \\usepackage{booktabs}", r"\begin{table}[t]",
           r"\centering", r"\footnotesize", rf"\caption{{{_tex(caption)}}}",
           rf"\label{{tab:remeshbench-{table.name}}}", rf"\begin{{tabular}}{{{spec}}}",
           r"\toprule"]
    out.append(" & ".join([""] * (1 + lead) + [rf"\multicolumn{{{w}}}{{c}}{{{_tex(g)}}}"
                                               for (g, _), w in zip(table.groups, widths)])
               + r" \\")
    rules, col = [], 2 + lead
    for w in widths:
        rules.append(rf"\cmidrule(lr){{{col}-{col + w - 1}}}")
        col += w
    out.append(" ".join(rules))
    out.append(" & ".join([_tex(table.row_header)] + [_tex(h) for h in table.lead_headers]
                          + [_tex(s) for _, subs in table.groups for s in subs]) + r" \\")
    out.append(r"\midrule")
    for row in table.rows:
        label = rf"\textit{{{_tex(row.label)}}}" if row.kind == "paper" else _tex(row.label)
        out.append(" & ".join([label] + [_tex(x) for x in row.lead]
                              + [_tex_cell(c) for c in row.cells]) + r" \\")
    out.append(r"\bottomrule")
    out.append(r"\end{tabular}")
    if table.notes or table.footnotes or table.models:
        out.append(r"\par\smallskip\raggedright")
        for note in table.notes:
            out.append(_tex(note) + r"\\")
        for line in table.models:
            out.append(_tex(line) + r"\\")
        for mark, text in table.footnotes:
            out.append(rf"$^{{\mathrm{{{mark}}}}}$ {_tex(text)}\\")
    out.append(r"\end{table}")
    return "\n".join(out) + "\n"


def to_csv(table: Table) -> str:
    """Every cell of the table as one line (long format, full precision): ours and the
    paper's values, status, note and whether the cell is bold in the rendered table."""
    return table.long.to_csv(index=False)
