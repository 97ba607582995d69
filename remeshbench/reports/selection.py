"""Which records feed which table or figure: groups, suite families, stand-ins, method order, and
one value per (mesh, method) when a task ran more than once.

Everything here is read from the run's records (``results.load_run(run_dir).records``) and its
``run.json``; nothing is computed that the records do not hold.
"""

from __future__ import annotations

import dataclasses
import math

import pandas as pd

from ..errors import InvalidInputError
from ..results import VALUE_STATUSES, Status
from ..results.store import spec_method_labels
from .paper_values import PAPER_METHOD_TITLES, paper_method

__all__ = ["VALUE_STATUSES", "QUALITY_GROUP", "TIMING_GROUP", "group_records", "timing_groups",
           "timing_records", "suite_family",
           "groups_text", "is_standin", "standin_suites", "method_order", "summarise", "finite",
           "short_error", "run_methods", "only_methods"]

# VALUE_STATUSES (results layer): statuses whose metrics are shown as numbers.
# ``target_not_reached`` is a usable mesh that missed the asked size (shown, with a footnote);
# ``invalid_output`` is the paper's "significant error" (shown as Nan, with the reason in a
# footnote). A parameter of every table.
QUALITY_GROUP = "quality"
TIMING_GROUP = "timing"


def finite(value) -> bool:
    """True for a real, finite number (not None, NaN, text)."""
    try:
        return value is not None and not isinstance(value, bool) and math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def group_records(records, group: str):
    """The records of one spec group, leniently.

    - Records without a ``group`` column (or with it empty everywhere: written by hand) count
      as all ``quality``.
    - No record of group ``quality`` (a user's spec named its sections otherwise): every record
      that is not of a timing group.
    - No record of group ``timing``: the groups whose name contains ``timing`` or ``scaling``.
    """
    if "group" not in records.columns or not (records["group"] != "").any():
        return records.iloc[0:0] if group != QUALITY_GROUP else records
    exact = records[records["group"] == group]
    if len(exact):
        return exact
    timing_like = records["group"].str.lower().str.contains("timing|scaling", regex=True)
    if group == QUALITY_GROUP:
        return records[~timing_like & (records["group"] != TIMING_GROUP)]
    if group == TIMING_GROUP:
        return records[timing_like]
    return exact


def timing_groups(run) -> list:
    """The run's timing groups: those its spec (run.json) marks ``timing = true``, in spec order
    (the paper preset has two: ``timing``, the paper's methods at 10k for Figure 16, and
    ``timing-grid``, our remesher's other output sizes for Table 5); [] when the spec says
    nothing (a legacy or hand-written run)."""
    spec = (run.meta or {}).get("spec")
    groups = spec.get("groups") if isinstance(spec, dict) else None
    if not isinstance(groups, dict):
        return []
    return [name for name, g in groups.items() if isinstance(g, dict) and g.get("timing")]


def timing_records(run, group: str | None = None):
    """The records that timing tables and figures read: those of ``group`` when given
    (:func:`group_records`), else those of every timing group of the run
    (:func:`timing_groups`), else :func:`group_records` of ``timing`` (by name)."""
    records = run.records
    if group is not None:
        return group_records(records, group)
    names = timing_groups(run)
    if names and "group" in records.columns:
        part = records[records["group"].isin(names)]
        if len(part):
            return part
    return group_records(records, TIMING_GROUP)


def groups_text(frame) -> str:
    """The groups of ``frame`` as text for a note (``'quality'``, ``'a', 'b'``)."""
    names = sorted(set(frame["group"].tolist())) if "group" in frame.columns and len(frame) else []
    return ", ".join(f"'{g}'" for g in names if g) or "(no group)"


def suite_family(suite: str) -> str:
    """``"shrec"`` (Tables 1-2), ``"modelnet"`` (Tables 3-4) or ``"other"``, from the suite name
    (``paper-shrec``, ``shrec-standin``, ``shrec`` ... all count as SHREC)."""
    name = str(suite).lower()
    if "shrec" in name:
        return "shrec"
    if "modelnet" in name:
        return "modelnet"
    return "other"


def _marked(value) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str):
        return "standin" in _norm(value)
    return False


def _norm(text: str) -> str:
    return str(text).lower().replace("-", "").replace("_", "").replace(" ", "").replace(
        "standsin", "standin")


#: Mesh ``source`` values of the real paper data sets (a mesh of a SHREC/ModelNet suite from any
#: other source, e.g. ``cgal`` or ``pymeshlab``, is a stand-in).
PAPER_SOURCES = ("shrec", "modelnet", "folder", "thingi10k", "")


def is_standin(suite: str, meta: dict | None, suites_meta: dict | None = None) -> bool:
    """Whether a mesh is a stand-in for the paper's data set, leniently. True when:

    - the suite name says so (``shrec-standin``, ``stand_in`` ...);
    - run.json's ``suites`` entry of the suite has a truthy ``standin_for`` (what
      ``datasets.Suite.info()`` records, e.g. ``paper-shrec`` run without a SHREC folder);
    - the mesh meta has a truthy key that says stand-in (``standin``, ``stand_in``,
      ``standin_for``, ``stands_in_for`` ...), or a ``role``/``kind``/``note``/``label`` value
      that does;
    - the suite is a SHREC or ModelNet one and the mesh's ``source`` is not one of
      :data:`PAPER_SOURCES` (a ``cgal/...`` mesh in ``paper-shrec`` is no SHREC model)."""
    if _marked(str(suite)):
        return True
    suite_info = (suites_meta or {}).get(suite) if isinstance(suites_meta, dict) else None
    if isinstance(suite_info, dict) and suite_info.get("standin_for"):
        return True
    meta = meta or {}
    for key, value in meta.items():
        if "standin" in _norm(key) and value not in (None, False, "", 0, "false", "no"):
            return True
    for key in ("role", "kind", "note", "label"):
        if _marked(meta.get(key)) if isinstance(meta.get(key), str) else False:
            return True
    source = meta.get("source")
    if isinstance(source, str) and suite_family(suite) != "other":
        return source.split("/")[0].lower() not in PAPER_SOURCES
    return False


