"""The result store: one self-describing run directory per benchmark run (asv/pyperf style).

A run directory holds (schema ``remeshbench.run/2``, documented in docs/results-format.md):

``run.json``
    ``{"schema", "spec", "environment", "started", "finished", "meshes", "mesh_failures",
    "tasks_total", "notes"}``: the run specification, everything needed to say whether two runs
    are comparable (:func:`remeshbench.bench.environment.capture_environment`), and each input's
    metadata (source, checksums, topology, preparation) keyed by mesh id. Rewritten atomically.
``records.csv``
    One row per finished task, appended (flushed and fsync'ed) as tasks finish, so a killed run
    loses only the tasks in flight. Columns: :func:`~remeshbench.results.columns.record_columns`
    (nested values as JSON text). A partly written last line (the process was killed mid-write)
    is ignored on load.
``records.parquet``
    The same table, written at the end of every run (pyarrow is a dependency): numbers as
    float64, text as strings, the nested columns as the CSV's JSON text, so that
    ``load_run(run_dir / "records.parquet")`` gives the frame ``load_run(run_dir)`` gives.

:class:`RunWriter` writes a run directory, :func:`load_run` reads one; the single-file
``results.json`` of schema ``remeshbench.results/1`` (before run directories) is read by
:mod:`remeshbench.results.legacy`, through :func:`load_run`.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import os
import shutil
from pathlib import Path

from .._json import jsonable
from ..errors import InvalidInputError, ResultStoreError
from .columns import JSON_COLUMNS, record_columns
from .legacy import legacy_records
from .outputs import OutputKeeper

__all__ = ["RUN_SCHEMA", "RunWriter", "RunData", "load_run", "write_json_atomic", "MIN_FREE_MB",
           "spec_method_labels"]

RUN_SCHEMA = "remeshbench.run/2"

#: Free space (MB) a run directory's device must have before a run starts.
MIN_FREE_MB = 50.0

def write_json_atomic(path, document) -> Path:
    """Write JSON to ``path`` through a temporary file and a rename: never a half-written file.

    Raises
    ------
    ResultStoreError
        The file cannot be written (the previous version, if any, is left as it was).
    """
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(tmp, "w") as fh:
            fh.write(json.dumps(jsonable(document, nan_to_none=True), indent=1))
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise ResultStoreError(f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def _cell(column: str, value):
    if column in JSON_COLUMNS or column == "params":
        return json.dumps(jsonable(value if value is not None else {}, nan_to_none=True),
                          sort_keys=True)
    if value is None:
        return ""
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str) and ("\n" in value or "\r" in value):
        # one record = one physical line, so a write cut by SIGKILL is recognised by its missing
        # newline (a multi-line error message would otherwise span lines)
        return " | ".join(part for part in value.replace("\r", "\n").split("\n") if part)
    return value


class RunWriter:
    """Writes one run directory: ``run.json`` and appended ``records.csv`` rows.

    Parameters
    ----------
    path : path-like
        The run directory; created (with parents) at once, so a bad output path fails before the
        first task.
    resume : bool
        Keep existing records (their task keys are in :attr:`done`); otherwise an existing
        ``records.csv`` is an error, so no finished run is overwritten by accident.

    min_free_mb : float
        Refuse to start with less free space than this where the run is written.
    keep_outputs : bool
        Keep the output and original meshes a record carries (:mod:`.outputs`); False drops
        them.

    Raises
    ------
    ResultStoreError
        The directory cannot be created or written, or its device has less than ``min_free_mb``
        free.
    InvalidInputError
        The directory holds records and ``resume`` is False.
    """

    def __init__(self, path, *, resume: bool = False, min_free_mb: float = MIN_FREE_MB,
                 keep_outputs: bool = True):
        self.path = Path(path)
        self.outputs = OutputKeeper(self.path, keep_outputs)
        self.records_path = self.path / "records.csv"
        self.columns = record_columns()
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            probe = self.path / ".write-probe"
            probe.write_text("")
            probe.unlink()
        except OSError as exc:
            raise ResultStoreError(f"output directory {self.path} is not writable: "
                                   f"{exc.strerror or exc}") from None
        free_mb = shutil.disk_usage(self.path).free / 2**20
        if free_mb < min_free_mb:
            raise ResultStoreError(f"only {free_mb:.1f} MB free where the run would be written "
                                   f"({self.path}); at least {min_free_mb:g} MB are needed: free "
                                   "space or choose another --out")
        self.done: set[str] = set()
        if self.records_path.exists() and self.records_path.stat().st_size > 0:
            if not resume:
                raise InvalidInputError(
                    f"{self.path} already holds a run (records.csv); use --resume to continue it "
                    "or choose another --out")
            existing = _read_records_csv(self.records_path)
            self.columns = list(existing[0].keys()) if existing else self.columns
            self.done = {r["task_key"] for r in existing}
            _truncate_partial_last_line(self.records_path)
        else:
            with open(self.records_path, "w", newline="") as fh:
                csv.writer(fh).writerow(self.columns)
                fh.flush()
                os.fsync(fh.fileno())

    def write_meta(self, meta: dict) -> None:
        """(Re)write ``run.json`` atomically with ``meta`` (schema added)."""
        write_json_atomic(self.path / "run.json", {"schema": RUN_SCHEMA, **meta})

    def append(self, record: dict) -> None:
        """Append one task's record (missing columns are empty; unknown keys are an error), then
        keep the meshes it carries (:mod:`.outputs`)."""
        output, original = self.outputs.pop(record)
        unknown = set(record) - set(self.columns)
        if unknown:
            raise InvalidInputError(f"record has columns the store does not know: {sorted(unknown)}")
        buf = io.StringIO()
        csv.writer(buf).writerow([_cell(c, record.get(c)) for c in self.columns])
        line = buf.getvalue().encode()
        try:
            with open(self.records_path, "ab") as fh:
                fh.write(line)
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:
            _truncate_partial_last_line(self.records_path)  # never leave half a record behind
            raise ResultStoreError(f"cannot append to {self.records_path}: "
                                   f"{exc.strerror or exc}; the records written before are intact "
                                   "(continue with --resume once there is room)") from None
        if record.get("task_key"):
            self.done.add(record["task_key"])
        self.outputs.save(record, output, original)

    def write_parquet(self) -> Path:
        """``records.parquet`` beside the CSV, rewritten from it (through a temporary file and a
        rename): the table :func:`load_run` reads, with the nested columns (``params`` and
        :data:`JSON_COLUMNS`) kept as the CSV's JSON text -- pyarrow cannot store a column of
        dicts that are often empty.

        Raises
        ------
        ResultStoreError
            pyarrow is missing or the file cannot be written; ``records.csv`` is intact.
        """
        out = self.path / "records.parquet"
        tmp = out.with_name(out.name + ".tmp")
        try:
            if self.records_path.stat().st_size > PARQUET_IN_CHILD_BYTES:
                _parquet_in_child(self.records_path, tmp)
            else:
                _write_parquet_file(self.records_path, tmp)
            os.replace(tmp, out)
        except Exception as exc:  # noqa: BLE001 -- pyarrow's own errors too (ArrowException):
            # the records are all written, so the run must not end in a traceback here
            tmp.unlink(missing_ok=True)
            raise ResultStoreError(f"cannot write {out}: {type(exc).__name__}: {exc}; "
                                   f"{self.records_path.name} is intact (pyarrow is a dependency:"
                                   " pip install pyarrow)") from None
        return out


#: records.csv above this size is converted to parquet in a child process: pyarrow and the
#: whole decoded table cost the runner ~90 MB at 5,000 records, a peak its tasks never reach
#: (benchmarks/load_test.py --folder 5000: 363 MB while the tasks ran, 454 MB converting), and a
#: child gives that memory back when it ends. Smaller runs convert in process (a child costs
#: ~1 s of start-up).
PARQUET_IN_CHILD_BYTES = 8 * 2**20


def _write_parquet_file(records_csv, dest) -> None:
    """records.csv -> a parquet file at ``dest`` (the conversion of :meth:`write_parquet`)."""
    # start-up cost (~0.3 s): every task's worker imports this layer for Status
    import pyarrow  # noqa: F401  (pandas writes parquet through it)

    _parquet_frame(Path(records_csv)).to_parquet(dest, index=False)


def _parquet_in_child(records_csv: Path, dest: Path) -> None:
    """:func:`_write_parquet_file` in a child interpreter importing this same package."""
    import subprocess
    import sys

    package_root = str(Path(__file__).resolve().parents[2])
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([package_root, env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    code = ("import sys; from remeshbench.results.store import _write_parquet_file; "
            "_write_parquet_file(sys.argv[1], sys.argv[2])")
    proc = subprocess.run([sys.executable, "-c", code, str(records_csv), str(dest)], env=env,
                          capture_output=True, text=True)
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"the parquet conversion process exited {proc.returncode}: {tail}")


def _nested(column: str) -> bool:
    return column in JSON_COLUMNS or column == "params"


def _raw_frame(records_csv: Path):
    """The CSV's cells as text, one row per whole record line."""
    import pandas as pd  # start-up cost (~1 s): every task's worker imports this layer for Status

    rows = _read_records_csv(records_csv) if records_csv.exists() else []
    return pd.DataFrame(rows, columns=record_columns() if not rows else list(rows[0].keys()))


