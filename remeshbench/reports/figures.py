"""The paper's Figures 12, 13, 15 and 16 from a run's records (matplotlib, headless).

Figures are drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas, never through
pyplot, so nothing depends on (or changes) a display or a global backend. A figure without data
is still written, saying what is missing, so the report's file set is always the same.

Sources (docs/reports.md):

- Figure 12: ``details["curvature_curve"]`` of the quality records (equal-count curvature bins of
  Eq. 1 on the original; mean output-face area normalised to [0, 1] per bin);
- Figure 13: ``details["angle_histogram"]`` (share of interior angles per 5-degree bin);
- Figure 15: ``info["field"]["trace"]`` of csf's quality records (mean |Δs| per iteration);
- Figure 16: ``seconds`` of the timing records against the input's vertex count.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..results import Status
from .paper_values import method_header, timing_header
from .selection import (QUALITY_GROUP, VALUE_STATUSES, finite, group_records, method_order,
                        suite_family, timing_records)
from .styles import method_styles
from .timing_tables import DELAUNAY_GPU_REMARK, FIG16_OUTPUT, closest_target

__all__ = ["figure12", "figure13", "figure15", "figure16", "all_figures", "save_figure", "plural",
           "PAPER_TRACE_LINE", "method_colors"]

#: Figure 15's reference: the paper's "most test models achieve mean |Δs| < 0.005 after 8
#: iterations".
PAPER_TRACE_LINE = 0.005



def plural(count: int, noun: str = "mesh") -> str:
    """``"1 mesh"``, ``"3 meshes"``."""
    return f"{count} {noun}{'' if count == 1 else ('es' if noun.endswith('sh') else 's')}"


def method_colors(methods) -> dict:
    """A stable colour per method label (:mod:`.styles`; the same in every figure)."""
    return method_styles(methods).colors()


def _figure(width, height):
    # start-up cost (matplotlib, ~0.5 s): imported when a figure is drawn, not by every user of
    # the reports package (the tables, `remeshbench methods`)
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def _placeholder(title: str, message: str):
    fig = _figure(6.4, 2.4)
    ax = fig.add_subplot()
    ax.set_axis_off()
    ax.set_title(title, fontsize=11)
    ax.text(0.5, 0.5, message, ha="center", va="center", fontsize=10, wrap=True,
            transform=ax.transAxes)
    return fig


def _grid(n_panels: int, ncols: int = 4, size=(3.0, 2.5)):
    ncols = max(1, min(ncols, n_panels))
    nrows = math.ceil(n_panels / ncols)
    fig = _figure(size[0] * ncols, size[1] * nrows + 0.6)
    axes = [fig.add_subplot(nrows, ncols, i + 1) for i in range(n_panels)]
    return fig, axes


def _valid(records, value_statuses):
    return records[records["status"].isin(value_statuses)] if len(records) else records


def _detail(record_details, key):
    value = (record_details or {}).get(key) if isinstance(record_details, dict) else None
    return value if isinstance(value, dict) else None


def _per_mesh(records, key, methods, max_meshes):
    """{mesh: {method: detail dict}} of the first record with that detail, meshes in order."""
    data: dict = {}
    for mesh, method, details in zip(records["mesh"].tolist(), records["method"].tolist(),
                                     records["details"].tolist()):
        if methods is not None and method not in methods:
            continue
        detail = _detail(details, key)
        if detail is None:
            continue
        data.setdefault(mesh, {}).setdefault(method, detail)
    meshes = list(data)
    return data, meshes[:max_meshes], len(meshes)


def figure12(run, *, group: str = QUALITY_GROUP, value_statuses=VALUE_STATUSES,
             max_meshes: int = 11, methods=None, styles=None):
    """Figure 12: normalised triangle area against the Eq. 1 curvature, one curve per method,
    a pooled panel first, then one panel per mesh (at most ``max_meshes``). Ours and the
    paper's methods are drawn strong, the others thin (``styles``: :mod:`.styles`)."""
    records = _valid(group_records(run.records, group), value_statuses)
    data, meshes, total = _per_mesh(records, "curvature_curve", methods, max_meshes)
    title = "Figure 12: normalised triangle area vs curvature (Eq. 1)"
    if not data:
        return _placeholder(title, f"No curvature curves: no record of group '{group}' with "
                                   "details['curvature_curve'] and a value status.")
    styles = styles if styles is not None else method_styles(
        method_order([m for per in data.values() for m in per]))
    labels = styles.order(method_order([m for per in data.values() for m in per]))
    fig, axes = _grid(len(meshes) + 1)
    pooled = axes[0]
    for method in labels:
        style = styles[method]
        curves = [np.asarray(per[method]["area_mean"], float) for per in data.values()
                  if method in per]
        length = min(len(c) for c in curves)
        mean = np.nanmean(np.vstack([c[:length] for c in curves]), axis=0)
        x = (np.arange(length) + 0.5) / length
        pooled.plot(x, mean, "-o", ms=style.markersize / 2.5, lw=style.linewidth,
                    color=style.color, alpha=style.alpha, zorder=style.zorder,
                    label=f"{method_header(method)} ({len(curves)})")
    pooled.set_title(f"pooled over {plural(len(data))}", fontsize=9)
    pooled.set_xlabel("curvature quantile (equal-count bin)", fontsize=8)
    pooled.set_ylabel("normalised area", fontsize=8)
    for ax, mesh in zip(axes[1:], meshes):
        for method in labels:
            curve = data[mesh].get(method)
            if curve is None:
                continue
            style = styles[method]
            ax.plot(curve["curvature"], curve["area_mean"], "-o", ms=style.markersize / 2.5,
                    lw=style.linewidth * 0.8, color=style.color, alpha=style.alpha,
                    zorder=style.zorder)
        ax.set_title(str(mesh), fontsize=9)
        ax.set_xlabel("curvature (Eq. 1)", fontsize=8)
    for ax in axes:
        ax.tick_params(labelsize=7)
        ax.set_ylim(bottom=0)
    handles, names = pooled.get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncols=min(len(names), 5), fontsize=8,
               title="thick: ours and the paper's methods; thin: the others", title_fontsize=8)
    more = f" (first {len(meshes)} of {total} meshes shown)" if total > len(meshes) else ""
    fig.suptitle(title + more, fontsize=11)
    return fig


