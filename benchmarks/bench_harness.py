"""The harness itself: per-task overhead, and the quick and builtin suites with every method, first
run and rerun with the knob cache, with the time of each phase summed over the tasks.

    python benchmarks/bench_harness.py [--suites quick,builtin] [--jobs 2] [--out DIR]
                                       [--baseline RUN_DIR] [--overhead-tasks 10] [--no-rerun]

1. **Overhead per task** on a 10k-vertex sphere: ``--overhead-tasks`` tasks of each of qem-fast,
   csf and a do-nothing plug-in through the runner (local pool), warm (fork servers) and, in the
   same run, cold (``REMESHBENCH_FORKSERVER=0``: a fresh interpreter per task, as before). The
   overhead of a task is ``task_seconds - search_seconds - eval_seconds``: everything but the
   method's runs and the metrics (process start, input and output transfer, output checks).
   Target: median < 0.25 s warm.
2. **Suites**: ``remeshbench run --suite S`` with every available method (the README's main job
   is ``builtin``), as the CLI runs it, into ``--out``: first run with an empty knob cache
   (a private file), then the same command again with the cache the first run wrote (the
   regression-tracking case). For each: wall time, the machine's load average during the run,
   tasks, tries, statuses, and the phases of ``run.json`` (start-up, load, search tries, final
   runs, metrics, write) summed over the tasks, with the CPU seconds of the task processes.
   Targets: builtin < 12 min first run, < 6 min rerun; quick < 3 min.
3. With ``--baseline RUN_DIR`` (a quick-suite run of an earlier version): one more quick run
   under the baseline's limits (its ``timeout``; no knob cache), and whether every metric column
   of each method's records is identical to the baseline's.

Prints the environment (date, commit, machine, load) first. Timings on a shared machine are
indicative: rely on the ratios (warm / cold, rerun / first run) and the CPU seconds.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import environment_line  # noqa: E402

TARGETS = {"quick": (180, None), "builtin": (720, 360)}  # seconds: first run, rerun


class LoadSampler:
    """The 1-minute load average, sampled every few seconds while a block runs."""

    def __init__(self, every: float = 5.0):
        self.every, self.samples = every, []
        self._stop = threading.Event()

    def __enter__(self):
        def loop():
            while not self._stop.is_set():
                self.samples.append(os.getloadavg()[0])
                self._stop.wait(self.every)

        self._thread = threading.Thread(target=loop, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()

    def describe(self) -> str:
        if not self.samples:
            return "?"
        return f"{statistics.mean(self.samples):.1f} (max {max(self.samples):.1f})"


def _env(cache: Path, **extra) -> dict:
    from remeshbench.bench.isolation import child_environment

    env = child_environment()
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), env["PYTHONPATH"]])
    env["REMESHBENCH_KNOB_CACHE"] = str(cache)
    env.update(extra)
    return env


def overhead(n_tasks: int, jobs: int, workdir: Path) -> dict:
    """Per-task overhead through the runner on a 10k mesh, warm and cold, in one run."""
    from remeshbench.bench import runner
    from remeshbench.results import load_run
    from remeshbench.datasets import procedural

    sys.path.insert(0, str(HERE))
    os.environ["PYTHONPATH"] = os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])
    v, f = procedural.sphere(10000)
    out = {}
    for mode in ("warm", "cold"):
        os.environ["REMESHBENCH_FORKSERVER"] = "1" if mode == "warm" else "0"
        plan = runner.plan_for_meshes([("sphere-10k", v, f)],
                                      ["qem-fast", "csf", "_identity_method:Identity"],
                                      targets=[5000], seeds=list(range(n_tasks)), samples=20000,
                                      window=[])
        plan.spec.jobs, plan.spec.knob_cache = jobs, False
        run_dir = runner.execute(plan, workdir / f"overhead-{mode}", tty=False,
                                 progress_stream=open(os.devnull, "w"))
        rec = load_run(run_dir).records
        ov = rec["task_seconds"] - rec["search_seconds"] - rec["eval_seconds"].fillna(0)
        child = rec["wall_seconds"] - rec["search_seconds"]
        out[mode] = {"median": float(ov.median()), "p90": float(ov.quantile(0.9)),
                     "child_median": float(child.median()),
                     "cpu_median": float(rec["cpu_seconds"].median()),
                     "per_method": {m: float(ov[rec["method"] == m].median())
                                    for m in sorted(set(rec["method"]))},
                     "eval_median": float(rec["eval_seconds"].median()),
                     "statuses": sorted(set(rec["status"]))}
    os.environ.pop("REMESHBENCH_FORKSERVER", None)
    return out


def run_suite(suite: str, out: Path, cache: Path, jobs: int, *extra: str) -> dict:
    """``remeshbench run --suite SUITE`` (every available method) as a user runs it."""
    import pandas as pd

    cmd = [sys.executable, "-m", "remeshbench", "run", "--suite", suite, "--out", str(out),
           "--jobs", str(jobs), "--no-report", *extra]
    with LoadSampler() as load:
        t = time.perf_counter()
        proc = subprocess.run(cmd, env=_env(cache), capture_output=True, text=True)
        wall = time.perf_counter() - t
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    meta = json.loads((out / "run.json").read_text())
    rec = pd.read_csv(out / "records.csv")
    ran = rec[rec["status"] != "unavailable"]
    return {"suite": suite, "wall": wall, "load": load.describe(), "tasks": len(rec),
            "methods": rec["method"].nunique(), "tries": int(ran["tries"].sum()),
            "statuses": rec["status"].value_counts().to_dict(),
            "cpu": float(ran["cpu_seconds"].sum()), "phases": meta.get("phases", {}),
            "hints": meta.get("knob_cache", {}).get("hints", 0),
            "timeouts": sorted(f"{r.mesh.split('/')[-1]}:{r.method}"
                               for r in ran.itertuples() if r.status == "timeout")}


def same_metrics(a_dir: Path, b_dir: Path) -> dict:
    """Per method: whether every metric column (and the status) is identical in two runs."""
    import pandas as pd

    from remeshbench.metrics import METRICS

    key = ["mesh", "method", "target_vertices", "seed", "repeat"]
    a = pd.read_csv(a_dir / "records.csv").set_index(key)
    b = pd.read_csv(b_dir / "records.csv").set_index(key)
    cols = [c for c in METRICS if c in a.columns and c in b.columns and c != "reason"] + ["status"]
    verdict: dict = {}
    for k in a.index:
        method = k[1]
        if k not in b.index:
            verdict[method] = False
            continue
        for c in cols:
            x, y = a.loc[k, c], b.loc[k, c]
            same = x == y or (isinstance(x, float) and isinstance(y, float)
                              and math.isnan(x) and math.isnan(y))
            verdict[method] = verdict.get(method, True) and bool(same)
    return verdict


def _phase_table(runs: list) -> str:
    names = ["startup", "load", "search_tries", "final_run", "ended_by_limit", "metrics", "write"]
    head = ("| run | wall | load avg | tasks | tries | CPU of tasks | CPU of metrics | "
            + " | ".join(names) + " | hints |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for label, r in runs:
        ph = r["phases"]
        lines.append(f"| {label} | {r['wall'] / 60:.1f} min | {r['load']} | {r['tasks']} | "
                     f"{r['tries']} | {r['cpu']:.0f} s | {ph.get('metrics_cpu', float('nan')):.0f} s | "
                     + " | ".join(f"{ph.get(n, float('nan')):.0f} s" for n in names)
                     + f" | {r['hints']} |")
    return "\n".join(lines) + ("\n\n(phases: wall seconds summed over the tasks, which run "
                               "`jobs` at a time; CPU: user + system seconds)")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--suites", default="quick,builtin")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--out", default=None, help="where the runs go (default: a temp dir)")
    parser.add_argument("--baseline", default=None,
                        help="a quick-suite run directory of an earlier version to compare with")
    parser.add_argument("--overhead-tasks", type=int, default=10)
    parser.add_argument("--no-rerun", action="store_true")
    args = parser.parse_args(argv)
    print(environment_line(), flush=True)
    work = Path(args.out or tempfile.mkdtemp(prefix="rb-bench-harness-"))
    work.mkdir(parents=True, exist_ok=True)
    failed = False

    if args.overhead_tasks:
        with LoadSampler() as load:
            ov = overhead(args.overhead_tasks, args.jobs, work)
        print(f"\n## Overhead per task, 10k-vertex sphere, {args.overhead_tasks} tasks per method "
              f"(load average {load.describe()})\n")
        print("| start | median | 90th pct | in the task process (wall - search) | CPU of the "
              "task (median) | metrics (median) | per method (median) |")
        print("|---|---|---|---|---|---|---|")
        for mode in ("warm", "cold"):
            o = ov[mode]
            per = ", ".join(f"{m.split(':')[-1]} {s:.3f}" for m, s in o["per_method"].items())
            print(f"| {mode} | {o['median']:.3f} s | {o['p90']:.3f} s | {o['child_median']:.3f} s"
                  f" | {o['cpu_median']:.3f} s | {o['eval_median']:.3f} s | {per} |")
        ratio = ov["warm"]["median"] / ov["cold"]["median"]
        ok = ov["warm"]["median"] < 0.25
        failed |= not ok
        print(f"\nwarm / cold median overhead: {ratio:.2f}; target median < 0.25 s: "
              f"{'met' if ok else 'NOT MET'}", flush=True)

    for suite in [s.strip() for s in args.suites.split(",") if s.strip()]:
        cache = work / f"knobs-{suite}.jsonl"
        cache.unlink(missing_ok=True)
        runs = [("first run", run_suite(suite, work / f"{suite}-first", cache, args.jobs))]
        if not args.no_rerun:
            runs.append(("rerun", run_suite(suite, work / f"{suite}-rerun", cache, args.jobs)))
        print(f"\n## {suite} suite, every available method ({runs[0][1]['methods']} methods)\n")
        print(_phase_table(runs))
        for label, r in runs:
            statuses = ", ".join(f"{k} {v}" for k, v in sorted(r["statuses"].items()))
            print(f"\n{label}: {statuses}; timeouts: {', '.join(r['timeouts']) or 'none'}")
        first_target, rerun_target = TARGETS.get(suite, (None, None))
        for (label, r), target in zip(runs, (first_target, rerun_target)):
            if target:
                met = r["wall"] < target
                failed |= not met
                print(f"{suite} {label}: {r['wall'] / 60:.1f} min against < {target / 60:g} min: "
                      f"{'met' if met else 'NOT MET'} (load average {r['load']})")
        if len(runs) == 2:
            same = same_metrics(work / f"{suite}-first", work / f"{suite}-rerun")
            differ = sorted(m for m, ok in same.items() if not ok)
            print(f"rerun vs first run, every metric column: identical for "
                  f"{sum(same.values())} of {len(same)} methods"
                  + (f" (differ: {', '.join(differ)})" if differ else ""))
        if suite == "quick" and args.baseline:
            base = Path(args.baseline)
            groups = json.loads((base / "run.json").read_text())["spec"]["groups"]
            timeout = next(iter(groups.values()))["timeout"]
            same_limits = run_suite(suite, work / "quick-baseline-limits", cache, args.jobs,
                                    "--timeout", f"{timeout:g}", "--no-knob-cache")
            same = same_metrics(base, work / "quick-baseline-limits")
            differ = sorted(m for m, ok in same.items() if not ok)
            print(f"under the baseline's limit (timeout {timeout:g} s, now CPU seconds; "
                  f"{same_limits['wall'] / 60:.1f} min): every metric column identical to "
                  f"{base} for {sum(same.values())} of {len(same)} methods"
                  + (f" (differ: {', '.join(differ)})" if differ else ""))
        sys.stdout.flush()
    print(f"\nruns in {work}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