def _parquet_frame(records_csv: Path):
    """The decoded records with the nested columns put back as their JSON text."""
    raw = _raw_frame(records_csv)
    frame = _decode(raw.copy())
    for column in frame.columns:
        if _nested(column):
            frame[column] = [text if text else "{}" for text in raw[column].fillna("")]
    return frame


def _truncate_partial_last_line(path: Path) -> None:
    """Drop a last line without its newline (a write cut by SIGKILL) so appends stay aligned."""
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        with open(path, "r+b") as fh:
            fh.truncate(data.rfind(b"\n") + 1)


def _read_records_csv(path: Path) -> list[dict]:
    text = path.read_text()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]  # a partly written last line is not a record
    return list(csv.DictReader(io.StringIO(text)))


@dataclasses.dataclass
class RunData:
    """A loaded run.

    Attributes
    ----------
    path : Path
    meta : dict
        ``run.json`` (for a legacy file: its environment, config, meshes, mesh_failures).
    records : pandas.DataFrame
        One row per task with the columns of :func:`record_columns`; numeric columns as floats
        (NaN where empty), ``params``/JSON columns decoded to Python objects.
    """

    path: Path
    meta: dict
    records: object

    def describe(self) -> dict:
        """Where the run comes from, for a comparison or a history: ``path``, remeshbench
        ``version``, git ``commit`` (10 digits) and ``dirty``, ``date``, ``machine`` (cpu, cores,
        machine)."""
        env = self.meta.get("environment", {}) or {}
        git = env.get("git") or {}
        return {"path": str(self.path), "version": (env.get("packages") or {}).get("remeshbench", ""),
                "commit": (git.get("commit") or "")[:10], "dirty": git.get("dirty"),
                "date": env.get("timestamp") or self.meta.get("started") or "",
                "machine": {k: env.get(k) for k in ("cpu", "cores", "machine")}}