def figure13(run, *, methods=("csf", "adaptive-dunyach"), group: str = QUALITY_GROUP,
             value_statuses=VALUE_STATUSES, max_meshes: int = 7, styles=None):
    """Figure 13: interior-angle histograms of ``methods`` (share of angles per bin), pooled
    first, then per mesh."""
    records = _valid(group_records(run.records, group), value_statuses)
    data, meshes, total = _per_mesh(records, "angle_histogram", set(methods), max_meshes)
    title = "Figure 13: interior-angle histograms, " + " vs ".join(methods)
    if not data:
        return _placeholder(title, f"No angle histograms of {', '.join(methods)} in group "
                                   f"'{group}' (not run, failed, or run without details).")
    present = [m for m in methods if any(m in per for per in data.values())]
    absent = [m for m in methods if m not in present]
    styles = styles if styles is not None else method_styles(methods)
    colors = {m: styles[m].color for m in methods}
    fig, axes = _grid(len(meshes) + 1)

    def draw(ax, method, edges, share, label=None):
        ax.stairs(share, edges, color=colors[method], lw=1.4, label=label,
                  fill=False)
        ax.stairs(share, edges, color=colors[method], alpha=0.15, fill=True)

    for method in present:
        hists = [per[method] for per in data.values() if method in per]
        edges = np.asarray(hists[0]["edges"], float)
        same = [np.asarray(h["share"], float) for h in hists if len(h["edges"]) == len(edges)]
        draw(axes[0], method, edges, np.mean(same, axis=0),
             f"{method_header(method)} ({plural(len(same))})")
    axes[0].set_title(f"pooled over {plural(len(data))}", fontsize=9)
    axes[0].set_ylabel("share of angles", fontsize=8)
    for ax, mesh in zip(axes[1:], meshes):
        for method in present:
            hist = data[mesh].get(method)
            if hist is not None:
                draw(ax, method, np.asarray(hist["edges"], float),
                     np.asarray(hist["share"], float))
        ax.set_title(str(mesh), fontsize=9)
    for ax in axes:
        ax.axvline(60.0, color="0.6", lw=0.6, ls=":")
        ax.set_xlim(0, 150)
        ax.set_xlabel("interior angle (degrees)", fontsize=8)
        ax.tick_params(labelsize=7)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncols=max(1, len(names)), fontsize=8)
    extra = (f"; {', '.join(absent)}: no data" if absent else "") + (
        f" (first {len(meshes)} of {total} meshes)" if total > len(meshes) else "")
    fig.suptitle(title + extra, fontsize=11)
    return fig


def _trace(info):
    field = info.get("field") if isinstance(info, dict) else None
    trace = field.get("trace") if isinstance(field, dict) else None
    return [float(x) for x in trace] if isinstance(trace, list) and trace else None


