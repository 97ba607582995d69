"""Reports of a run: the leaderboard, the paper's Tables 1-5, its charts (Figs. 12, 13, 15,
16) and pictures of meshes (Figs. 4, 9/10, 11, 13, 14, 17), a gallery, and one HTML page.

- :mod:`.paper_values` -- the paper's own numbers (package data) and the method/model mapping;
- :mod:`.selection` -- which records feed which table, stand-ins, one value per mesh and method;
- :mod:`.styles` -- one colour per method, the paper's methods and ours drawn strong;
- :mod:`.leaderboard` -- medians over the common successful meshes, Q_min vs Hd with its front;
- :mod:`.tables` -- Tables 1-5 and Figure 16's numbers (Markdown, LaTeX, CSV), built by
  :mod:`.quality_tables` and :mod:`.timing_tables` on :mod:`.table_model`, captions from
  :mod:`.protocol`;
- :mod:`.figures` -- the charts (PNG, SVG; matplotlib, headless);
- :mod:`.render`, :mod:`.mesh_maps`, :mod:`.pictures`, :mod:`.sheets`, :mod:`.mesh_figures`
  -- pictures of the kept meshes (VTK off screen; skipped with a note without it);
- :mod:`.gallery` -- the per-model gallery of ``index.html``;
- :mod:`.claims` -- which of the paper's claims hold, computed from the records (counts:
  :mod:`.claim_counts`);
- :mod:`.html` -- ``index.html``, readable from disk without a server.

:func:`write_report` writes them all. What each file shows: docs/reports.md.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InvalidInputError
from ..results import load_run
from ..results.outputs import missing_reason
from .claims import claims_markdown, paper_claims
from .figures import all_figures, save_figure
from .html import render_index
from .leaderboard import leaderboard, leaderboard_chart, leaderboard_markdown
from .mesh_figures import write_mesh_figures
from .pictures import PictureSet, draw_pictures, open_renderer
from .selection import method_order, only_methods, run_methods
from .styles import method_styles
from .tables import all_tables, to_csv, to_latex, to_markdown

__all__ = ["write_report", "FORMATS"]

#: Table formats (and the page) write_report knows; figures are always PNG and SVG.
FORMATS = ("md", "tex", "csv", "html")


def write_report(run_dir, out_dir=None, formats=FORMATS, log=None, *, distance: str = "sampled",
                 units: str = "abs", statistic: str = "median", methods=None, field=None,
                 pictures: bool = True, max_models: int = 24, layout: str = "auto") -> list:
    """Write the report of a run directory.

    Parameters
    ----------
    run_dir : path-like
        A run directory (run.json + records.csv) or a legacy results.json.
    out_dir : path-like, optional
        Where to write (default ``run_dir/report``); created if missing.
    formats : iterable of str
        Any of ``md``, ``tex``, ``csv`` (tables, and claims.md / leaderboard.md with ``md``)
        and ``html`` (index.html). Charts are always written as PNG and SVG, pictures of meshes
        as PNG.
    log : callable or logging.Logger, optional
        Called (``log(line)`` or ``log.info(line)``) with one line per written file.
    distance : {"sampled", "vertex"}
        Distance convention of table1/table3 (the other one goes to ``table1_<other>``...).
    units : {"abs", "diag"}
        Absolute distances (default: beside the paper's) or fractions of the bbox diagonal.
    statistic : {"median", "best"}
        How Table 5 combines repeats.
    methods : list of str, optional
        Only these method labels (every table, figure and the leaderboard); colours stay those
        of the whole run.
    field : callable, optional
        ``field(vertices, faces, params) -> (vertices, faces, raw (n,), smoothed (n,))``: the
        CSF field of Fig. 4 (the command line passes csf's; the reports never import methods).
        Without it Fig. 4 says so.
    pictures : bool
        Draw the pictures of meshes (False: their figures say they were not asked for).
    max_models : int
        Models in the gallery and the mesh figures (the first ones).
    layout : {"auto", "wide", "rows"}
        Tables 1-4: the paper's layout (``wide``), methods as rows (``rows``), or ``wide`` up
        to 8 methods (``auto``).

    Returns
    -------
    list of pathlib.Path
        Every file written (the gallery's pictures not listed one by one: their folder is).

    Raises
    ------
    remeshbench.errors.InvalidInputError
        Nothing loadable at ``run_dir``, an unknown format, option or method, or an unwritable
        ``out_dir``.
    """
    formats = [f.strip().lower() for f in ([formats] if isinstance(formats, str) else formats)
               if f.strip()]
    unknown = sorted(set(formats) - set(FORMATS))
    if unknown:
        raise InvalidInputError(f"unknown report format(s) {', '.join(unknown)}; known: "
                                f"{', '.join(FORMATS)}")
    # a callable, or a logging.Logger-like object (the runner may pass either)
    say = getattr(log, "info", log) or (lambda line: None)
    run = load_run(run_dir)
    styles = method_styles(method_order(run_methods(run)))
    run = only_methods(run, methods)
    shown = method_order(list(dict.fromkeys(run.records["method"])))  # load_run: spec order
    base = run.path if run.path.is_dir() else run.path.parent
    out = Path(out_dir) if out_dir is not None else base / "report"
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"report directory {out} cannot be created: {exc}") from None

    written = []

    def put(name: str, text: str):
        path = out / name
        path.write_text(text, encoding="utf-8")
        written.append(path)
        say(f"wrote {path}")

    def wrote(paths):
        written.extend(paths)
        for path in paths:
            say(f"wrote {path}")

    tables = all_tables(run, distance=distance, units=units, statistic=statistic, layout=layout)
    renderers = {"md": to_markdown, "tex": to_latex, "csv": to_csv}
    for table in tables:
        for fmt in formats:
            if fmt in renderers:
                put(f"{table.name}.{fmt}", renderers[fmt](table))
    claims = paper_claims(run, distance=distance)
    board = leaderboard(run, shown)
    if "md" in formats:
        put("claims.md", claims_markdown(claims))
        put("leaderboard.md", leaderboard_markdown(board))
    charts = {"leaderboard": leaderboard_chart(board, styles), **all_figures(run, styles=styles)}
    pngs = {}
    for name, fig in charts.items():
        paths = save_figure(fig, out, name)
        wrote(paths)
        pngs[name] = paths[0].read_bytes()
    mesh_figures, drawn = _pictures(run, out, shown, styles, field, pictures, max_models, say)
    for figure in mesh_figures:
        wrote(figure.files)
    if drawn.drawn:
        written.append(out / "pictures")
    if "html" in formats:
        put("index.html", render_index(run, tables, pngs, claims, leaderboard=board,
                                       styles=styles, pictures=drawn, mesh_figures=mesh_figures))
    return written


def _pictures(run, out, methods, styles, field, wanted, max_models, say):
    """The pictures and mesh figures (each figure written even when nothing can be drawn)."""
    if not wanted:
        drawn = PictureSet([], methods, note="pictures of meshes were not asked for "
                                             "(--no-pictures)")
        return write_mesh_figures(out, run, drawn, styles), drawn
    renderer, why = (None, missing_reason(run)) if missing_reason(run) else open_renderer()
    try:
        drawn = draw_pictures(run, out, methods, renderer=renderer, max_models=max_models,
                              log=say)
        if why and not drawn.note:
            drawn.note = f"no pictures of meshes: {why}"
        return write_mesh_figures(out, run, drawn, styles, renderer, field), drawn
    finally:
        if renderer is not None:
            renderer.close()
