"""Each competitor's plain documented call and the uses its docs recommend, beside the adapter.

    python benchmarks/bench_competitor_uses.py [--methods mmg,pyacvd] [--meshes knot,hand,patch]
        [--target 10000] [--spread 0.94,1,1.06] [--json OUT]

For every competitor adapter (docs/competitors.md) this runs, on the 50k torus knot and
``../shared/data/hand.obj`` (and, asked for, a 50k open patch) -> N (default 10k):

- ``plain``: the library's plain documented call, every option at the library's default;
- ``documented``: a use the library's own docs or examples recommend (pyacvd's README subdivides
  first, ACVD's README ``-m 1``, MMG's docs scale ``-hausd`` to the object, CGAL's example runs
  10 iterations with protected borders, ...);
- ``variant``: one changed option that explains the adapter's default (an ablation);
- ``adapter``: ``remeshbench.methods.load(name).remesh(v, f, target_vertices=N)``, what the
  harness runs.

Each use runs in a fresh interpreter (``--child``): pymeshlab keeps a filter's parameters from
the previous call for those a call leaves out, so uses sharing a process would leak into each
other. Matched sizes: a use whose size is set by a knob gets it from the adapter's own search
(``search_size`` with the adapter's start and slope, the same tries and window); exact-count
libraries get N (the QEM simplifiers the Euler face budget of N, as the adapters do). Every use
runs at N x ``--spread`` (0.94, 1, 1.06): Q_min is one triangle, and it moves by about +-0.05
between meshes a few percent apart in size, so the row is the run of median Q_min with the
range beside it. Each output is judged by ``remeshbench.metrics.evaluate`` against the input
(Hd sampled, / bbox diagonal; rho: Spearman of face area against curvature; valid: edge- and
vertex-manifold, no duplicate or zero-area faces, Euler number kept). ``s`` is the final run,
``s (search)`` the whole call.

Per method and mesh the verdict line says whether the adapter's median Q_min is not below the
plain call's (within ``Q_MIN_TOL``), and which comparable uses (valid, in the window, Hd at most
``HD_FACTOR`` x the plain call's) are clearly better than the adapter: their lowest Q_min over
the spread above the adapter's median. Quality numbers do not depend on the machine's load;
times on a shared machine are indicative. A run longer than ``USE_TIMEOUT`` (10 min) is killed
and its use reported ``timeout`` (dropped from the comparison).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Callable

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import environment_line, is_valid, meshes  # noqa: E402

import numpy as np  # noqa: E402

from remeshbench.errors import SolverError  # noqa: E402
from remeshbench.methods import get_info, is_available, load  # noqa: E402
from remeshbench.methods._tools import face_budget, mesh_arrays, quiet  # noqa: E402
from remeshbench.methods.size_search import WINDOW, search_size  # noqa: E402

#: Q_min differences below this are noise (the per-metric threshold of issue 17's compare).
Q_MIN_TOL = 0.01
#: Every use runs at these multiples of N: Q_min is the worst triangle of a mesh and moves by
#: +-0.05 between meshes a few percent apart in size (MMG on hand.obj: 0.47-0.63 over 9.6k-10.4k),
#: so a single run cannot rank two settings; the row shows the median run and the range.
SPREAD = (0.94, 1.0, 1.06)
#: Hd "comparable" to the plain call's: at most this factor above it (sampled Hd is a maximum,
#: and the uniform remeshers at 10k on hand.obj span about 2x among themselves).
HD_FACTOR = 2.0
#: A run of one use longer than this is killed and the use dropped (status ``timeout``).
USE_TIMEOUT = 600.0


@dataclasses.dataclass
class Use:
    """One way of calling a library: ``run(vertices, faces, target) -> (v, f, info)``."""

    method: str
    label: str
    kind: str  # plain | documented | variant | adapter
    call: str  # the call, as a user would write it
    run: Callable
    #: False for a call whose output changes from run to run (a threaded solver): one run of it
    #: is one draw, and a comparison with it takes the median of several draws.
    repeatable: bool = True


# --- helpers: the plain calls' size, found the way the adapters find their own ---------------

def searched(method: str, once: Callable) -> Callable:
    """Run ``once(v, f, knob)`` under the adapter's own size search (same start, slope, tries)."""

    def run(vertices, faces, target):
        adapter = load(method)
        return search_size(lambda x: once(vertices, faces, x), knob=adapter.knob,
                           start=adapter.start(vertices, faces, target), target=target,
                           slope=adapter.slope, integer=adapter.integer_knob)

    return run