def traces(run, *, method: str = "csf", group: str = QUALITY_GROUP,
           value_statuses=VALUE_STATUSES) -> dict:
    """{mesh: (suite, trace list)} of ``method``'s records (Figure 15 and the claims)."""
    records = _valid(group_records(run.records, group), value_statuses)
    out = {}
    if not len(records):
        return out
    part = records[records["method"] == method]
    for mesh, suite, info in zip(part["mesh"].tolist(), part["suite"].tolist(),
                                 part["info"].tolist()):
        trace = _trace(info)
        if trace is not None and mesh not in out:
            out[mesh] = (suite, trace)
    return out


def figure15(run, *, method: str = "csf", group: str = QUALITY_GROUP,
             value_statuses=VALUE_STATUSES, line: float = PAPER_TRACE_LINE,
             max_lines: int = 60):
    """Figure 15: the CSF smoothing trace (mean |Δs| per iteration), one line per mesh (the
    median and 10-90 % band when a panel has more than ``max_lines`` meshes), a panel for
    SHREC-like suites and one for ModelNet ones (as the paper's left/right pictures), with the
    paper's 0.005 line."""
    from matplotlib.ticker import MaxNLocator  # start-up cost, as in _figure

    data = traces(run, method=method, group=group, value_statuses=value_statuses)
    title = f"Figure 15: convergence of the CSF smoothing ({method})"
    if not data:
        return _placeholder(title, f"No smoothing traces: no {method} record of group "
                                   f"'{group}' with info['field']['trace'].")
    panels = {}
    for mesh, (suite, trace) in data.items():
        name = "ModelNet" if suite_family(suite) == "modelnet" else (
            "SHREC" if suite_family(suite) == "shrec" else "other suites")
        panels.setdefault(name, []).append((mesh, trace))
    order = [p for p in ("SHREC", "other suites", "ModelNet") if p in panels]
    fig = _figure(5.0 * len(order), 3.8)
    axes = [fig.add_subplot(1, len(order), i + 1) for i in range(len(order))]
    for ax, name in zip(axes, order):
        lines = panels[name]
        if len(lines) <= max_lines:
            for mesh, trace in lines:
                ax.plot(range(1, len(trace) + 1), trace, "-o", ms=2.5, lw=1.1,
                        label=str(mesh) if len(lines) <= 12 else None,
                        alpha=1.0 if len(lines) <= 12 else 0.5)
            shown = plural(len(lines))
        else:
            # thousands of lines read as a smear (and draw slowly): the median and the 10-90 %
            # band per iteration, over the meshes whose smoothing is still running there
            longest = max(len(t) for _, t in lines)
            padded = np.full((len(lines), longest), np.nan)
            for i, (_, trace) in enumerate(lines):
                padded[i, : len(trace)] = trace
            x = np.arange(1, longest + 1)
            ax.fill_between(x, np.nanpercentile(padded, 10, axis=0),
                            np.nanpercentile(padded, 90, axis=0), color="#d62728", alpha=0.2,
                            label="10-90 %")
            ax.plot(x, np.nanmedian(padded, axis=0), "-o", ms=2.5, color="#d62728",
                    label="median")
            shown = f"median of {len(lines)} meshes"
        ax.axhline(line, color="k", ls="--", lw=0.9, label=f"paper's {line:g}")
        ax.set_yscale("log")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("smoothing iteration", fontsize=8)
        ax.set_ylabel("mean |Δs|", fontsize=8)
        ax.set_title(f"{name} ({shown})", fontsize=9)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6, ncols=2 if 6 < len(lines) <= max_lines else 1, loc="upper right")
    fig.suptitle(title, fontsize=11)
    return fig


def timing_points(run, *, group: str | None = None, output: int = FIG16_OUTPUT,
                  value_statuses=(Status.OK.value,)):
    """Figure 16's data: ``(target, {method: [(input vertices, median s, min s, max s, n)]})``
    at the output size of the timing records closest to ``output``, from the repeats with a
    status of ``value_statuses`` (default ``ok``: outputs inside the window, as the paper's
    "controlled in 9000~13000"); the records of every timing group unless ``group`` is given."""
    records = timing_records(run, group)
    target = closest_target(records, output)
    if target is None:
        return None, {}
    part = _valid(records[records["target_vertices"] == target], value_statuses)
    out: dict = {}
    for (method, size), sel in part.groupby(["method", "mesh_vertices"], sort=True):
        seconds = np.asarray([s for s in sel["seconds"] if finite(s)], float)
        if len(seconds):
            out.setdefault(method, []).append((float(size), float(np.median(seconds)),
                                               float(seconds.min()), float(seconds.max()),
                                               len(seconds)))
    return target, out


