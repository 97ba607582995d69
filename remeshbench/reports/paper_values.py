"""The paper's own numbers (Tables 1-5), shipped as package data, and how our runs map onto them.

``data/paper_tables.csv`` is the transcription of the paper's tables (see ``data/README.md``).
This module reads it and answers two questions the tables ask: which paper column a method label
stands for (:func:`paper_method`, from the reports' own table :data:`PAPER_METHODS`: which column
a method sits beside is a report's decision, not the method's) and which paper model a mesh is
(:func:`paper_model`).
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

import pandas as pd

__all__ = ["PAPER_METHODS", "PAPER_METHOD_TITLES", "PAPER_DISTANCE_NOTE", "METHOD_TITLES",
           "PAPER_SET", "paper_values", "paper_method", "paper_model", "paper_models",
           "paper_seconds", "method_title", "method_header", "timing_header", "comparison_set"]

_DATA = Path(__file__).with_name("data") / "paper_tables.csv"

#: Our method label -> the paper's column (``method`` of paper_tables.csv): the methods that stand
#: for the paper's (``cvt-lloyd`` and ``particle`` are our implementations of [49] and [43],
#: ``delaunay-gpu`` is listed unavailable for its paper values). Any other label is a method the
#: paper did not run; ``csf-1thread`` is the paper's "Ours" without parallel acceleration (Figure
#: 16), the same algorithm as ``csf``, and has no column of its own in Tables 1-4.
PAPER_METHODS = {
    "adaptive-dunyach": "adaptive",
    "cvt-lloyd": "cvt",
    "particle": "particle",
    "delaunay-gpu": "delaunay_gpu",
    "csf": "csf",
}

#: The paper's column titles, in the paper's column order (Tables 1-4).
PAPER_METHOD_TITLES = {
    "adaptive": "Adaptive Remeshing [13]",
    "cvt": "CVT [49]",
    "particle": "Particle [43]",
    "delaunay_gpu": "Delaunay-GPU [28]",
    "csf": "Ours",
}

#: What each of our labels is, honestly (every legend, caption and header says it): the paper's
#: CVT [49], Particle [43] and Adaptive remeshing [13] have no code to install, so those rows are
#: our implementations written from the cited papers; csf-authors-code is what the authors'
#: released code does, not what the paper states. ``(long title, short header)``.
METHOD_TITLES = {
    "adaptive-dunyach": ("Adaptive remeshing after [13] (Dunyach et al. sizing), our "
                         "implementation", "Adaptive after [13], ours"),
    "cvt-lloyd": ("CVT after [49], our implementation", "CVT after [49], ours"),
    "particle": ("Particle after [43], our implementation", "Particle after [43], ours"),
    "delaunay-gpu": ("Delaunay-GPU [28]: no implementation runs here (no released code, needs a "
                     "GPU); the paper's values only", "Delaunay-GPU [28], not run"),
    "csf": ("Ours: the CSF remesher as the paper states it (all cores: the paper's Ours-P in "
            "Fig. 16)", "Ours"),
    "csf-1thread": ("Ours with one thread (the paper's 'Ours' of Fig. 16, without parallel "
                    "acceleration)", "Ours, 1 thread"),
    "csf-authors-code": ("CSF as the authors' released code does it (its choices where it "
                         "departs from the paper), in our engine", "authors' released code"),
}

#: The paper's comparison set: the labels that stand for the methods the paper compares itself
#: with (its claims are about these, not about every method a run has).
PAPER_SET = tuple(label for label, column in PAPER_METHODS.items() if column != "csf")

#: What the paper's distance units are, as far as anyone can tell (docs/metrics-and-competitors).
PAPER_DISTANCE_NOTE = ("the paper does not say whether its distances are absolute or divided by "
                       "the bounding-box diagonal; its hand row sits closer to absolute units")


@functools.lru_cache(maxsize=1)
def _frame():
    frame = pd.read_csv(_DATA, dtype={"table": int, "dataset": str, "model": str, "method": str,
                                      "metric": str, "note": str}, keep_default_na=False,
                        na_values={"value": [""]})
    frame["value"] = frame["value"].astype(float)
    return frame


def paper_values(table: int | None = None):
    """The paper's values as a DataFrame (columns table, dataset, model, method, metric, value,
    note; ``value`` NaN where the paper prints "Nan" or "-"). ``table`` selects one table."""
    frame = _frame()
    if table is not None:
        frame = frame[frame["table"] == int(table)]
    return frame.reset_index(drop=True).copy()


def paper_models(table: int) -> list[str]:
    """The models (rows) of a paper table, in the paper's order."""
    return list(dict.fromkeys(paper_values(table)["model"]))


