"""Load: many small tasks through the runner, on the local pool and on Dask.

    python benchmarks/load_test.py [--tasks 500] [--executor local,dask] [--jobs 2]
    python benchmarks/load_test.py --folder 5000 [--executor local,dask]

For each executor: a run of N tasks (Identity and csf on tiny procedural meshes, each task still
isolated and evaluated), then checks that every record is present once, that the runner's memory
stays flat (peak RSS growth from task 50 to the last task, target < 10 %), and that no child
process or job temp directory is left behind. With ``--folder N``: N small mesh files are written
to a temporary folder and run as the ``folder`` suite with one fast method (qem-fast), so the
meshes are planned and read lazily as a user's folder would be; the checks are then the
runner's peak RSS (target < 500 MB, the writing of the run after its last task included) and
its growth from task 500 (or a tenth of the run) to the last task (target < 5 %). Prints one line per executor and exits non-zero when a check fails.
tests/test_load.py runs the same checks on a small N in CI.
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
import _common  # noqa: E402,F401  -- a work tree with a built core measures its own code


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
    """Task job folders and fork-server folders in the temp dir."""
    return {p for pattern in ("remeshbench-job-*", "remeshbench-forkservers-*")
            for p in glob.glob(os.path.join(tempfile.gettempdir(), pattern))}


def cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()[:120]
    except OSError:
        return "?"


def write_folder(folder: Path, n_meshes: int) -> Path:
    """``n_meshes`` small closed meshes (spheres and tori of 60-400 vertices) as OBJ files."""
    from remeshbench.datasets import procedural
    from remeshbench.io import write_mesh

    folder.mkdir(parents=True, exist_ok=True)
    for i in range(n_meshes):
        n = 60 + (i * 37) % 340
        v, f = procedural.sphere(n, seed=i) if i % 2 else procedural.torus(n, seed=i)
        write_mesh(folder / f"m{i:05d}.obj", v, f)
    return folder


def _folder_plan(n_meshes: int, out: Path):
    """The folder suite over ``n_meshes`` generated files, one fast method, planned lazily."""
    from remeshbench.bench import runner
    from remeshbench.bench.spec import parse_spec

    folder = write_folder(out.parent / "meshes", n_meshes)
    spec = parse_spec({"knob_cache": False, "groups": {"quality": {
        "suites": ["folder"], "root": str(folder), "methods": ["qem-fast"], "targets": [10000],
        "samples": 500, "window": [], "timeout": 120}}}, "load_test --folder")
    plan = runner.plan_run(spec)
    runner.load_plan(plan)
    return plan


class _RecordCounter:
    """Records written so far, counted from the bytes appended since the last look."""

    def __init__(self, path: Path):
        self.path, self.offset, self.lines = path, 0, 0

    def __call__(self) -> int:
        try:
            with open(self.path, "rb") as fh:
                fh.seek(self.offset)
                chunk = fh.read()
        except OSError:
            return 0
        self.offset += len(chunk)
        self.lines += chunk.count(b"\n")
        return max(0, self.lines - 1)


def run_load(n_tasks: int, executor_kind: str, jobs: int, out: Path, *,
             folder: bool = False) -> dict:
    sys.path.insert(0, str(ROOT / "tests"))  # Identity lives in tests/_isolation_methods.py
    os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT / "tests"),
                                               os.environ.get("PYTHONPATH", "")])
    from remeshbench.bench import runner
    from remeshbench.bench.executors import make_executor
    from remeshbench.results import load_run
    from remeshbench.datasets import procedural

    samples, stop = [], threading.Event()
    count = _RecordCounter(out / "records.csv")

    def sampler():
        while not stop.is_set():
            samples.append((count(), rss_mb()))
            stop.wait(0.25)

    thread = threading.Thread(target=sampler, daemon=True)
    start = time.perf_counter()
    thread.start()
    if folder:
        plan = _folder_plan(n_tasks, out)
    else:
        methods = ["_isolation_methods:Identity", "csf"]
        n_meshes = max(1, n_tasks // len(methods))
        meshes = [(f"sphere-{i}", *procedural.sphere(120, seed=i)) for i in range(n_meshes)]
        plan = runner.plan_for_meshes(meshes, methods, targets=[60], samples=500, window=[],
                                      timeout=120)
    plan.spec.executor, plan.spec.jobs = executor_kind, jobs

    before_dirs = job_dirs()
    # processes this one had before (e.g. the fork servers of earlier run_isolated calls) are
    # not this run's leftovers
    before_children = set(children_of(os.getpid()))
    planned_rss = rss_mb()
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
    mark = min(500 if folder else 50, len(plan.tasks) // 10)
    # "late" is the RSS while tasks run (samples before the last record); what the runner does
    # after its last task (writing the run's files and its report: pandas, pyarrow, matplotlib
    # and VTK imported once) is a one-off, reported apart as rss_after_tasks_mb and counted in
    # the peak, not as per-task growth
    early, late = at(mark), at(len(plan.tasks) - 1)
    after = max([rss for done, rss in samples if done >= len(plan.tasks)] or [float("nan")])
    return {"executor": executor_kind, "tasks": len(plan.tasks), "records": len(keys),
            "mark": mark, "rss_peak_mb": max(rss for _, rss in samples) if samples else float("nan"),
            "rss_planned_mb": planned_rss,
            "peak_meshes_loaded": (run.meta.get("phases") or {}).get("peak_meshes_loaded"),
            "unique": len(set(keys)), "ok": int((run.records["status"] == "ok").sum()),
            "seconds": seconds, "rss_early_mb": early, "rss_last_mb": late,
            "rss_after_tasks_mb": after,
            "rss_growth": (late - early) / early if early else float("nan"),
            # multiprocessing's resource tracker lives as long as this process (Dask starts
            # it once); it is no per-task leftover
            "leaked_processes": [p for p in children_of(os.getpid())
                                 if p not in before_children
                                 and "resource_tracker" not in cmdline(p)],
            "leaked_dirs": sorted(job_dirs() - before_dirs)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", type=int, default=500)
    parser.add_argument("--executor", default="local,dask")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--folder", type=int, metavar="N", default=0,
                        help="run N generated mesh files as the folder suite (lazy meshes)")
    args = parser.parse_args(argv)
    failed = False
    # job folders (and the prepared-mesh cache of --folder) in a private temp dir, so that other
    # processes' runs on this machine do not count and the user's cache is not touched
    private = tempfile.mkdtemp(prefix="rb-load-")
    tempfile.tempdir = os.environ["TMPDIR"] = private
    os.environ["REMESHBENCH_CACHE"] = os.path.join(private, "cache")
    for kind in args.executor.split(","):
        with tempfile.TemporaryDirectory() as tmp:
            r = run_load(args.folder or args.tasks, kind, args.jobs, Path(tmp) / "run",
                         folder=bool(args.folder))
        growth_limit = 0.05 if args.folder else 0.10
        checks = {"every record": r["records"] == r["tasks"] == r["unique"],
                  "all ok": r["ok"] == r["tasks"],
                  f"memory flat (<{100 * growth_limit:g} % from task {r['mark']})":
                      r["rss_growth"] < growth_limit,
                  "no leaked process": not r["leaked_processes"],
                  "no leaked temp dir": not r["leaked_dirs"]}
        if args.folder:
            checks["runner peak RSS < 500 MB"] = r["rss_peak_mb"] < 500
        failed |= not all(checks.values())
        print(f"{kind:6s} {r['tasks']} tasks in {r['seconds']:.0f} s: records {r['records']} "
              f"(unique {r['unique']}, ok {r['ok']}); runner RSS {r['rss_planned_mb']:.0f} MB "
              f"after planning, {r['rss_early_mb']:.0f} MB at task {r['mark']} -> "
              f"{r['rss_last_mb']:.0f} MB at the last task ({100 * r['rss_growth']:+.1f} %), "
              f"{r['rss_after_tasks_mb']:.0f} MB writing the run after it, peak "
              f"{r['rss_peak_mb']:.0f} MB; meshes loaded at once: at most "
              f"{r['peak_meshes_loaded']}; leaked processes {len(r['leaked_processes'])}, "
              f"temp dirs {len(r['leaked_dirs'])}")
        for name, good in checks.items():
            print(f"    {'PASS' if good else 'FAIL'} {name}")
        for pid in r["leaked_processes"]:
            print(f"    left: {pid} {cmdline(pid)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