def _without_points(run, group, target, drawn) -> list:
    """Methods of the timing records at ``target`` with no point drawn, with why."""
    records = timing_records(run, group)
    part = records[records["target_vertices"] == target] if len(records) else records
    out = []
    for method in method_order(list(dict.fromkeys(part["method"]))) if len(part) else []:
        if method in drawn:
            continue
        statuses = sorted(set(part.loc[part["method"] == method, "status"]))
        why = (DELAUNAY_GPU_REMARK if method == "delaunay-gpu" and statuses == ["unavailable"]
               else "no repeat inside the window: " + ", ".join(statuses))
        out.append(f"{timing_header(method)}: {why}")
    return out


def figure16(run, *, group: str | None = None, output: int = FIG16_OUTPUT,
             value_statuses=(Status.OK.value,), styles=None):
    """Figure 16: seconds against input size (thousands of vertices), one line per method, at
    the output size closest to ``output``; median of the repeats inside the window with min-max
    bars. Log axes where the range is wide (inputs over 10x, seconds over 20x). Each line has
    the SVG id ``fig16-<method>``; methods without a point are named under the chart."""
    target, data = timing_points(run, group=group, output=output, value_statuses=value_statuses)
    title = "Figure 16: run time vs input size"
    if not data:
        return _placeholder(title, "No timing records with seconds inside the window in the "
                                   "run's timing groups.")
    styles = styles if styles is not None else method_styles(method_order(list(data)))
    labels = styles.order(method_order(list(data)))
    missing = _without_points(run, group, target, data)
    fig = _figure(7.2, 4.6 + 0.3 * len(missing))
    ax = fig.add_subplot()
    low, high, xs = math.inf, 0.0, []
    for method in labels:
        points = sorted(data[method])
        x = [p[0] / 1000.0 for p in points]
        y = [p[1] for p in points]
        err = [[p[1] - p[2] for p in points], [p[3] - p[1] for p in points]]
        style = styles[method]
        line = ax.errorbar(x, y, yerr=err, fmt="-o", ms=style.markersize * 0.6,
                           lw=style.linewidth, capsize=2, color=style.color, alpha=style.alpha,
                           zorder=style.zorder, label=timing_header(method))
        line.lines[0].set_gid(f"fig16-{method}")
        low, high = min(low, min(p[2] for p in points)), max(high, max(p[3] for p in points))
        xs += x
    if low > 0 and high / low > 20:
        ax.set_yscale("log")
    if xs and min(xs) > 0 and max(xs) / min(xs) > 10:
        ax.set_xscale("log")
        ax.set_xticks(sorted(set(xs)), [f"{x:g}" for x in sorted(set(xs))])
    ax.set_xlabel("input vertices (1k)")
    ax.set_ylabel("seconds (final run alone)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    if missing:
        ax.set_title("not drawn: " + "; ".join(missing), fontsize=6.5, loc="left", wrap=True)
    fig.suptitle(f"{title} (output {target:,} vertices asked, window-ok repeats only; median, "
                 "bars min-max)", fontsize=9.5)
    return fig


def save_figure(fig, out_dir, name: str, formats=("png", "svg")) -> list:
    """Write ``fig`` as ``out_dir/name.<format>``; returns the paths. SVGs carry no date and a
    fixed id salt, so the same run gives the same file."""
    import matplotlib  # start-up cost, as in _figure

    paths = []
    with matplotlib.rc_context({"svg.hashsalt": "remeshbench", "svg.fonttype": "path"}):
        for fmt in formats:
            path = Path(out_dir) / f"{name}.{fmt}"
            metadata = {"Date": None} if fmt == "svg" else {"Software": None}
            fig.savefig(path, format=fmt, metadata=metadata, dpi=110 if fmt == "png" else None)
            paths.append(path)
            # the constrained layout is half the drawing time: compute it once, keep it for the
            # other formats
            fig.set_layout_engine("none")
    return paths


def all_figures(run, styles=None, **options) -> dict:
    """``{"fig12": Figure, "fig13_histograms": ..., "fig15": ..., "fig16": ...}`` (the charts;
    the pictures of meshes, Fig. 13's renders among them, are :mod:`.mesh_figures`)."""
    return {"fig12": figure12(run, styles=styles),
            "fig13_histograms": figure13(run, styles=styles), "fig15": figure15(run),
            "fig16": figure16(run, styles=styles, **options)}
