"""Load: many small tasks through the runner, on the local pool and on Dask.

    python benchmarks/load_test.py [--tasks 500] [--executor local,dask] [--jobs 2]

For each executor: a run of N tasks (Identity and csf on tiny procedural meshes, each task still
isolated and evaluated), then checks that every record is present once, that the runner's memory
stays flat (peak RSS growth from task 50 to the last task, target < 10 %), and that no child
process or job temp directory is left behind. Prints one line per executor and exits non-zero
when a check fails. tests/test_load.py runs the same checks on a small N in CI.
"""

from __future__ import annotations

import argparse
import glob
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def children_of(pid: int) -> list[int]:
    """Live descendants of ``pid`` (from /proc; zombies excluded)."""
    parent = {}
    for stat in glob.glob("/proc/[0-9]*/stat"):
        try:
            fields = Path(stat).read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z":
            parent[int(stat.split("/")[2])] = int(fields[1])
    out, frontier = [], [pid]
    while frontier:
        p = frontier.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        frontier += kids
    return out


def job_dirs() -> set:
    return set(glob.glob(os.path.join(tempfile.gettempdir(), "remeshbench-job-*")))


def cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()[:120]
    except OSError:
        return "?"


def run_load(n_tasks: int, executor_kind: str, jobs: int, out: Path) -> dict:
    sys.path.insert(0, str(ROOT / "tests"))  # Identity lives in tests/_isolation_methods.py
    os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT / "tests"),
                                               os.environ.get("PYTHONPATH", "")])
    from remeshbench.bench import runner
    from remeshbench.bench.executors import make_executor
    from remeshbench.results import load_run
    from remeshbench.datasets import procedural

    methods = ["_isolation_methods:Identity", "csf"]
    n_meshes = max(1, n_tasks // len(methods))
    meshes = [(f"sphere-{i}", *procedural.sphere(120, seed=i)) for i in range(n_meshes)]
    plan = runner.plan_for_meshes(meshes, methods, targets=[60], samples=500, window=[],
                                  timeout=120)
    plan.spec.executor, plan.spec.jobs = executor_kind, jobs
    samples, stop = [], threading.Event()

    def sampler():
        records = out / "records.csv"
        while not stop.is_set():
            try:
                done = max(0, sum(1 for _ in open(records)) - 1)
            except OSError:
                done = 0
            samples.append((done, rss_mb()))
            stop.wait(0.25)

    before_dirs = job_dirs()
    thread = threading.Thread(target=sampler, daemon=True)
    start = time.perf_counter()
    thread.start()
    executor = make_executor(executor_kind, {m.id: m for ms in plan.meshes.values() for m in ms},
                             jobs)
    try:
        runner.execute(plan, out, tty=False, executor=executor)
    finally:
        executor.close()
    stop.set()
    thread.join()
    seconds = time.perf_counter() - start
    time.sleep(1.0)  # let killed process groups be reaped
    run = load_run(out)
    keys = list(run.records["task_key"])
    at = lambda k: max([rss for done, rss in samples if done <= k] or [float("nan")])  # noqa: E731
    early, late = at(min(50, len(plan.tasks) // 10)), at(len(plan.tasks))
    return {"executor": executor_kind, "tasks": len(plan.tasks), "records": len(keys),
            "unique": len(set(keys)), "ok": int((run.records["status"] == "ok").sum()),
            "seconds": seconds, "rss_early_mb": early, "rss_last_mb": late,
            "rss_growth": (late - early) / early if early else float("nan"),
            # multiprocessing's resource tracker lives as long as this process (Dask starts
            # it once); it is no per-task leftover
            "leaked_processes": [p for p in children_of(os.getpid())
                                 if "resource_tracker" not in cmdline(p)],
            "leaked_dirs": sorted(job_dirs() - before_dirs)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", type=int, default=500)
    parser.add_argument("--executor", default="local,dask")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    args = parser.parse_args(argv)
    failed = False
    # job folders in a private temp dir, so other processes' runs on this machine do not count
    private = tempfile.mkdtemp(prefix="rb-load-")
    tempfile.tempdir = os.environ["TMPDIR"] = private
    for kind in args.executor.split(","):
        with tempfile.TemporaryDirectory() as tmp:
            r = run_load(args.tasks, kind, args.jobs, Path(tmp) / "run")
        checks = {"every record": r["records"] == r["tasks"] == r["unique"],
                  "all ok": r["ok"] == r["tasks"],
                  "memory flat (<10 %)": r["rss_growth"] < 0.10,
                  "no leaked process": not r["leaked_processes"],
                  "no leaked temp dir": not r["leaked_dirs"]}
        failed |= not all(checks.values())
        print(f"{kind:6s} {r['tasks']} tasks in {r['seconds']:.0f} s: records {r['records']} "
              f"(unique {r['unique']}, ok {r['ok']}); runner RSS {r['rss_early_mb']:.0f} MB at "
              f"task 50 -> {r['rss_last_mb']:.0f} MB at the end ({100 * r['rss_growth']:+.1f} %); "
              f"leaked processes {len(r['leaked_processes'])}, temp dirs {len(r['leaked_dirs'])}")
        for name, good in checks.items():
            print(f"    {'PASS' if good else 'FAIL'} {name}")
        for pid in r["leaked_processes"]:
            print(f"    left: {pid} {cmdline(pid)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