def exact(once: Callable) -> Callable:
    """A library that takes the vertex count itself."""
    return lambda vertices, faces, target: (*once(vertices, faces, target), {})


def face_count(once: Callable) -> Callable:
    """A simplifier asked for the Euler face budget of N vertices (as the QEM adapters do)."""
    return lambda vertices, faces, target: (*once(vertices, faces,
                                                  face_budget(vertices, faces, target)), {})


def adapter_use(method: str) -> Use:
    def run(vertices, faces, target):
        out = load(method).remesh(vertices, faces, target_vertices=target)
        return out.vertices, out.faces, out.info

    ok, _ = is_available(method)
    defaults = getattr(type(load(method)), "defaults", {}) if ok else {}
    shown = ", ".join(f"{k}={v!r}" for k, v in defaults.items() if k != get_info(method).knob)
    return Use(method, "adapter", "adapter", f"load({method!r}).remesh(v, f, target_vertices=N)"
               f"  # defaults: {shown or '-'}", run)


def bbox_side(vertices) -> float:
    return float((vertices.max(0) - vertices.min(0)).max())


# --- MeshLab isotropic explicit remeshing ------------------------------------------------------

def _meshlab_once(**options):
    def once(vertices, faces, length):
        import pymeshlab

        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(vertices, faces))
        with quiet():
            ms.meshing_isotropic_explicit_remeshing(targetlen=pymeshlab.PureValue(float(length)),
                                                    **options)
        m = ms.current_mesh()
        return m.vertex_matrix(), m.face_matrix(), {}

    return once


def meshlab_uses():
    m, call = "meshlab-isotropic", "ms.meshing_isotropic_explicit_remeshing(targetlen=PureValue(l)"
    return [
        Use(m, "plain", "plain", call + ")  # MeshLab's defaults: iterations 10, featuredeg 30, "
            "checksurfdist on", searched(m, _meshlab_once())),
        Use(m, "iterations=30", "variant", call + ", iterations=30)",
            searched(m, _meshlab_once(iterations=30))),
        Use(m, "featuredeg=180", "variant", call + ", featuredeg=180)  # no creases",
            searched(m, _meshlab_once(featuredeg=180.0))),
        adapter_use(m)]


# --- ACVD (the official binary) and pyacvd -----------------------------------------------------

def _acvd_once(gradation, *options):
    def once(vertices, faces, target):
        from remeshbench.methods.acvd import run_acvd

        return run_acvd(vertices, faces, [str(target), f"{gradation:g}", *options])

    return once


def acvd_uses():
    return [
        Use("acvd", "plain", "plain", "ACVD in.ply N 0  # README's first example",
            exact(_acvd_once(0))),
        Use("acvd", "-m 1", "documented", "ACVD in.ply N 0 -m 1  # README: enforce a manifold "
            "output", exact(_acvd_once(0, "-m", "1"))),
        adapter_use("acvd")]


def acvd_adaptive_uses():
    m = "acvd-adaptive"
    return [
        Use(m, "plain", "plain", "ACVD in.ply N 1.5  # README: 'taking into account curvature'",
            exact(_acvd_once(1.5))),
        Use(m, "gradation 0.5", "variant", "ACVD in.ply N 0.5", exact(_acvd_once(0.5))),
        adapter_use(m)]


def _pyacvd_once(subdivide):
    def once(vertices, faces, target):
        import pyacvd
        import pyvista as pv

        with warnings.catch_warnings():  # pyacvd uses a pyvista API deprecated in 0.49
            warnings.simplefilter("ignore")
            clus = pyacvd.Clustering(pv.PolyData.from_regular_faces(vertices, faces))
            if subdivide:
                clus.subdivide(subdivide)
            clus.cluster(target)
            out = clus.create_mesh()
        return mesh_arrays(out.points, out.regular_faces)

    return once


