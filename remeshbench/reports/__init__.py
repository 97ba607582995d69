"""Reports of a run: the paper's Tables 1-5 and Figures 12, 13, 15, 16, and one HTML page.

- :mod:`.paper_values` -- the paper's own numbers (package data) and the method/model mapping;
- :mod:`.selection` -- which records feed which table, stand-ins, one value per mesh and method;
- :mod:`.tables` -- Tables 1-5 (Markdown, LaTeX, CSV);
- :mod:`.figures` -- Figures 12, 13, 15, 16 (PNG, SVG; matplotlib, headless);
- :mod:`.claims` -- which of the paper's claims hold, computed from the records;
- :mod:`.html` -- ``index.html``, self-contained.

:func:`write_report` writes them all. What each file shows: docs/reports.md.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InvalidInputError
from ..results import load_run
from .claims import claims_markdown, paper_claims
from .figures import all_figures, save_figure
from .html import render_index
from .tables import all_tables, to_csv, to_latex, to_markdown

__all__ = ["write_report", "FORMATS"]

#: Table formats (and the page) write_report knows; figures are always PNG and SVG.
FORMATS = ("md", "tex", "csv", "html")


def write_report(run_dir, out_dir=None, formats=FORMATS, log=None, *, distance: str = "sampled",
                 units: str = "abs", statistic: str = "median") -> list:
    """Write the report of a run directory.

    Parameters
    ----------
    run_dir : path-like
        A run directory (run.json + records.csv) or a legacy results.json.
    out_dir : path-like, optional
        Where to write (default ``run_dir/report``); created if missing.
    formats : iterable of str
        Any of ``md``, ``tex``, ``csv`` (tables, and claims.md with ``md``) and ``html``
        (index.html). Figures fig12/13/15/16 are always written as PNG and SVG.
    log : callable or logging.Logger, optional
        Called (``log(line)`` or ``log.info(line)``) with one line per written file.
    distance : {"sampled", "vertex"}
        Distance convention of table1/table3 (the other one goes to ``table1_<other>``...).
    units : {"abs", "diag"}
        Absolute distances (default: beside the paper's) or fractions of the bbox diagonal.
    statistic : {"median", "best"}
        How Table 5 combines repeats.

    Returns
    -------
    list of pathlib.Path
        Every file written.

    Raises
    ------
    remeshbench.errors.InvalidInputError
        Nothing loadable at ``run_dir``, an unknown format or option, or an unwritable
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

    tables = all_tables(run, distance=distance, units=units, statistic=statistic)
    renderers = {"md": to_markdown, "tex": to_latex, "csv": to_csv}
    for table in tables:
        for fmt in formats:
            if fmt in renderers:
                put(f"{table.name}.{fmt}", renderers[fmt](table))
    claims = paper_claims(run, distance=distance)
    if "md" in formats:
        put("claims.md", claims_markdown(claims))
    pngs = {}
    for name, fig in all_figures(run).items():
        paths = save_figure(fig, out, name)
        written.extend(paths)
        for path in paths:
            say(f"wrote {path}")
        pngs[name] = paths[0].read_bytes()
    if "html" in formats:
        put("index.html", render_index(run, tables, pngs, claims))
    return written
