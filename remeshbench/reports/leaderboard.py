"""The leaderboard at the top of a report: who is ahead, over meshes every method got through.

Per method of the quality group: its medians over the common successful meshes
(:mod:`remeshbench.bench.summary`: the meshes where every compared method is ``ok``), its ``ok``
count and its failures by status; and one chart, median Q_min against median Hd, one point per
method, with the Pareto front (no other method has both a higher Q_min and a lower Hd) drawn.

Distances are the sampled ``Hd`` / ``Md`` as fractions of each original's bounding-box diagonal
(absolute distances of different models do not share a scale, so their median would mean
nothing); ``seconds`` is the final run alone, not the size search (docs/protocol of issue 17).
"""

from __future__ import annotations

import dataclasses
import html
import math

from ..bench.summary import CommonMeshes, common_medians, failures_text
from .selection import QUALITY_GROUP, group_records

__all__ = ["Leaderboard", "leaderboard", "leaderboard_chart", "leaderboard_html",
           "leaderboard_markdown", "pareto_front", "METRICS"]

#: (column, title, format, higher is better)
METRICS = (("Q_min", "Q_min", ".3f", True), ("Q_avg", "Q_avg", ".3f", True),
           ("Hd", "Hd (diag)", ".2e", False), ("Md", "Md (diag)", ".2e", False),
           ("seconds", "seconds", ".2f", False))


@dataclasses.dataclass
class Leaderboard:
    """``table``: one row per method (:func:`~remeshbench.bench.summary.common_medians`
    columns plus ``front``: on the Pareto front of Q_min vs Hd), best first; ``selection``: the
    common successful meshes."""

    table: object
    selection: CommonMeshes

    def caption(self) -> str:
        return ("Leaderboard: per method, the median over the common successful meshes of the "
                "quality group (" + self.selection.note() + "). Hd and Md: sampled, fractions "
                "of the original's bounding-box diagonal; seconds: the final run alone (not the "
                "size search). ★: on the Pareto front of Q_min (higher is better) against Hd "
                "(lower is better).")


def pareto_front(points) -> list:
    """Indices of the points ``(hd, q_min)`` that no other point beats on both (a lower or
    equal Hd and a higher or equal Q_min, one of them strictly), sorted by Hd."""
    finite = [(i, hd, q) for i, (hd, q) in enumerate(points)
              if math.isfinite(hd) and math.isfinite(q)]
    front = []
    for i, hd, q in finite:
        beaten = any((h2 <= hd and q2 >= q) and (h2 < hd or q2 > q) for _, h2, q2 in finite)
        if not beaten:
            front.append((hd, i))
    return [i for _, i in sorted(front)]


def leaderboard(run, methods=None) -> Leaderboard:
    """The leaderboard of a run's quality group, over ``methods`` (default all)."""
    records = group_records(run.records, QUALITY_GROUP)
    table, selection = common_medians(records, [m for m, *_ in METRICS], methods)
    points = list(zip(table["Hd"].tolist(), table["Q_min"].tolist()))
    front = set(pareto_front(points))
    table["front"] = [i in front for i in range(len(table))]
    # front first (by Hd), then the compared by Q_min, then the methods not compared
    table["_order"] = [(0 if f else 1 if c else 2, hd if f else -q if q == q else math.inf)
                       for f, c, hd, q in zip(table["front"], table["compared"], table["Hd"],
                                              table["Q_min"])]
    table = table.sort_values("_order", kind="stable").drop(columns="_order")
    return Leaderboard(table.reset_index(drop=True), selection)


