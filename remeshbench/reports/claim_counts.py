"""The counts behind the claims: who is best on how many of the common successful meshes, which
data those meshes are (the paper's models or stand-ins), and the paper's own share under the
same count.

The meshes a claim counts are the *common successful meshes* of the methods it compares
(:func:`remeshbench.bench.summary.common_meshes`: the cases where every compared method is
``ok``), so that no method is judged on an easier subset than another.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from ..bench.summary import common_meshes
from .paper_values import paper_model, paper_models, paper_values
from .selection import is_standin

__all__ = ["Comparison", "compare", "wins", "paper_share", "data_text", "wide"]


@dataclasses.dataclass
class Comparison:
    """Ours against ``rivals`` over their common successful meshes.

    Attributes
    ----------
    ours : str
    rivals : list of str
        The rivals compared (``ok`` somewhere).
    not_compared : dict
        Rival -> why it is left out (unavailable, no ok result, no record).
    meshes : list of str
        The common successful meshes.
    total : int
        Every case any of the methods has a record on.
    summary : pandas.DataFrame
        :func:`~.selection.summarise` rows of ours and the rivals on those meshes.
    """

    ours: str
    rivals: list
    not_compared: dict
    meshes: list
    total: int
    summary: object

    def over(self) -> str:
        """``"over the 12 of 18 meshes where csf, adaptive-dunyach, cvt-lloyd are all ok"``."""
        names = ", ".join([self.ours] + self.rivals)
        return (f"over the {len(self.meshes)} of {self.total} meshes where {names} are all ok "
                "(common successful meshes)")

    def left_out(self) -> str:
        """``"not compared: delaunay-gpu (unavailable)"`` or ""."""
        if not self.not_compared:
            return ""
        return "not compared: " + ", ".join(
            f"{m} ({why})" for m, why in self.not_compared.items())


def compare(records, summary, ours: str, rivals) -> Comparison | None:
    """The comparison of ``ours`` with ``rivals`` (None when ours has no ``ok`` record)."""
    wanted = [ours] + [r for r in dict.fromkeys(rivals) if r != ours]
    selection = common_meshes(records, wanted)
    if ours not in selection.methods:
        return None
    meshes = list(dict.fromkeys(case[1] for case in selection.cases))
    compared = [m for m in selection.methods if m != ours]
    part = summary[summary["mesh"].isin(meshes) & summary["method"].isin([ours] + compared)] \
        if summary is not None and len(summary) else summary
    return Comparison(ours, compared, dict(selection.not_compared), meshes, selection.total, part)


def wide(summary, metric):
    """mesh x method table of one metric (NaN where missing or not finite)."""
    values = pd.to_numeric(summary[metric], errors="coerce").replace([np.inf, -np.inf], np.nan)
    frame = pd.DataFrame({"mesh": summary["mesh"].tolist(), "method": summary["method"].tolist(),
                          "v": values.tolist()})
    return frame.pivot_table(index="mesh", columns="method", values="v", aggfunc="first",
                             dropna=False)


def wins(summary, metric: str, ours: str, direction: str):
    """(meshes where ``ours`` has the best value of ``metric``, meshes counted, {mesh: best
    methods}). A mesh counts when ``ours`` and at least one other method have a finite value;
    ties count as wins (the tables bold them all)."""
    if summary is None or metric not in summary.columns or not len(summary):
        return 0, 0, {}
    table = wide(summary, metric)
    if ours not in table.columns:
        return 0, 0, {}
    rows = table[table[ours].notna() & (table.notna().sum(axis=1) >= 2)]
    best = rows.min(axis=1) if direction == "lower" else rows.max(axis=1)
    winners = {mesh: [m for m in rows.columns if rows.loc[mesh, m] == best[mesh]]
               for mesh in rows.index}
    return int((rows[ours] == best).sum()), len(rows), winners


def paper_share(tables, metrics, method="csf", direction="lower"):
    """The share of (model, measure) cells of the paper's own tables where ``method`` is best."""
    frame = pd.concat([paper_values(t) for t in tables])
    table = frame[frame["metric"].isin(metrics)].pivot_table(
        index=["table", "model", "metric"], columns="method", values="value")
    best = table.idxmin(axis=1) if direction == "lower" else table.idxmax(axis=1)
    return int((best == method).sum()), len(best)


def data_text(run, records, meshes) -> str:
    """Which data ``meshes`` are: ``"on 12 stand-ins"``, ``"on 3 of the paper's models and 2
    others"``."""
    if not meshes:
        return "on no mesh"
    meta = (run.meta or {}).get("meshes") or {}
    suites_meta = (run.meta or {}).get("suites")
    suite_of = dict(zip(records["mesh"], records["suite"])) if len(records) else {}
    models = paper_models(1) + paper_models(3)
    standins = paper = 0
    for mesh in meshes:
        if is_standin(suite_of.get(mesh, ""), meta.get(mesh), suites_meta):
            standins += 1
        elif paper_model(mesh, meta.get(mesh), models):
            paper += 1
    others = len(meshes) - standins - paper
    parts = [f"{paper} of the paper's models" if paper else "",
             f"{standins} stand-in{'s' if standins != 1 else ''} (not the paper's models)"
             if standins else "",
             f"{others} other mesh{'es' if others != 1 else ''} (not in the paper)"
             if others else ""]
    return "on " + " and ".join(p for p in parts if p)
