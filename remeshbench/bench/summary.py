"""Summaries across meshes that compare like with like: the common successful meshes.

A per-method median over "every mesh where the method worked" compares each method on its own
subset: a method that fails on the hard meshes looks better than one that gets through them.
Every cross-mesh summary (the terminal summary of ``remeshbench run``, the report's leaderboard,
the claims, ``remeshbench history``) takes its medians over the *common successful meshes*
instead: the cases where every compared method is ``ok``, and puts each method's failures beside
them. This module is the one place that decides which those are.

- A *case* is one ``(group, mesh, target_vertices)``: what every method was asked to do.
- A method is ``ok`` on a case when all its records there (its repeats and seeds) are ``ok``; a
  case where it has no record at all counts as ``not run``.
- The *compared* methods are the given ones (default: every method in the records) that are
  ``ok`` on at least one case; a method with no ``ok`` case at all (unavailable here, or failing
  everywhere) would empty the common set, so it is listed as not compared, with its failures.
- A method's *failures* are its cases that are not ``ok``, counted by the status of the first
  record that is not (``not run`` for a missing one).
"""

from __future__ import annotations

import dataclasses
from collections import Counter

from ..results import Status

__all__ = ["CASE_COLUMNS", "NOT_RUN", "CommonMeshes", "case_keys", "common_meshes",
           "common_medians", "failures_text"]

#: What makes one case of a comparison.
CASE_COLUMNS = ("group", "mesh", "target_vertices")
#: The failure name of a case where a method has no record.
NOT_RUN = "not run"


@dataclasses.dataclass
class CommonMeshes:
    """The common successful meshes of a set of records.

    Attributes
    ----------
    methods : list of str
        The compared methods, in order of first appearance.
    not_compared : dict
        Method -> why it is left out of the common set (it has no ``ok`` case).
    cases : list of tuple
        The case keys (:data:`CASE_COLUMNS` values) where every compared method is ``ok``.
    total : int
        Every case any of the methods has a record on.
    failures : dict
        Method -> Counter of status -> number of cases where the method is not ``ok``.
    by : tuple of str
        The case columns.
    unit : str
        The column naming the compared things (``method``).
    """

    methods: list
    not_compared: dict
    cases: list
    total: int
    failures: dict
    by: tuple = CASE_COLUMNS
    unit: str = "method"

    def mask(self, frame):
        """Boolean Series over ``frame``: the ``ok`` records of compared methods on common
        cases."""
        keys = case_keys(frame, self.by)
        common = set(self.cases)
        return (keys.isin(common) & frame[self.unit].isin(self.methods)
                & (frame["status"] == "ok"))

    def note(self, noun: str = "methods") -> str:
        """One sentence saying what the medians are over (for a caption or a footer)."""
        text = (f"medians over the {len(self.cases)} of {self.total} meshes where all "
                f"{len(self.methods)} compared {noun} are ok (common successful meshes); "
                "failures: a method's meshes that are not ok, by status")
        if self.not_compared:
            text += "; not compared (no ok result): " + ", ".join(
                f"{m} ({why})" for m, why in self.not_compared.items())
        return text


def case_keys(frame, by=CASE_COLUMNS):
    """One hashable case key per row (a Series of tuples)."""
    import pandas as pd

    if not len(frame):
        return pd.Series([], dtype=object, index=frame.index)
    columns = [frame[c] if c in frame.columns else pd.Series([""] * len(frame), index=frame.index)
               for c in by]
    # NaN != NaN would make a target-less case never equal to itself: a fixed stand-in instead
    values = [c.where(c.notna(), "") if c.dtype != object else c.fillna("") for c in columns]
    return pd.Series(list(zip(*values)), index=frame.index, dtype=object)


