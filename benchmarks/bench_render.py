"""Time the pictures of meshes: one 10k-vertex picture (target < 0.5 s), and a whole report with
pictures of a run directory (target for the quick suite x every method: < 60 s).

    nice python benchmarks/bench_render.py [--vertices 10000] [--repeat 5] [--run RUN_DIR]
                                           [--report-repeat 3]

For each mesh: its size, the best-of-N seconds of one picture (plain, and coloured by Q with the
face values computed), and the PNG's size. With ``--run``, ``remeshbench report`` of that run
into a temporary folder, in fresh interpreters, best of ``--report-repeat``: wall and CPU
seconds and the pictures drawn. Wall times
on a shared machine move with its load (printed); CPU seconds are what an idle machine would
see. A script printing times, not a timed test.
"""

from __future__ import annotations

import argparse
import io
import sys
import tempfile
import time
from pathlib import Path

import _common  # noqa: F401 -- puts a built work tree first on sys.path
from _common import best_of, environment_line


def pictures(n_vertices: int, repeat: int, size) -> None:
    from PIL import Image

    from remeshbench.datasets import procedural
    from remeshbench.reports.mesh_maps import colormap, face_values
    from remeshbench.reports.render import Camera, Renderer

    meshes = {"sphere": procedural.sphere(n_vertices), "torus_knot":
              procedural.torus_knot(n_vertices)}
    with Renderer(size) as renderer:
        for name, (v, f) in meshes.items():
            camera = Camera.from_mesh(v, aspect=renderer.aspect)
            renderer.draw(v, f, camera)  # the first picture compiles the shaders
            plain, pixels = best_of(lambda: renderer.draw(v, f, camera), repeat)
            coloured, _ = best_of(lambda: renderer.draw(
                v, f, camera, values=face_values("quality", v, f),
                colormap=colormap("quality")), repeat)
            buffer = io.BytesIO()

            def encode():
                buffer.seek(0)
                buffer.truncate()  # one PNG's size, not the sum of the repeats'
                Image.fromarray(pixels).save(buffer, format="PNG", compress_level=1)

            png, _ = best_of(encode, repeat)
            print(f"{name:11s} {len(v):6d} v {len(f):6d} f  {size[0]}x{size[1]}: plain "
                  f"{plain:.3f} s, quality map {coloured:.3f} s, PNG {png:.3f} s "
                  f"({buffer.tell() // 1024} kB)  [target < 0.5 s]")


def report(run_dir: str, repeat: int) -> None:
    """``remeshbench report`` of ``run_dir``, ``repeat`` times, each in a fresh interpreter
    (start-up and imports included, as a user sees it): wall seconds, CPU seconds (user +
    system, Mesa's rasteriser threads included) and the load average around each."""
    import os
    import resource
    import subprocess

    import remeshbench

    # the child imports the same remeshbench as this script (_common's choice of tree)
    env = {**os.environ, "PYTHONPATH": str(Path(remeshbench.__file__).resolve().parent.parent)}
    walls = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as out:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            load = os.getloadavg()[0]
            wall = time.perf_counter()
            done = subprocess.run([sys.executable, "-m", "remeshbench", "report", run_dir,
                                   "--out", out], capture_output=True, text=True, env=env)
            wall = time.perf_counter() - wall
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            pngs = len(list(Path(out).rglob("*.png")))
        if done.returncode:
            print(f"report failed: {done.stderr[-800:]}")
            return
        walls.append(wall)
        drawn = [line for line in done.stderr.splitlines() if line.startswith("drew ")]
        print(f"report of {run_dir}: {wall:.1f} s wall, {cpu:.1f} s CPU, load {load:.1f} -> "
              f"{os.getloadavg()[0]:.1f}, {pngs} PNG files; "
              f"{drawn[0] if drawn else 'no pictures'}  [target < 60 s]")
    print(f"report: best of {len(walls)} {min(walls):.1f} s wall  [target < 60 s]")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vertices", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--size", type=int, default=400, help="picture side in pixels")
    parser.add_argument("--run", help="a run directory to write a report of")
    parser.add_argument("--report-repeat", type=int, default=3,
                        help="reports of --run to time (best of them printed)")
    args = parser.parse_args(argv)
    print(environment_line())
    pictures(args.vertices, args.repeat, (args.size, args.size))
    if args.run:
        report(args.run, args.report_repeat)
    return 0


if __name__ == "__main__":
    sys.exit(main())