def pyacvd_uses():
    m, call = "pyacvd", "clus = pyacvd.Clustering(mesh); "
    return [
        Use(m, "plain", "plain", call + "clus.cluster(N); clus.create_mesh()",
            exact(_pyacvd_once(0))),
        Use(m, "subdivide(1)", "variant", call + "clus.subdivide(1); ...  # the old default "
            "(>= 3 N points)", exact(_pyacvd_once(1))),
        Use(m, "subdivide(2)", "variant", call + "clus.subdivide(2); ...",
            exact(_pyacvd_once(2))),
        Use(m, "subdivide(3)", "documented", call + "clus.subdivide(3); ...  # README: 'mesh is "
            "not dense enough for uniform remeshing'", exact(_pyacvd_once(3))),
        adapter_use(m)]


# --- MMG ---------------------------------------------------------------------------------------

def _mmg_once(*options, hausd=None):
    def once(vertices, faces, hmax):
        from remeshbench.methods.mmg import run_mmgs

        args = ["-hmax", f"{hmax:.10g}"]
        if hausd is not None:
            args += ["-hausd", f"{hausd(vertices):.10g}"]
        return (*run_mmgs(vertices, faces, args + list(options)), {})

    return once


def mmg_uses():
    m, call = "mmg", "mmgs_O3 -in in.mesh -out out.mesh -hmax h"
    return [
        Use(m, "plain", "plain", call + "  # MMG's defaults: -hausd 0.01, -hgrad 1.3, ridge "
            "detection", searched(m, _mmg_once())),
        Use(m, "-nr", "variant", call + " -nr", searched(m, _mmg_once("-nr"))),
        Use(m, "-hausd 0.01 L", "documented", call + " -hausd 0.01*L  # docs: 0.01 suits an "
            "object of size 1 (L = largest bbox side)",
            searched(m, _mmg_once(hausd=lambda v: 0.01 * bbox_side(v)))),
        Use(m, "-hausd 0.01 L -nr", "variant", call + " -hausd 0.01*L -nr",
            searched(m, _mmg_once("-nr", hausd=lambda v: 0.01 * bbox_side(v)))),
        adapter_use(m)]


# --- CGAL isotropic_remeshing ------------------------------------------------------------------

def _cgal_once(iterations=1, protect_border=False):
    def once(vertices, faces, length):
        from CGAL import CGAL_Polygon_mesh_processing as pmp

        from remeshbench.methods.cgal import _arrays, _polyhedron

        poly = _polyhedron(vertices, faces)
        if protect_border:  # CGAL's example: split the border to the target, then protect it
            border = [h for h in poly.halfedges() if h.is_border()]
            if border:
                pmp.split_long_edges(border, float(length), poly)
                border = [h for h in poly.halfedges() if h.is_border()]
            pmp.isotropic_remeshing(list(poly.facets()), float(length), poly, int(iterations),
                                    border, True)
        else:
            pmp.isotropic_remeshing(list(poly.facets()), float(length), poly, int(iterations))
        return (*_arrays(poly), {})

    return once


def cgal_uses():
    m, call = "cgal-isotropic", "PMP::isotropic_remeshing(faces(P), l, P"
    return [
        Use(m, "plain", "plain", call + ", 1)  # CGAL's default number_of_iterations(1), "
            "passed: the bindings' 3-argument overload runs none", searched(m, _cgal_once())),
        Use(m, "iterations 3", "documented", call + ", number_of_iterations(3))  # CGAL <= 5.4 "
            "example", searched(m, _cgal_once(3))),
        Use(m, "example: 10 it., protect border", "documented",
            "split_long_edges(border, l, P); " + call + ", number_of_iterations(10)"
            ".protect_constraints(true))  # CGAL >= 5.5 example", searched(m, _cgal_once(
                10, protect_border=True))),
        adapter_use(m)]


# --- gpytoolbox remesh_botsch ------------------------------------------------------------------

def _botsch_once(**options):
    def once(vertices, faces, h):
        from gpytoolbox import remesh_botsch

        return (*remesh_botsch(vertices, faces.astype(np.int32), h=float(h), **options), {})

    return once


def botsch_uses():
    m = "botsch"
    return [
        Use(m, "plain", "plain", "remesh_botsch(V, F, h=h)  # i=10, project=True (defaults)",
            searched(m, _botsch_once())),
        Use(m, "i=20", "variant", "remesh_botsch(V, F, i=20, h=h)",
            searched(m, _botsch_once(i=20))),
        adapter_use(m)]


# --- Instant Meshes ----------------------------------------------------------------------------

