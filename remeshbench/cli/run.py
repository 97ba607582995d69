"""``remeshbench run``: the main job. Runs methods on a dataset suite, each run isolated,
evaluates every output, and writes ``results.json`` and ``report.md`` into ``--out``."""

from __future__ import annotations

import sys
from pathlib import Path

DEFAULT_METHODS = "csf,csf-authors-code,isotropic-ours,adaptive-dunyach"


def register(sub) -> None:
    p = sub.add_parser("run", help="run methods on a suite and write results + report",
                       description=__doc__)
    p.add_argument("--suite", default="builtin", help="dataset suite (see `remeshbench datasets list`)")
    p.add_argument("--methods", default=DEFAULT_METHODS,
                   help=f"comma-separated method names (default: {DEFAULT_METHODS})")
    p.add_argument("--target-vertices", type=int, default=10000,
                   help="output size asked of every method, capped at half the input's vertices")
    p.add_argument("--timeout", type=float, default=600.0, help="seconds per run")
    p.add_argument("--memory-mb", type=int, help="address-space limit per run")
    p.add_argument("--samples", type=int, help="samples per surface for the sampled distances")
    p.add_argument("--seed", type=int, default=0, help="seed of the metrics' sampling")
    p.add_argument("--limit", type=int, help="only the first N meshes of the suite")
    p.add_argument("--out", default="results/latest", help="output directory")
    p.set_defaults(func=run)


def run(args) -> int:
    from .. import datasets
    from ..bench.runner import BenchMesh, RunConfig, run_benchmark
    from ..errors import RemeshError
    from ..reports.markdown import render_markdown

    try:
        suite = datasets.suite(args.suite)
    except RemeshError as err:
        print(f"remeshbench run: {type(err).__name__}: {err}", file=sys.stderr)
        return 2
    if args.limit:
        suite.entries = suite.entries[: args.limit]
    print(f"loading suite {args.suite!r} ({len(suite.entries)} meshes)", file=sys.stderr)
    loaded, failures = suite.load()
    for failure in failures:
        print(f"  not loaded: {failure.id}: {failure.reason}", file=sys.stderr)
    meshes = [BenchMesh(m.id, m.vertices, m.faces, m.info()) for m in loaded]
    config = RunConfig(methods=[m.strip() for m in args.methods.split(",") if m.strip()],
                       target_vertices=args.target_vertices, timeout=args.timeout,
                       memory_mb=args.memory_mb, samples=args.samples, seed=args.seed)
    out = Path(args.out)
    document = run_benchmark(meshes, config, out / "results.json",
                             failures=[f.info() for f in failures],
                             progress=lambda line: print(line, file=sys.stderr))
    document["config"]["suite"] = args.suite
    report = out / "report.md"
    report.write_text(render_markdown(document, title=f"remeshbench: suite {args.suite}"))
    print(f"wrote {out / 'results.json'} and {report}")
    return 0