def standin_suites(frame, meshes_meta: dict, suites_meta: dict | None = None) -> list[str]:
    """The suites of ``frame`` with at least one stand-in mesh, sorted."""
    found = set()
    for suite, mesh in set(zip(frame["suite"].tolist(), frame["mesh"].tolist())):
        if suite not in found and is_standin(suite, meshes_meta.get(mesh), suites_meta):
            found.add(suite or "(no suite)")
    return sorted(found)


def method_order(labels, *, paper_first: bool = True) -> list[str]:
    """Method labels in the paper's column order (Adaptive, CVT, Particle, Delaunay-GPU, Ours),
    other methods after them in their order of appearance, and our CSF variants last as the
    paper puts "Ours" last."""
    labels = list(dict.fromkeys(labels))
    if not paper_first:
        return labels
    rank = {name: i for i, name in enumerate(PAPER_METHOD_TITLES)}

    def key(item):
        index, label = item
        paper = paper_method(label)
        if paper == "csf" or label.startswith("csf"):
            return (2, rank.get(paper, 99), index)
        if paper is not None:
            return (0, rank[paper], index)
        return (1, 0, index)

    return [label for _, label in sorted(enumerate(labels), key=key)]


def run_methods(run) -> list:
    """Every method label of a run: run.json's method lists (spec order), then any other label
    of the records."""
    labels = spec_method_labels(run.meta)
    records = run.records
    return list(dict.fromkeys(labels + (records["method"].tolist() if len(records) else [])))


def only_methods(run, methods):
    """The run with only the records of ``methods`` (None: the run as it is).

    Raises
    ------
    InvalidInputError
        A label the run does not have (the message lists those it has).
    """
    if methods is None:
        return run
    wanted = [m.strip() for m in ([methods] if isinstance(methods, str) else methods)
              if m.strip()]
    known = run_methods(run)
    unknown = [m for m in wanted if m not in known]
    if unknown or not wanted:
        raise InvalidInputError(f"--methods: {', '.join(unknown) or '(none given)'} not in this "
                                f"run; its methods: {', '.join(known)}")
    records = run.records[run.records["method"].isin(wanted)]
    return dataclasses.replace(run, records=records.reset_index(drop=True))


def short_error(text: str, limit: int = 160) -> str:
    """The first line of an error message, cut to ``limit`` characters."""
    line = str(text or "").strip().splitlines()[0] if str(text or "").strip() else ""
    return line if len(line) <= limit else line[: limit - 1] + "…"


def summarise(frame, metrics, *, value_statuses=VALUE_STATUSES, by=("mesh", "method")):
    """One row per ``by`` key: the median of each metric over the records with a value status,
    and the status, error, suite and ``reason`` of the record that speaks for the key (an ``ok``
    record if any, else another record with a value status, else the first record), with the
    number of records.

    Parameters
    ----------
    frame : pandas.DataFrame
        Records (a subset of ``load_run(...).records``).
    metrics : list of str
        Metric columns to aggregate; a missing column gives NaN.

    Returns
    -------
    pandas.DataFrame
        Columns ``by`` + ``suite, status, error, reason, n`` + metrics, keys in order of first
        appearance.
    """
    by = list(by)
    columns = by + ["suite", "status", "error", "reason", "n"] + list(metrics)
    if not len(frame):
        return pd.DataFrame(columns=columns)
    work = frame.copy()
    for column in ("suite", "error", "reason"):
        if column not in work.columns:
            work[column] = ""
    good = work["status"].isin(value_statuses)
    # vectorised (a ModelNet run has ~10^5 records): the speaking record is the first after a
    # stable sort by priority, the metrics the group medians of the records with a value status
    work["_priority"] = (~good).astype(int) + (work["status"] != Status.OK).astype(int)
    work["_order"] = range(len(work))
    first = (work.sort_values(["_priority", "_order"], kind="stable")
             .groupby(by, sort=False).first()[["suite", "status", "error", "reason"]])
    order = work.groupby(by, sort=False)["_order"].min()
    sizes = work.groupby(by, sort=False).size().rename("n")
    values = {}
    for metric in metrics:
        if metric in work.columns:
            numeric = pd.to_numeric(work[metric], errors="coerce").where(good)
            values[metric] = numeric.groupby([work[b] for b in by], sort=False).median()
    out = first.join(sizes).join(pd.DataFrame(values)) if values else first.join(sizes)
    out = out.loc[order.sort_values().index].reset_index()
    out["error"] = [short_error(e) for e in out["error"]]
    out["reason"] = out["reason"].fillna("").astype(str)
    for metric in metrics:
        if metric not in out.columns:
            out[metric] = float("nan")
    return out[columns]