def _instant_once(**options):
    def once(vertices, faces, count):
        import pynanoinstantmeshes

        with quiet():
            v, f = pynanoinstantmeshes.remesh(vertices.astype(np.float32),
                                              faces.astype(np.uint32), int(count), rosy=6,
                                              posy=3, **options)
        return (*mesh_arrays(v, f), {})

    return once


def instant_uses():
    m, call = "instant-meshes", "remesh(V, F, vertex_count=n, rosy=6, posy=3"
    return [
        Use(m, "plain", "plain", call + ")  # triangles; smooth_iter 0, threaded (not "
            "deterministic)", searched(m, _instant_once()), repeatable=False),
        Use(m, "smooth_iter=2", "documented", call + ", smooth_iter=2)  # the Instant Meshes "
            "CLI's default -S 2", searched(m, _instant_once(smooth_iter=2)), repeatable=False),
        adapter_use(m)]


# --- QEM simplification ------------------------------------------------------------------------

def _fast_once(**options):
    def once(vertices, faces, n_faces):
        import fast_simplification

        return mesh_arrays(*fast_simplification.simplify(
            vertices, faces.astype(np.int32), target_count=int(n_faces), **options))

    return once


def _open3d_once(vertices, faces, n_faces):
    import open3d as o3d

    mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices),
                                     o3d.utility.Vector3iVector(faces.astype(np.int32)))
    out = mesh.simplify_quadric_decimation(target_number_of_triangles=int(n_faces))
    return mesh_arrays(np.asarray(out.vertices), np.asarray(out.triangles))


def _qem_meshlab_once(**options):
    def once(vertices, faces, n_faces):
        import pymeshlab

        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(vertices, faces))
        with quiet():
            ms.meshing_decimation_quadric_edge_collapse(targetfacenum=int(n_faces), **options)
        m = ms.current_mesh()
        return mesh_arrays(m.vertex_matrix(), m.face_matrix())

    return once


def qem_uses():
    call = "ms.meshing_decimation_quadric_edge_collapse(targetfacenum=F_N"
    return [
        Use("qem-fast", "plain", "plain", "fast_simplification.simplify(V, F, target_count=F_N)"
            "  # agg 7", face_count(_fast_once())),
        Use("qem-fast", "agg=3", "documented", "simplify(V, F, target_count=F_N, agg=3)  # docs: "
            "lower agg, better quality", face_count(_fast_once(agg=3))),
        Use("qem-fast", "agg=1", "documented", "simplify(V, F, target_count=F_N, agg=1)",
            face_count(_fast_once(agg=1))),
        adapter_use("qem-fast"),
        Use("qem-open3d", "plain", "plain", "mesh.simplify_quadric_decimation("
            "target_number_of_triangles=F_N)", face_count(_open3d_once)),
        adapter_use("qem-open3d"),
        Use("qem-meshlab", "plain", "plain", call + ")  # MeshLab's defaults: qualitythr 0.3, "
            "preservetopology off", face_count(_qem_meshlab_once())),
        Use("qem-meshlab", "qualitythr=1, planarquadric", "documented",
            call + ", preservetopology=True, qualitythr=1.0, planarquadric=True)  # the "
            "filter's quality options", face_count(_qem_meshlab_once(
                preservetopology=True, qualitythr=1.0, planarquadric=True))),
        adapter_use("qem-meshlab")]


USES = [meshlab_uses, acvd_uses, acvd_adaptive_uses, pyacvd_uses, mmg_uses, cgal_uses,
        botsch_uses, instant_uses, qem_uses]


# --- running and judging -----------------------------------------------------------------------

def call_in_child(use: Use, vertices, faces, target):
    """Run ``use`` in a fresh interpreter (``--child``): a clean library state per use (pymeshlab
    keeps the parameters of the previous call of a filter for those a call leaves out; a forked
    child would inherit that and dead OpenMP thread pools), and a crash is a status.

    Returns ``(status, vertices, faces, info, seconds, error)``; the arrays are None on failure.
    """
    with tempfile.TemporaryDirectory(prefix="bench-uses-") as tmp:
        np.savez(Path(tmp) / "in.npz", vertices=vertices, faces=faces, target=target)
        try:
            proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child",
                                   use.method, use.label, tmp], capture_output=True, text=True,
                                  timeout=USE_TIMEOUT)
        except subprocess.TimeoutExpired:
            return ("timeout", None, None, None, float("nan"),
                    f"dropped: one run took more than {USE_TIMEOUT:.0f} s")
        out = Path(tmp) / "out.npz"
        if not out.exists():
            return ("crash", None, None, None, float("nan"),
                    f"exit code {proc.returncode}: {proc.stderr.strip()[-300:]}")
        d = np.load(out, allow_pickle=False)
        status, error = str(d["status"]), str(d["error"])
        if status == "exception":
            return status, None, None, None, float(d["seconds"]), error
        return (status, d["vertices"], d["faces"], json.loads(str(d["info"])),
                float(d["seconds"]), error)


