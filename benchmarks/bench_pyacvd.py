"""What pyacvd's Q_min depends on: subdivisions (points per cluster), input order, cleaning, and
the pyacvd release.

    python benchmarks/bench_pyacvd.py [--meshes hand,knot] [--target 10000]
        [--subdivisions 0,1,2,3,4] [--versions 0.2.11,0.3.4] [--json OUT]

Every row is pyacvd's documented call ``Clustering(mesh)``, ``subdivide(k)`` (when k > 0),
``cluster(N)``, ``create_mesh()`` on the same arrays, judged by ``remeshbench.metrics.evaluate``:

- ``subdivide k``: the installed pyacvd, k = 0 (the plain call) and more; ``points`` is the
  clustered mesh's point count (each subdivision about x4), ``ppc`` points per cluster;
- ``vertex order`` / ``face order``: the input with its vertices (faces) in a seeded random order;
- ``cleaned``: the input through ``pyvista.PolyData.clean()`` first (merges duplicate points);
- ``--versions``: each listed release installed with ``pip install --no-deps --target`` into a
  temporary directory and run in a child process (releases before 0.3 were built against
  numpy 1: numpy 1.26.4 goes into the same directory for them), plain and subdivided twice.

The numbers docs/competitors.md ("pyacvd") gives come from this script. Times are of the whole
call (a shared machine: indicative); quality does not depend on the load.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import environment_line, is_valid, meshes  # noqa: E402

import numpy as np  # noqa: E402

# the child of --versions: runs the pyacvd on its path, writes the mesh (no remeshbench import,
# so that it also runs next to numpy 1)
CHILD = r"""
import sys, time, warnings
import numpy as np
warnings.simplefilter("ignore")
import pyacvd, pyvista as pv
d = np.load(sys.argv[1])
v, f, n, k = d["v"], d["f"], int(d["n"]), int(sys.argv[3])
t = time.perf_counter()
clus = pyacvd.Clustering(pv.PolyData(v, np.hstack([np.full((len(f), 1), 3), f]).ravel()))
if k:
    clus.subdivide(k)
clus.cluster(n)
out = clus.create_mesh()
np.savez(sys.argv[2], v=np.asarray(out.points, float), f=out.faces.reshape(-1, 4)[:, 1:],
         seconds=time.perf_counter() - t, points=clus.mesh.n_points)
"""


def pyacvd_call(vertices, faces, target, subdivide=0, clean=False):
    """pyacvd's documented call; returns (vertices, faces, clustered points, seconds)."""
    import pyacvd
    import pyvista as pv

    t = time.perf_counter()
    with warnings.catch_warnings():  # pyacvd uses a pyvista API deprecated in 0.49
        warnings.simplefilter("ignore")
        mesh = pv.PolyData.from_regular_faces(vertices, faces)
        if clean:
            mesh = mesh.clean()
        clus = pyacvd.Clustering(mesh)
        if subdivide:
            clus.subdivide(subdivide)
        clus.cluster(target)
        out = clus.create_mesh()
    return (np.asarray(out.points, float), out.regular_faces, clus.mesh.n_points,
            time.perf_counter() - t)


def permuted(vertices, faces, what: str, seed: int = 1):
    rng = np.random.default_rng(seed)
    if what == "vertex":
        p = rng.permutation(len(vertices))
        inverse = np.empty_like(p)
        inverse[p] = np.arange(len(p))
        return vertices[p], inverse[faces]
    return vertices, faces[rng.permutation(len(faces))]


def row(reference, label, v, f, points, seconds, target) -> dict:
    from remeshbench.metrics import evaluate

    m = evaluate(reference, (v, f), target_vertices=target)
    r = {"use": label, "vertices": int(len(v)), "points": int(points), "seconds": seconds,
         "Hd": m["Hd"], "Q_avg": m["Q_avg"], "Q_min": m["Q_min"], "valid": is_valid(m)}
    print(f"| {label} | {points:,} | {points / target:.0f} | {len(v):,} | {seconds:.1f} | "
          f"{m['Hd']:.4f} | {m['Q_avg']:.3f} | {m['Q_min']:.3f} | "
          f"{'yes' if r['valid'] else 'no'} |", flush=True)
    return r


def release_rows(reference, vertices, faces, target, version, subdivisions) -> list[dict]:
    """Run one pyacvd release, installed into a temporary directory, in a child process."""
    out = []
    with tempfile.TemporaryDirectory(prefix="pyacvd-") as tmp:
        pins = [f"pyacvd=={version}"]
        if tuple(int(x) for x in version.split(".")[:2]) < (0, 3):
            pins.append("numpy==1.26.4")  # its extension was built against numpy 1
        pip = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                              "--only-binary=:all:", "--target", tmp, *pins],
                             capture_output=True, text=True)
        if pip.returncode != 0:
            print(f"| pyacvd {version} | could not install: {pip.stderr.strip()[-160:]} |")
            return out
        np.savez(Path(tmp) / "in.npz", v=vertices, f=faces, n=target)
        import os

        env = dict(os.environ, PYTHONPATH=tmp)
        for k in subdivisions:
            res = Path(tmp) / f"out{k}.npz"
            proc = subprocess.run([sys.executable, "-c", CHILD, str(Path(tmp) / "in.npz"),
                                   str(res), str(k)], env=env, capture_output=True, text=True)
            if proc.returncode != 0:
                print(f"| pyacvd {version}, subdivide {k} | failed: "
                      f"{proc.stderr.strip()[-160:]} |")
                continue
            d = np.load(res)
            out.append(row(reference, f"pyacvd {version}, subdivide {k}", d["v"], d["f"],
                           int(d["points"]), float(d["seconds"]), target))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--meshes", default="hand,knot")
    ap.add_argument("--target", type=int, default=10000)
    ap.add_argument("--subdivisions", default="0,1,2,3,4")
    ap.add_argument("--versions", default="", help="other pyacvd releases to install and run")
    ap.add_argument("--json")
    args = ap.parse_args()
    from importlib.metadata import version

    from remeshbench.metrics import Reference

    print(environment_line())
    print(f"installed: pyacvd {version('pyacvd')}, pyvista {version('pyvista')}, "
          f"numpy {np.__version__}")
    subdivisions = [int(k) for k in args.subdivisions.split(",") if k != ""]
    rows = []
    for mesh_id, (v, f) in meshes(args.meshes.split(",")):
        reference = Reference((v, f))
        print(f"\n### {mesh_id} ({len(v)} vertices) -> {args.target}\n")
        print("| call | points | ppc | V | s | Hd | Q_avg | Q_min | valid |\n"
              "|---|---|---|---|---|---|---|---|---|")
        mine = []
        for k in subdivisions:
            mine.append(row(reference, f"subdivide {k}",
                            *pyacvd_call(v, f, args.target, subdivide=k), args.target))
        for k in (0, 2):
            for what in ("vertex", "face"):
                pv_, pf = permuted(v, f, what)
                mine.append(row(reference, f"{what} order shuffled, subdivide {k}",
                                *pyacvd_call(pv_, pf, args.target, subdivide=k), args.target))
            mine.append(row(reference, f"cleaned, subdivide {k}",
                            *pyacvd_call(v, f, args.target, subdivide=k, clean=True),
                            args.target))
        for release in [r for r in args.versions.split(",") if r]:
            mine += release_rows(reference, v, f, args.target, release, (0, 2))
        rows += [dict(r, mesh=mesh_id) for r in mine]
    if args.json:
        Path(args.json).write_text(json.dumps({"environment": environment_line(), "rows": rows},
                                              indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
