"""What another CPU limit would have given, read from a finished run's records: for each limit,
the CPU seconds the tasks would use, the wall time on the run's cores, and how many tasks would
end ``timeout`` -- so that choosing the default preset's limit is a decision made on numbers.

    python benchmarks/limit_whatif.py RUN_DIR [--limits 4,8,12,16,32,120]

A projection, not a measurement: a task that used ``c`` CPU seconds (``cpu_seconds``) is assumed to
cost ``min(c, L)`` under a limit ``L`` and to be ``timeout`` when ``c > L``; a task that already
timed out at the run's limit ``L0`` is assumed to need more than ``L0`` (so it costs ``L`` for
``L <= L0`` and is unknown -- counted as needing ``L`` -- above). Metrics' CPU is counted only
for tasks that would still give a mesh. Wall time = (tasks' CPU + metrics' CPU) / cores, the
run's measured packing aside. Counts, per method, the tasks that would change status against
the run's own limit.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from remeshbench.bench.limits import recorded_cpu_limits  # noqa: E402
from remeshbench.results import load_run  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("run")
    parser.add_argument("--limits", default="4,8,12,16,32,120")
    args = parser.parse_args()
    run = load_run(args.run)
    records = run.records
    limits = sorted({float(x) for x in args.limits.split(",")})
    own = recorded_cpu_limits(run.meta)
    base = max(own.values()) if own else float("nan")
    cores = ((run.meta.get("environment") or {}).get("cores")) or 2
    cpu = records["cpu_seconds"].fillna(0.0)
    evals = records["eval_seconds"].fillna(0.0)
    timed_out = records["status"] == "timeout"
    gave_mesh = records["status"].isin(["ok", "target_not_reached", "invalid_output"])
    print(f"{args.run}: {len(records)} tasks, own limit {base:g} CPU s, {int(timed_out.sum())} "
          f"timeouts, {cores} cores")
    print(f"{'limit':>7} {'task CPU':>9} {'metrics':>8} {'wall':>8} {'timeouts':>9} {'results':>8}")
    for limit in limits:
        over = timed_out | (cpu > limit)
        task_cpu = cpu.where(~over, limit).sum()  # a timeout at the run's limit is in `over`
        metrics = evals[gave_mesh & ~over].sum()
        wall = (task_cpu + metrics) / cores
        note = " (above the run's limit: its timeouts counted at the limit, status unknown)" \
            if limit > base else ""
        print(f"{limit:>6g}s {task_cpu:>8.0f}s {metrics:>7.0f}s {wall / 60:>6.1f}min "
              f"{int(over.sum()):>9} {int((gave_mesh & ~over).sum()):>8}{note}")
    for limit in limits:
        if limit >= base:
            continue
        lost = records[gave_mesh & (cpu > limit)]
        if len(lost):
            counts = lost.groupby("method", sort=False).size()
            print(f"under {limit:g} s, {len(lost)} more would time out: "
                  + ", ".join(f"{m} {n}" for m, n in counts.items()))


if __name__ == "__main__":
    main()