def common_meshes(records, methods=None, *, by=CASE_COLUMNS, unit: str = "method"
                  ) -> CommonMeshes:
    """The common successful meshes of ``records``.

    Parameters
    ----------
    records : pandas.DataFrame
        Records (``load_run(...).records`` or a part); needs ``status``, ``unit`` and the case
        columns (a missing case column counts as one value).
    methods : list of str, optional
        The methods to compare (default: every ``unit`` value in the records, in order).
    by : tuple of str
        Case columns.
    unit : str
        The column of the compared things.

    Returns
    -------
    CommonMeshes
    """
    by = tuple(by)
    present = list(dict.fromkeys(records[unit].tolist())) if len(records) else []
    wanted = list(dict.fromkeys(methods)) if methods is not None else present
    frame = records[records[unit].isin(wanted)] if len(records) else records
    keys = case_keys(frame, by)
    all_cases = list(dict.fromkeys(keys.tolist()))
    ok_on: dict = {m: set() for m in wanted}
    failures: dict = {m: Counter() for m in wanted}
    seen: dict = {m: set() for m in wanted}
    if len(frame):
        for (method, key), statuses in frame["status"].groupby([frame[unit], keys], sort=False):
            seen[method].add(key)
            bad = [s for s in statuses.tolist() if s != "ok"]
            if bad:
                failures[method][bad[0]] += 1
            else:
                ok_on[method].add(key)
    not_compared = {}
    for m in wanted:
        missing = len(all_cases) - len(seen[m])
        if missing:
            failures[m][NOT_RUN] += missing
        if not ok_on[m]:
            statuses = sorted(failures[m])
            not_compared[m] = ("unavailable" if statuses == ["unavailable"] else
                               "no record" if not seen[m] else "no ok result")
    compared = [m for m in wanted if m not in not_compared]
    common = [k for k in all_cases if all(k in ok_on[m] for m in compared)] if compared else []
    return CommonMeshes(compared, not_compared, common, len(all_cases), failures, by, unit)


def common_medians(records, metrics, methods=None, *, by=CASE_COLUMNS, unit: str = "method"):
    """Per method: the median of each metric over the common successful meshes (first the
    median of the method's records on a case, then over the cases), its ``ok`` and failure
    counts.

    Parameters
    ----------
    records : pandas.DataFrame
    metrics : list of str
        Metric columns (a missing column gives NaN).
    methods, by, unit
        As :func:`common_meshes`.

    Returns
    -------
    (pandas.DataFrame, CommonMeshes)
        One row per method (compared first, in order, then the not compared): ``unit``,
        ``cases`` (cases with a record), ``ok`` (ok cases), ``failed`` (cases not ok),
        ``failures`` (Counter), ``compared`` (bool), ``common`` (common cases), then the
        metrics.
    """
    import pandas as pd

    selection = common_meshes(records, methods, by=by, unit=unit)
    part = records[selection.mask(records)] if len(records) else records
    keys = case_keys(part, by)
    medians = {}
    for metric in metrics:
        if metric in part.columns and len(part):
            values = pd.to_numeric(part[metric], errors="coerce")
            per_case = values.groupby([part[unit], keys], sort=False).median()
            medians[metric] = per_case.groupby(level=0, sort=False).median()
    rows = []
    for method in selection.methods + list(selection.not_compared):
        fails = selection.failures.get(method, Counter())
        failed = sum(n for s, n in fails.items() if s != NOT_RUN)
        ran = selection.total - fails.get(NOT_RUN, 0)
        compared = method in selection.methods
        row = {unit: method, "cases": ran, "ok": ran - failed, "failed": failed,
               "failures": fails, "compared": compared,
               "common": len(selection.cases) if compared else 0}
        for metric in metrics:
            series = medians.get(metric)
            row[metric] = (float(series[method]) if series is not None and method in series.index
                           and compared else float("nan"))
        rows.append(row)
    columns = [unit, "cases", "ok", "failed", "failures", "compared", "common", *metrics]
    return pd.DataFrame(rows, columns=columns), selection


def failures_text(failures: Counter, *, empty: str = "-") -> str:
    """``"1 invalid_output, 2 timeout"`` (most frequent first), ``empty`` when none."""
    if not failures:
        return empty
    return ", ".join(f"{n} {status}" for status, n in failures.most_common() if n)
