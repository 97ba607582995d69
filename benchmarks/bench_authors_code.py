"""Our ``authors-code`` variant against the authors' released code, on their own dumps.

    python benchmarks/bench_authors_code.py [--shared ../shared] [--out results/authors_code.json]

Reads ``<shared>/data/hand.obj``, the per-vertex dumps of the released code in
``<shared>/data/authors-code/`` and that code's own output ``hand_authors_remesh.obj``
(docs/csf-method.md, "Variant authors-code"), and checks the claims the README and the docs make:

- curvature after each stage (raw, after 3 passes, after 6) within 1e-5 of the dumps (that code
  computes in single precision);
- target length per vertex within 1e-9, every vertex in the same class, same mean edge, base bin,
  thresholds and histogram;
- remeshing at scale 1 gives the released code's vertex count (21,605) within 5 %, and unlike the
  released code's output, a valid mesh (Q, duplicates and manifoldness of both are printed).

Prints one line per check and writes them to ``--out`` as JSON; exits 1 if a check fails, 2 if the
reference data is absent (it is not part of the repository).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import environment_line  # noqa: E402

DEFAULT_SHARED = Path(__file__).resolve().parents[1].parent / "shared"
RELEASED_VERTICES = 21605  # the released code's output on hand.obj at scale 1 (docs)


def _mesh_row(v, f, reference):
    from remeshbench.metrics import evaluate

    r = evaluate(reference, (v, f))
    return {k: r[k] for k in ("vertices", "faces", "Q_avg", "Q_min", "Hd", "duplicate_faces",
                              "nonmanifold_edges", "degenerate_faces", "edge_manifold",
                              "vertex_manifold", "euler_kept")}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--shared", type=Path, default=DEFAULT_SHARED)
    parser.add_argument("--out", type=Path, default=Path("results") / "authors_code.json")
    args = parser.parse_args()
    data = args.shared / "data"
    ref = data / "authors-code"
    if not (ref / "hand_sizing.txt").exists() or not (data / "hand.obj").exists():
        print(f"bench_authors_code: reference data absent under {data} (hand.obj and "
              "authors-code/hand_*.txt; not part of the repository)", file=sys.stderr)
        return 2

    from remeshbench.io import read_mesh
    from remeshbench.methods.authors_dumps import read_sizing_dump
    from remeshbench.methods.csf import csf_field, remesh

    print(environment_line())
    mesh = read_mesh(data / "hand.obj")
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    field = csf_field(v, f, variant="authors-code")
    checks = []

    def check(name, value, bound, ok):
        checks.append({"check": name, "value": value, "bound": bound, "ok": bool(ok)})
        print(f"{'ok  ' if ok else 'FAIL'} {name}: {value} (bound {bound})")

    check("vertex order kept (same count as the dumps)", len(field["vertices"]), len(v),
          len(field["vertices"]) == len(v))
    for key, dump in (("raw", "hand_rawN.txt"), ("intermediate", "hand_HN.txt"),
                      ("smoothed", "hand_curv.txt")):
        err = float(np.abs(np.asarray(field[key]) - np.loadtxt(ref / dump)).max())
        check(f"curvature '{key}' max |ours - {dump}|", err, 1e-5, err <= 1e-5)
    header, bins, sizes = read_sizing_dump(ref / "hand_sizing.txt")
    err = float(np.abs(np.asarray(field["target_length"]) - sizes).max())
    check("target length max |ours - hand_sizing.txt|", err, 1e-9, err <= 1e-9)
    factors = np.array([1.8, 1.4, 1.0, 0.8, 0.6])
    want = np.argmin(np.abs(sizes[:, None] / header["L_ave"] - factors[None]), axis=1)
    same = float(np.mean(np.asarray(field["vertex_class"]) == want))
    check("share of vertices in the same class", same, 1.0, same == 1.0)
    err = abs(field["mean_edge"] - header["L_ave"])
    check("mean edge |ours - L_ave|", err, 1e-15, err <= 1e-15)
    err = float(np.abs(np.asarray(field["thresholds"]) - header["li"]).max())
    check("thresholds max |ours - li|", err, 1e-9, err <= 1e-9)
    check("histogram identical", bool(np.array_equal(field["histogram"], bins)), True,
          np.array_equal(field["histogram"], bins))

    t = time.perf_counter()
    ov, of, info = remesh(v, f, variant="authors-code", scale=1.0)
    seconds = time.perf_counter() - t
    ours_row = _mesh_row(ov, of, (v, f))
    rel = abs(len(ov) - RELEASED_VERTICES) / RELEASED_VERTICES
    check(f"remesh at scale 1: vertices vs the released code's {RELEASED_VERTICES}",
          len(ov), "within 5 %", rel <= 0.05)
    valid = (ours_row["edge_manifold"] and ours_row["vertex_manifold"] and ours_row["euler_kept"]
             and ours_row["duplicate_faces"] == 0 and ours_row["degenerate_faces"] == 0)
    check("our authors-code output is valid", bool(valid), True, valid)
    rows = {"ours authors-code, scale 1": {**ours_row, "seconds": seconds}}
    theirs = data / "hand_authors_remesh.obj"
    if theirs.exists():
        m = read_mesh(theirs)  # as written: read_mesh does not clean
        rows["released code, scale 1 (its own output)"] = _mesh_row(
            np.asarray(m.vertices), np.asarray(m.faces), (v, f))
    print()
    print("| result on hand.obj | vertices | Q_avg | Q_min | Hd | duplicate faces | "
          "non-manifold edges |")
    print("|---|---|---|---|---|---|---|")
    for name, r in rows.items():
        print(f"| {name} | {r['vertices']} | {r['Q_avg']:.3f} | {r['Q_min']:.3f} | {r['Hd']:.4f} | "
              f"{r['duplicate_faces']} | {r['nonmanifold_edges']} |")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"environment": environment_line(), "checks": checks,
                                    "meshes": rows}, indent=2, default=float))
    failed = [c["check"] for c in checks if not c["ok"]]
    print(f"\n{len(checks) - len(failed)} of {len(checks)} checks pass; written to {args.out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
