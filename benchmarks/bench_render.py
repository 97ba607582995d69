"""Time the pictures of meshes: one 10k-vertex picture (target < 0.5 s), and a whole report with
pictures of a run directory (target for the quick suite x every method: < 60 s).

    nice python benchmarks/bench_render.py [--vertices 10000] [--repeat 5] [--run RUN_DIR]

For each mesh: its size, the best-of-N seconds of one picture (plain, and coloured by Q with the
face values computed), and the PNG's size. With ``--run``, ``write_report`` of that run into a
temporary folder: wall and CPU seconds, pictures drawn and their share of the time. Wall times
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
            png, _ = best_of(lambda: Image.fromarray(pixels).save(
                buffer, format="PNG", compress_level=1), repeat)
            print(f"{name:11s} {len(v):6d} v {len(f):6d} f  {size[0]}x{size[1]}: plain "
                  f"{plain:.3f} s, quality map {coloured:.3f} s, PNG {png:.3f} s "
                  f"({buffer.tell() // 1024} kB)  [target < 0.5 s]")


def report(run_dir: str) -> None:
    from remeshbench.cli.report import csf_field_of
    from remeshbench.reports import write_report

    with tempfile.TemporaryDirectory() as out:
        lines = []
        wall, cpu = time.perf_counter(), time.process_time()
        write_report(run_dir, out, log=lines.append, field=csf_field_of)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        drawn = [line for line in lines if line.startswith("drew ")]
        pngs = len(list(Path(out).rglob("*.png")))
    print(f"report of {run_dir}: {wall:.1f} s wall, {cpu:.1f} s CPU (this process; Mesa's "
          f"rasteriser threads included), {pngs} PNG files; {drawn[0] if drawn else 'no pictures'}"
          "  [target < 60 s]")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vertices", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--size", type=int, default=400, help="picture side in pixels")
    parser.add_argument("--run", help="a run directory to write a report of")
    args = parser.parse_args(argv)
    print(environment_line())
    pictures(args.vertices, args.repeat, (args.size, args.size))
    if args.run:
        report(args.run)
    return 0


if __name__ == "__main__":
    sys.exit(main())
