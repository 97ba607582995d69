"""Quality gate (dogfooding `remeshbench compare`): our own methods on the quick suite must not
get worse than the committed baseline tests/baselines/quick-ours beyond TOLERANCES.

The run goes through the CLI (`python -m remeshbench run --suite quick ...`), the way a user runs
it, so the gate holds for whichever runner writes the run (legacy results.json or a run
directory). Only deterministic quality metrics are gated -- two runs on one machine give
bit-identical values, independent of the thread count (checked when the gate was set up) -- so
the tolerances are not there to absorb noise but to let a deliberate small trade-off through.
Timing is never gated here (too noisy on shared CI machines).

Regenerate the baseline on purpose (after a change whose effect you accept), then commit it:

    scripts/update-baseline          # = python tests/test_quality_gate.py --update
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
BASELINE = HERE / "baselines" / "quick-ours"
METHODS = ("csf", "csf-authors-code", "isotropic-ours", "adaptive-dunyach")
SUITE = "quick"
#: Gated quality metrics; everything else in the baseline is context.
QUALITY = ("Q_min", "Q_avg", "Hd", "vertices")
#: Validity fields: any worsening fails (no tolerance: they are counts and booleans).
VALIDITY = ("edge_manifold", "vertex_manifold", "watertight", "euler_kept", "nan_vertices",
            "bad_index_faces", "nonmanifold_edges", "nonmanifold_vertices", "degenerate_faces",
            "duplicate_faces", "orientation_errors")
#: metric -> threshold text (compare's METRIC=VALUE[%] syntax); see docs/track-regressions.md.
TOLERANCES = {"Q_min": "0.02", "Q_avg": "0.005", "Hd": "10%", "vertices": "5%"}


def run_quick(out: Path) -> Path:
    """Run METHODS on the quick suite through the CLI into ``out`` (a fresh directory)."""
    from remeshbench.bench.isolation import child_environment

    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "remeshbench", "run", "--suite", SUITE,
           "--methods", ",".join(METHODS), "--out", str(out)]
    # cwd outside the checkout and the imported package first on PYTHONPATH: the child runs
    # the same remeshbench as this process (installed in CI, the work tree in development).
    proc = subprocess.run(cmd, cwd=out.parent, env=child_environment(), capture_output=True,
                          text=True, timeout=1800)
    if proc.returncode != 0:
        # a run whose records are written is still judged (e.g. only its report failed);
        # compare says what failed in it
        from remeshbench.results import load_run
        from remeshbench.errors import RemeshError

        try:
            if len(load_run(out).records):
                return out
        except RemeshError:
            pass
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    return out


def gate(new_run):
    """Compare ``new_run`` with the baseline on the gated metrics."""
    from remeshbench.bench.compare import compare_runs, parse_threshold

    thresholds = dict(parse_threshold(f"{m}={v}") for m, v in TOLERANCES.items())
    # a version bump is compared anyway (and marked): it must not switch the gate off; a task
    # of the baseline missing from the new run fails it, as it fails any user's compare
    return compare_runs(BASELINE, new_run, thresholds=thresholds, metrics=QUALITY + VALIDITY)


@pytest.mark.slow
def test_quick_suite_quality_not_worse_than_baseline(tmp_path):
    from remeshbench.bench.compare_report import render_markdown

    if not (BASELINE / "records.csv").exists():
        pytest.fail(f"no baseline at {BASELINE}; create it with scripts/update-baseline")
    comparison = gate(run_quick(tmp_path / "run"))
    # compare itself fails on a worse metric, a new failure, a baseline task missing from the
    # run, a task the baseline does not have, and an unfinished run
    assert not comparison.failed, (
        "quality regression against tests/baselines/quick-ours (if intended: "
        "scripts/update-baseline and commit)\n" + render_markdown(comparison))


def _doctored(tmp_path, **changes):
    """The baseline itself with ``changes`` (metric -> delta) applied to its first csf task."""
    from remeshbench.results import RunWriter, load_run

    base = load_run(BASELINE)
    writer = RunWriter(tmp_path / "doctored")
    writer.write_meta({k: v for k, v in base.meta.items() if k != "schema"})
    first = True
    for record in base.records.to_dict("records"):
        record = {k: v for k, v in record.items() if v == v}  # NaN -> empty
        if first and record["method"] == "csf":
            for metric, delta in changes.items():  # "+6%": relative, else absolute
                record[metric] = (record[metric] * (1 + float(delta[:-1]) / 100)
                                  if isinstance(delta, str) else record[metric] + delta)
            first = False
        writer.append(record)
    return tmp_path / "doctored"


@pytest.mark.parametrize("changes, fails", [
    ({}, False),
    ({"Q_min": -0.01}, False),          # inside the 0.02 tolerance
    ({"Q_min": -0.03}, True),
    ({"Q_min": +0.03}, False),          # better is never a failure
    ({"Q_avg": -0.006}, True),
    ({"Hd": "+12%"}, True),             # past the 10 % threshold of Hd
    ({"Hd": "+7%"}, False),             # inside it
    ({"vertices": "+6%"}, True),        # a 6 % drift of the count, past the 5 % threshold
    ({"vertices": "+3%"}, False),       # 3 % passes
    ({"edge_manifold": -1}, True),      # validity: no tolerance
    ({"degenerate_faces": 1}, True),
])
def test_gate_tolerances_on_a_doctored_baseline(tmp_path, changes, fails):
    from remeshbench.bench.compare_report import render_markdown

    comparison = gate(_doctored(tmp_path, **changes))
    assert comparison.failed == fails, render_markdown(comparison)
    assert not [e for e in comparison.entries if e.mark in ("missing", "new")]


def test_gate_fails_when_a_baseline_task_is_missing(tmp_path):
    from remeshbench.results import RunWriter, load_run

    base = load_run(BASELINE)
    writer = RunWriter(tmp_path / "short")
    writer.write_meta({k: v for k, v in base.meta.items() if k not in ("schema", "tasks_total")})
    for record in base.records.to_dict("records")[1:]:  # the first task dropped
        writer.append({k: v for k, v in record.items() if v == v})
    comparison = gate(tmp_path / "short")
    assert comparison.failed and [e.mark for e in comparison.entries].count("missing") == 1


def update_baseline(out: Path = BASELINE) -> int:
    import tempfile

    from remeshbench.bench.compare import write_baseline

    with tempfile.TemporaryDirectory(prefix="remeshbench-baseline-") as tmp:
        run = run_quick(Path(tmp) / "run")
        return write_baseline(run, out, QUALITY + VALIDITY)


if __name__ == "__main__":
    if sys.argv[1:] != ["--update"]:
        sys.exit(f"usage: python {Path(__file__).name} --update   (regenerates {BASELINE})")
    count = update_baseline()
    print(f"wrote {count} records to {BASELINE}; review `git diff` and commit")