def leaderboard_chart(board: Leaderboard, styles):
    """Median Q_min against median Hd, one point per compared method, the Pareto front as a
    line (matplotlib Figure)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 5.6), dpi=100, layout="constrained")
    ax = fig.add_subplot()
    rows = board.table[board.table["compared"].astype(bool)]
    front = rows[rows["front"].astype(bool)].sort_values("Hd")
    if len(front):
        ax.step(front["Hd"], front["Q_min"], where="post", color="0.35", lw=1.2, ls="--",
                label="Pareto front", zorder=1)
    for r in rows.itertuples(index=False):
        if not (math.isfinite(r.Hd) and math.isfinite(r.Q_min)):
            continue
        style = styles[r.method]
        ax.scatter([r.Hd], [r.Q_min], s=95 if style.strong else 40, color=style.color,
                   edgecolor="black" if style.strong else "none", zorder=style.zorder + 1,
                   label=r.method + (" ★" if r.front else ""))
        if style.strong or r.front:  # the others by colour in the legend: twenty names collide
            ax.annotate(r.method, (r.Hd, r.Q_min), xytext=(5, 4), textcoords="offset points",
                        fontsize=8.5 if style.strong else 7.5,
                        fontweight="bold" if style.strong else "normal", color="0.1")
    if len(rows) and (rows["Hd"] > 0).all():
        ax.set_xscale("log")
    ax.set_xlabel("median Hd (sampled, fraction of the bbox diagonal; lower is better)")
    ax.set_ylabel("median Q_min (higher is better)")
    ax.grid(alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    order = [labels.index("Pareto front")] if "Pareto front" in labels else []
    order += [i for i, lab in enumerate(labels) if lab != "Pareto front"
              and styles[lab.rstrip(" ★")].strong]
    order += [i for i in range(len(labels)) if i not in order]
    fig.legend([handles[i] for i in order], [labels[i] for i in order], fontsize=7,
               loc="outside right upper")
    sel = board.selection
    ax.set_title(f"Who is ahead: median Q_min vs median Hd over the {len(sel.cases)} of "
                 f"{sel.total} meshes\nwhere all {len(sel.methods)} compared methods are ok",
                 fontsize=10)
    return fig


def _cells(row):
    out = []
    for column, _, fmt, _ in METRICS:
        value = getattr(row, column)
        out.append("-" if not (isinstance(value, float) and math.isfinite(value))
                   else format(value, fmt))
    return out


def leaderboard_markdown(board: Leaderboard) -> str:
    """The leaderboard as a Markdown table with its caption."""
    header = ["method", "★"] + [t for _, t, _, _ in METRICS] + ["ok", "failures"]
    lines = [f"**{board.caption()}**", "", "| " + " | ".join(header) + " |",
             "|---|:-:|" + "---:|" * len(METRICS) + "---:|---|"]
    for r in board.table.itertuples(index=False):
        lines.append("| " + " | ".join([r.method, "★" if r.front else ""] + _cells(r)
                                       + [f"{r.ok}/{r.cases}", failures_text(r.failures)])
                     + " |")
    return "\n".join(lines) + "\n"


def leaderboard_html(board: Leaderboard, styles) -> str:
    """The leaderboard as an HTML table: a colour swatch per method, ours and the paper's
    methods in bold, the best value of each column in bold."""
    e = lambda text: html.escape(str(text), quote=True)  # noqa: E731
    best = {}
    compared = board.table[board.table["compared"].astype(bool)]
    for column, _, _, higher in METRICS:
        values = [v for v in compared[column] if isinstance(v, float) and math.isfinite(v)]
        if values:
            best[column] = max(values) if higher else min(values)
    head = "".join(f"<th>{e(t)}</th>" for _, t, _, _ in METRICS)
    out = [f'<p class="tcap">{e(board.caption())}</p>', '<div class="wide">',
           '<table class="rb" id="leaderboard-table"><thead><tr><th class="label">method</th>'
           f'<th>★</th>{head}<th>ok</th><th class="label">failures</th></tr></thead><tbody>']
    for r in board.table.itertuples(index=False):
        style = styles[r.method]
        name = f"<b>{e(r.method)}</b>" if style.strong else e(r.method)
        cells = []
        for (column, _, _, _), text in zip(METRICS, _cells(r)):
            value = getattr(r, column)
            cells.append(f"<td><strong>{text}</strong></td>" if r.compared and
                         best.get(column) == value else f"<td>{text}</td>")
        klass = ' class="ours"' if r.method.startswith("csf") else ""
        failed = failures_text(r.failures)
        out.append(f'<tr{klass}><td class="label"><span class="swatch" style="background:'
                   f'{style.color}"></span>{name}</td><td>{"★" if r.front else ""}</td>'
                   + "".join(cells) + f"<td>{r.ok}/{r.cases}</td>"
                   f'<td class="label{" bad" if failed != "-" else ""}">{e(failed)}</td></tr>')
    out.append("</tbody></table></div>")
    return "\n".join(out)
