"""The shape every report table shares, whatever it shows and whatever format renders it: a
:class:`Table` of :class:`Row` of :class:`Cell`, its caption (the paper's title, then what the
protocol was: :mod:`.protocol`), notes and footnotes, and a long-format DataFrame (the CSV).

A cell knows what it is (method, metric, ours or the paper's), so a reader of the table (the
gallery, a test) finds a value by what it means, not by its position in one layout.
"""

from __future__ import annotations

import dataclasses

from .selection import finite

__all__ = ["Cell", "Row", "Table", "Footnotes", "fmt", "size_text", "best", "bold_by_metric",
           "is_number"]


@dataclasses.dataclass
class Cell:
    """One table cell.

    Attributes
    ----------
    text : str
        What it shows ("0.0081", "Nan", "not run", "10.2k", "out", "" = nothing to show).
    value : float
        The value it shows (NaN if none).
    bold : bool
        The best of its row (or of its model's block) for its metric.
    mark : str
        Its footnote letter.
    method, metric, source : str
        What the cell is: the method label, the metric's title (``Hd``, ``Q_min``, ``v`` for
        output vertices, ``s`` for seconds) and ``ours`` or ``paper`` ("" for a label cell).
    column : str
        The records' column the value comes from (for its direction: lower or higher is better).
    """

    text: str
    value: float = float("nan")
    bold: bool = False
    mark: str = ""
    method: str = ""
    metric: str = ""
    source: str = ""
    column: str = ""


@dataclasses.dataclass
class Row:
    """A table row: ``kind`` is ``"ours"`` (our records) or ``"paper"`` (the paper's values);
    ``lead`` the texts of the label columns after the first (:attr:`Table.lead_headers`);
    ``mesh`` the model the row is about; ``highlight`` a row of ours (the csf variants) when
    methods are rows."""

    label: str
    kind: str
    cells: list
    lead: list = dataclasses.field(default_factory=list)
    mesh: str = ""
    highlight: bool = False


@dataclasses.dataclass
class Table:
    """A table independent of its format.

    Attributes
    ----------
    number : int
        The paper's table number (1-5; 16 for Figure 16's data).
    name : str
        File stem (``table1``, ``table1_vertex``, ``table_fig16`` ...).
    title : str
        The paper's caption (ours: what the table shows).
    groups : list of (str, list of str)
        Column groups (a method, an input size, ``ours`` / ``paper``) and their sub-columns.
    row_header : str
    rows : list of Row
    notes : list of str
        Conventions, stand-in warning, column legend (printed below the table).
    footnotes : list of (str, str)
        (mark, text) for the marks in the cells.
    long : pandas.DataFrame
        Every cell as one row (the CSV).
    protocol : list of str
        The caption's protocol sentences (target, window, iterations, data, docs/protocol.md),
        printed with the title, above the table.
    lead_headers : list of str
        Headers of the label columns after the first (``input v``, ``method`` ...).
    highlight : list of str
        Group headers of ours (drawn highlighted where the format can).
    models : list of str
        One line per model: the paper's or a stand-in, with the stand-in's card (the caption's
        "data"; folded in HTML).
    """

    number: int
    name: str
    title: str
    groups: list
    row_header: str
    rows: list
    notes: list
    footnotes: list
    long: object
    protocol: list = dataclasses.field(default_factory=list)
    lead_headers: list = dataclasses.field(default_factory=list)
    highlight: list = dataclasses.field(default_factory=list)
    models: list = dataclasses.field(default_factory=list)

    def cell(self, mesh: str, method: str, metric: str, source: str = "ours"):
        """The cell of (mesh, method, metric, source), whatever the layout; None if absent."""
        for row in self.rows:
            if row.mesh != mesh:
                continue
            for c in row.cells:
                if c.method == method and c.metric == metric and c.source == source:
                    return c
        return None


class Footnotes:
    """Letters for distinct (status, message) texts, with the places each one marks."""

    def __init__(self):
        self.keys: dict = {}
        self.where: dict = {}  # text -> {place: None}, an ordered set

    def mark(self, text: str, where: str) -> str:
        if text not in self.keys:
            self.keys[text] = _letter(len(self.keys))
        places = self.where.setdefault(text, {})
        if where:
            places[where] = None
        return self.keys[text]

    def items(self) -> list:
        out = []
        for text, mark in self.keys.items():
            where = list(self.where[text])
            shown = ", ".join(where[:6]) + (f" and {len(where) - 6} more" if len(where) > 6 else "")
            out.append((mark, text + (f" ({shown})" if shown else "")))
        return out


def _letter(i: int) -> str:
    letters = "abcdefghijklmnopqrstuvwxyz"
    return letters[i] if i < 26 else letters[i // 26 - 1] + letters[i % 26]


def fmt(value, kind: str) -> str:
    """A value as the tables print it: quality with 3 decimals, the rest 3 significant digits."""
    if not finite(value):
        return "Nan"
    if kind == "quality":
        return f"{value:.3f}"
    return f"{value:.3g}"


def size_text(n) -> str:
    """A vertex count compactly: ``"10.2k"``, ``"998"``, ``""`` for none."""
    if not finite(n):
        return ""
    n = float(n)
    return f"{n / 1000:.1f}k" if n >= 1000 else f"{n:.0f}"


def is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def best(cells, direction: str) -> None:
    """Bold the best shown value(s) of ``cells`` (compared as displayed, so equal-looking values
    are bolded together). Only cells with a finite value compete."""
    shown = [(float(c.text), c) for c in cells if finite(c.value) and is_number(c.text)]
    if not shown:
        return
    pick = min if direction == "lower" else max
    top = pick(v for v, _ in shown)
    for v, c in shown:
        c.bold = v == top


def bold_by_metric(cells, metrics) -> None:
    """Bold the best cell of each metric among ``cells`` (one row, or one model's block), our
    cells and the paper's separately; cells of a column without a direction (vertices) are
    never bold."""
    groups: dict = {}
    for c in cells:
        if c.column:
            groups.setdefault((c.source, c.column), []).append(c)
    for (_, column), members in groups.items():
        info = metrics.get(column)
        direction = info.direction if info is not None else None
        if direction in ("lower", "higher"):
            best(members, direction)