_TEXT_COLUMNS = {"task_key", "group", "suite", "mesh", "mesh_sha256", "method", "method_version", "status",
                 "error", "knob", "finished_at", "reason"}


def _decode(frame):
    for column in frame.columns:
        if _nested(column):
            frame[column] = [json.loads(x) if isinstance(x, str) and x else {} for x in frame[column]]
        elif column in _TEXT_COLUMNS:
            frame[column] = frame[column].fillna("").astype(str)
        else:
            converted = frame[column].replace({"true": 1.0, "false": 0.0, "": math.nan})
            try:
                frame[column] = converted.astype(float)
            except (TypeError, ValueError):
                frame[column] = frame[column].fillna("").astype(str)
    return frame


def load_run(path) -> RunData:
    """Load a run directory, its ``run.json``/``records.csv``, its ``records.parquet`` (the same
    frame as the CSV gives), or a legacy ``results.json``.

    Raises
    ------
    InvalidInputError
        Nothing loadable at ``path`` (the message says what was looked for).
    """
    path = Path(path)
    if path.is_dir():
        if (path / "records.csv").exists() or (path / "run.json").exists():
            run_dir = path
        elif (path / "results.json").exists():
            return _load_legacy(path / "results.json")
        else:
            raise InvalidInputError(f"{path}: no run.json, records.csv or results.json in it")
    elif path.name == "records.parquet":
        meta = _run_meta(path.parent)
        return RunData(path.parent, meta, _in_plan_order(_from_parquet(path), meta))
    elif path.name in ("run.json", "records.csv"):
        run_dir = path.parent
    elif path.suffix == ".json" and path.exists():
        return _load_legacy(path)
    else:
        raise InvalidInputError(f"{path}: not a run directory or result file")
    meta = _run_meta(run_dir)
    return RunData(run_dir, meta, _in_plan_order(_decode(_raw_frame(run_dir / "records.csv")), meta))