def paper_method(label: str) -> str | None:
    """The paper column (:data:`PAPER_METHOD_TITLES` key) a method label stands for, or None (a
    method the paper did not run)."""
    return PAPER_METHODS.get(label)


_STANDS_IN = re.compile(r"stands? in for (.*)", re.IGNORECASE | re.DOTALL)
_SUFFIX = re.compile(r"\.(obj|ply|off|stl|glb|gltf)$", re.IGNORECASE)


def method_title(label: str) -> str:
    """The honest long title of a method label: ``"cvt-lloyd (CVT after [49], our
    implementation)"``; a label the paper did not run: ``"qem-fast (not in the paper)"``."""
    entry = METHOD_TITLES.get(str(label))
    if entry is None:
        return f"{label} (not in the paper)"
    return f"{label} ({entry[0]})"


def method_header(label: str) -> str:
    """The short honest header of a method label, for table headers and legends:
    ``"cvt-lloyd: CVT after [49], ours"``; a label the paper did not run: the label."""
    entry = METHOD_TITLES.get(str(label))
    return f"{label}: {entry[1]}" if entry is not None else str(label)


#: How the paper names our two runs in Figure 16 and Table 5 (short headers of the timing tables).
TIMING_TITLES = {"csf": "Ours-P, all cores", "csf-1thread": "Ours, 1 thread"}


def timing_header(label: str) -> str:
    """:func:`method_header` in the timing tables' words: csf is the paper's "Ours-P" (all
    cores), csf-1thread its "Ours"."""
    short = TIMING_TITLES.get(str(label))
    return f"{label}: {short}" if short else method_header(label)


def comparison_set(labels) -> list:
    """The labels of ``labels`` that stand for the paper's comparison set (:data:`PAPER_SET`),
    in the paper's order (not the order the records came in, which follows which task finished
    first, so a report's text would change between two runs of the same spec)."""
    present = set(labels)
    return [m for m in PAPER_SET if m in present]


def paper_model(mesh_id: str, meta: dict | None, models) -> str | None:
    """The paper model (one of ``models``) a mesh is, or None.

    A mesh meta key ``paper_model`` (or ``model``) wins; then a stand-in card that names the
    model (``card``/``standin_for``/``note``: "stands in for the paper's 'elephant'", the first
    quoted paper model after "stands in for"); otherwise the mesh id's last path component
    without extension and without a trailing ``_<digits>`` (ModelNet's ``airplane_0627``),
    compared case-insensitively."""
    meta = meta or {}
    names = {m.lower(): m for m in models}
    for key in ("paper_model", "model"):
        value = meta.get(key)
        if isinstance(value, str) and value.lower() in names:
            return names[value.lower()]
    for key in ("card", "standin_for", "stands_in_for", "note"):
        text = meta.get(key)
        found = _STANDS_IN.search(text) if isinstance(text, str) else None
        for name in (re.findall(r"'([^']+)'", found.group(1)) if found else []):
            if name.lower() in names:
                return names[name.lower()]
    stem = _SUFFIX.sub("", str(mesh_id).replace("\\", "/").split("/")[-1]).lower()
    for candidate in (stem, re.sub(r"[_-]\d+$", "", stem)):
        if candidate in names:
            return names[candidate]
    return None


def paper_seconds() -> dict:
    """Table 5: ``{(input_vertices, output_vertices): (seconds or None, note)}``."""
    out = {}
    for row in paper_values(5).itertuples():
        match = re.fullmatch(r"in(\d+)_out(\d+)", row.model)
        if match:
            value = None if row.value != row.value else float(row.value)
            out[(int(match.group(1)), int(match.group(2)))] = (value, row.note)
    return out