def child_main(method: str, label: str, folder: str) -> int:
    """The ``--child`` side of :func:`call_in_child`."""
    use = next(u for make in USES for u in make() if u.method == method and u.label == label)
    d = np.load(Path(folder) / "in.npz")
    out = {"status": "ok", "error": "", "vertices": np.zeros((0, 3)),
           "faces": np.zeros((0, 3), np.int64), "info": "{}"}
    t = time.perf_counter()
    try:
        v, f, info = use.run(d["vertices"], d["faces"], int(d["target"]))
        out.update(vertices=v, faces=f, info=json.dumps(info or {}, default=str))
    except SolverError as exc:
        result = getattr(exc, "result", None)
        if result is None:
            out.update(status="exception", error=str(exc))
        else:
            out.update(status="target_not_reached", error=str(exc), vertices=result[0],
                       faces=result[1], info=json.dumps(result[2] or {}, default=str))
    except Exception as exc:  # noqa: BLE001 -- one failing use must not end the table
        out.update(status="exception", error=f"{type(exc).__name__}: {exc}")
    np.savez(Path(folder) / "out.npz", seconds=time.perf_counter() - t, **out)
    return 0


def run_use(use: Use, reference, vertices, faces, target, spread=SPREAD) -> dict:
    """Run ``use`` at every target ``target x spread`` and judge each output; the row holds the
    run of median Q_min, the Q_min and Hd of every run, and the status of the worst run."""
    from remeshbench.metrics import evaluate

    row = {"method": use.method, "use": use.label, "kind": use.kind, "call": use.call}
    runs = []
    for factor in spread:
        asked = int(round(target * factor))
        status, v, f, info, total, error = call_in_child(use, vertices, faces, asked)
        if v is None:
            row.update(status=status, error=error[:300], target=asked)
            return row
        search = (info or {}).get("size_search") or {}
        m = evaluate(reference, (v, f), target_vertices=asked)
        runs.append(dict(status=status, error=error[:300], target=asked, vertices=int(len(v)),
                         seconds=search.get("final_seconds", total), search_seconds=total,
                         tries=len(search.get("tries", [])) or 1, knob=search.get("final"),
                         Hd=m["Hd"], Q_avg=m["Q_avg"], Q_min=m["Q_min"],
                         rho=m["spearman_area_curvature"], valid=is_valid(m),
                         in_window=WINDOW[0] * asked <= len(v) <= WINDOW[1] * asked))
    by_q = sorted(runs, key=lambda r: r["Q_min"])
    row.update(by_q[len(by_q) // 2])  # the run of median Q_min
    row.update(Q_min_runs=[r["Q_min"] for r in runs], Hd_runs=[r["Hd"] for r in runs],
               V_runs=[r["vertices"] for r in runs],
               valid=all(r["valid"] for r in runs), in_window=all(r["in_window"] for r in runs),
               status=next((r["status"] for r in runs if r["status"] != "ok"), "ok"))
    row["Hd"] = sorted(row["Hd_runs"])[len(runs) // 2]
    return row


def verdict(rows: list[dict]) -> dict:
    """Adapter vs plain call by median Q_min, and whether another comparable use is clearly
    better than the adapter (its lowest Q_min over the spread above the adapter's median)."""
    by = {r["use"]: r for r in rows}
    plain, adapter = by.get("plain"), by.get("adapter")
    if not plain or not adapter or "Q_min" not in adapter:
        return {"judged": False}
    usable = [r for r in rows if r.get("valid") and r.get("in_window")]
    # comparable Hd: against the plain call's, when the plain call gave a usable mesh
    comparable = ([r for r in usable if r["Hd"] <= HD_FACTOR * plain["Hd"]]
                  if plain in usable else usable)
    best = max(comparable, key=lambda r: r["Q_min"], default=None)
    better = [r["use"] for r in comparable
              if r is not adapter and min(r["Q_min_runs"]) > adapter["Q_min"]]
    not_worse = "Q_min" not in plain or adapter["Q_min"] >= plain["Q_min"] - Q_MIN_TOL
    # an invalid adapter mesh is worse, unless the plain call's is invalid too
    valid_enough = adapter.get("valid") or not plain.get("valid", True)
    return {"judged": True, "not_worse_than_plain": bool(not_worse and valid_enough),
            "clearly_better": better, "best_use": best["use"] if best else None,
            "best_Q_min": best["Q_min"] if best else None}


def fmt(row: dict) -> str:
    if "vertices" not in row:
        return (f"| {row['method']} | {row['use']} | {row['status']} | - | - | - | - | - | - | "
                f"- | - | - | - |")
    q_lo, q_hi = min(row["Q_min_runs"]), max(row["Q_min_runs"])
    return (f"| {row['method']} | {row['use']} | {row['status']} | {row['vertices']:,} | "
            f"{row['seconds']:.2f} | {row['search_seconds']:.2f} | {row['tries']} | "
            f"{row['Hd']:.4f} | {row['Q_avg']:.3f} | {row['Q_min']:.3f} | "
            f"{q_lo:.3f}-{q_hi:.3f} | {row['rho']:+.2f} | {'yes' if row['valid'] else 'no'} |")


def versions(methods) -> dict:
    from remeshbench.methods._tools import distribution_version

    out = {m: type(load(m)).version() for m in methods}
    if "pyacvd" in methods:
        out["pyvista"] = distribution_version("pyvista")
    return out


def report_verdicts(verdicts: list[dict]) -> None:
    print("\n### Verdicts (median Q_min over the spread; comparable: valid, in the window, Hd <= "
          f"{HD_FACTOR} x the plain call's)\n")
    for vd in verdicts:
        if not vd.get("judged"):
            print(f"- {vd['mesh']} / {vd['method']}: not judged (a row failed)")
            continue
        print(f"- {vd['mesh']} / {vd['method']}: adapter not worse than plain: "
              f"{'yes' if vd['not_worse_than_plain'] else 'NO'}; clearly better than the "
              f"adapter: {', '.join(vd['clearly_better']) or 'none'}; highest median: "
              f"{vd['best_use']}" + (f" ({vd['best_Q_min']:.3f})" if vd["best_use"] else ""))


def summary(rows: list[dict], verdicts: list[dict]) -> None:
    """One line per adapter and mesh: the plain call's and the adapter's median Q_min (its range
    over the spread when there is one), Hd, vertices and seconds (the final run), and the
    verdict. tests/test_competitor_defaults.py reads this table in docs/competitors.md."""
    def cells(row):
        if row is None or "Q_min" not in row:
            return [row["status"] if row else "-"] + ["-"] * 3
        lo, hi = min(row["Q_min_runs"]), max(row["Q_min_runs"])
        q = f"{row['Q_min']:.3f}" + (f" ({lo:.3f}-{hi:.3f})" if len(row["Q_min_runs"]) > 1
                                      else "")
        return [q, f"{row['Hd']:.4f}", f"{row['vertices']:,}", f"{row['seconds']:.1f}"]

    print("\n### Plain call and adapter (Q_min: median run (range over the spread); Hd / bbox "
          "diagonal; V vertices; s the final run)\n")
    print("| method | mesh | plain Q_min | plain Hd | plain V | plain s | adapter Q_min | "
          "adapter Hd | adapter V | adapter s | adapter not worse | clearly better uses |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|")
    for vd in verdicts:
        mine = {r["use"]: r for r in rows if r["mesh"] == vd["mesh"]
                and r["method"] == vd["method"]}
        judged = ('yes' if vd['not_worse_than_plain'] else 'NO') if vd.get('judged') else '-'
        print(f"| {vd['method']} | {vd['mesh']} | " + " | ".join(cells(mine.get("plain")))
              + " | " + " | ".join(cells(mine.get("adapter")))
              + f" | {judged} | {', '.join(vd.get('clearly_better', [])) or 'none'} |")


def from_json(paths: list[str]) -> int:
    """Print the tables, verdicts and summary of stored runs; a later file replaces the rows of
    the (mesh, method) pairs it holds (a rerun of some methods)."""
    rows: dict = {}
    for path in paths:
        data = json.loads(Path(path).read_text())
        print(f"{path}: {data['environment']}; spread {data.get('spread', '-')}; versions "
              + ", ".join(f"{k} {v}" for k, v in data["versions"].items()))
        fresh = {}
        for r in data["rows"]:
            fresh.setdefault((r["mesh"], r["method"]), []).append(r)
        rows.update(fresh)
    meshes_seen = list(dict.fromkeys(m for m, _ in rows))
    verdicts = []
    for mesh_id in meshes_seen:
        print(f"\n### {mesh_id}\n")
        print("| method | use | status | V | s | s (search) | tries | Hd | Q_avg | Q_min | "
              "Q_min range | rho | valid |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for (m, method), mine in rows.items():
            if m == mesh_id:
                for r in mine:
                    print(fmt(r))
                verdicts.append({"mesh": mesh_id, "method": method, **verdict(mine)})
    report_verdicts(verdicts)
    summary([r for mine in rows.values() for r in mine], verdicts)
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--methods", help="comma-separated subset of the competitor adapters")
    ap.add_argument("--meshes", default="knot,hand", help="comma-separated: knot, hand, patch")
    ap.add_argument("--target", type=int, default=10000)
    ap.add_argument("--spread", default=",".join(f"{x:g}" for x in SPREAD),
                    help="multiples of N each use runs at (default %(default)s; 1: one run)")
    ap.add_argument("--json", help="also write the rows here")
    ap.add_argument("--from-json", help="print stored runs (comma-separated JSON files) instead")
    args = ap.parse_args()
    if args.from_json:
        return from_json(args.from_json.split(","))
    wanted = set(args.methods.split(",")) if args.methods else None
    uses = [u for make in USES for u in make() if wanted is None or u.method in wanted]
    missing = sorted({u.method for u in uses if not is_available(u.method)[0]})
    for name in missing:
        print(f"(unavailable: {name}: {is_available(name)[1][:120]})")
    uses = [u for u in uses if u.method not in missing]
    methods = list(dict.fromkeys(u.method for u in uses))
    print(environment_line())
    vers = versions(methods)
    print("versions: " + ", ".join(f"{k} {v}" for k, v in vers.items()))
    spread = tuple(float(x) for x in args.spread.split(","))
    print(f"each use at N x {', '.join(f'{x:g}' for x in spread)}; Q_min tolerance "
          f"{Q_MIN_TOL}; comparable Hd: <= {HD_FACTOR} x the plain call's\n")
    print("Uses (the call each row makes; N = target vertices, F_N = its Euler face budget, "
          "h / l / n = the knob found by the adapter's size search):\n")
    for u in uses:
        print(f"- {u.method} / {u.label} ({u.kind}): `{u.call}`")
    from remeshbench.metrics import Reference

    rows, verdicts = [], []
    for mesh_id, (v, f) in meshes(args.meshes.split(",")):
        reference = Reference((v, f))
        lo, hi = WINDOW[0] * args.target, WINDOW[1] * args.target
        print(f"\n### {mesh_id} ({len(v)} vertices) -> {args.target}; window [{lo:.0f}, "
              f"{hi:.0f}]\n")
        print("| method | use | status | V | s | s (search) | tries | Hd | Q_avg | Q_min | "
              "Q_min range | rho | valid |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|",
              flush=True)
        for method in methods:
            mine = []
            for use in (u for u in uses if u.method == method):
                row = run_use(use, reference, v, f, args.target, spread)
                row["mesh"] = mesh_id
                print(fmt(row), flush=True)
                mine.append(row)
            verdicts.append({"mesh": mesh_id, "method": method, **verdict(mine)})
            rows += mine
        for row in (r for r in rows if r["mesh"] == mesh_id):
            if row["status"] != "ok":
                print(f"  {row['method']} / {row['use']}: {row['status']}: {row['error'][:200]}")
    report_verdicts(verdicts)
    summary(rows, verdicts)
    if args.json:
        Path(args.json).write_text(json.dumps({"environment": environment_line(),
                                               "versions": vers, "target": args.target,
                                               "spread": spread, "rows": rows,
                                               "verdicts": verdicts}, indent=1, default=str))
    return 0


if __name__ == "__main__":
    if sys.argv[1:2] == ["--child"]:
        sys.exit(child_main(*sys.argv[2:5]))
    sys.exit(main())