def spec_method_labels(meta: dict) -> list:
    """The method labels of a run's ``run.json`` (``meta``), in the spec's order, each once."""
    labels = [m.get("label") for entries in ((meta or {}).get("methods") or {}).values()
              for m in entries if isinstance(m, dict) and m.get("label")]
    return list(dict.fromkeys(labels))


def _in_plan_order(frame, meta: dict):
    """The records in the order of the run's spec (methods as listed, meshes as loaded, then
    group, target, repeat, seed; ties keep the file's order), not in the order the tasks
    finished: that order moves between two runs of one spec (two workers, a knob cache, a
    resume), and every table, figure and claim that lists methods or meshes in the order it
    meets them would move with it. ``finished_at`` keeps the time order."""
    if not len(frame) or "method" not in frame.columns:
        return frame
    methods = {label: i for i, label in enumerate(spec_method_labels(meta))}
    meshes = {mesh: i for i, mesh in enumerate(meta.get("meshes") or {})}
    keys = {"_method": [methods.get(m, len(methods)) for m in frame["method"]],
            "_mesh": [meshes.get(m, len(meshes)) for m in frame.get("mesh", [""] * len(frame))]}
    order = frame.assign(**keys)
    by = ["_method", "method", "_mesh"] + [c for c in ("mesh", "group", "target_vertices",
                                                      "repeat", "seed") if c in frame.columns]
    order = order.sort_values(by, kind="stable", na_position="last")
    return frame.loc[order.index].reset_index(drop=True)


def _run_meta(run_dir: Path) -> dict:
    """``run.json`` of a run directory ({} when absent)."""
    if not (run_dir / "run.json").exists():
        return {}
    try:
        meta = json.loads((run_dir / "run.json").read_text())
    except (OSError, ValueError) as exc:
        raise InvalidInputError(f"{run_dir / 'run.json'}: not readable JSON ({exc})") from None
    if meta.get("schema") != RUN_SCHEMA:
        raise InvalidInputError(f"{run_dir / 'run.json'}: not a {RUN_SCHEMA} file")
    return meta


def _from_parquet(path: Path):
    """The records of ``records.parquet``, decoded as :func:`load_run` decodes the CSV."""
    import pandas as pd  # start-up cost, as in load_run

    try:
        frame = pd.read_parquet(path)
    except (ImportError, OSError, ValueError) as exc:
        raise InvalidInputError(f"{path}: not a readable parquet file ({type(exc).__name__}: "
                                f"{exc})") from None
    for column in frame.columns:
        if _nested(column):
            frame[column] = [json.loads(x) if isinstance(x, str) and x else {} for x in frame[column]]
    return frame


def _load_legacy(path: Path) -> RunData:
    import pandas as pd  # start-up cost, as in load_run

    meta, records = legacy_records(path)
    columns = record_columns()
    frame = pd.DataFrame([[_cell(c, r.get(c)) for c in columns] for r in records], columns=columns)
    return RunData(path, meta, _decode(frame.astype(object)))
