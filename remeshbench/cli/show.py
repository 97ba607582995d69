"""``remeshbench show SOURCE -o FILE.png``: one picture of one mesh: a mesh file, or one task of
a run (``remeshbench show RUN_DIR --mesh cgal/hand --method csf --color quality -o hand.png``),
drawn off screen as the report's gallery draws it (its camera, its colour scales)."""

from __future__ import annotations

import sys


def _size(text: str):
    import argparse

    try:
        width, height = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, e.g. 800x800, got {text!r}")
    if not (64 <= width <= 8192 and 64 <= height <= 8192):
        raise argparse.ArgumentTypeError(f"size {text}: each side must be in [64, 8192]")
    return width, height


def register(sub) -> None:
    p = sub.add_parser("show", help="one picture of a mesh file or of one task of a run",
                       description=__doc__)
    p.add_argument("source", help="a mesh file (obj, ply, off, stl) or a run directory")
    p.add_argument("-o", "--out", required=True, metavar="FILE.png", help="the picture to write")
    p.add_argument("--mesh", help="run: the mesh id (or its last part: hand for cgal/hand)")
    p.add_argument("--method", help="run: the method label, or 'original'")
    p.add_argument("--target", type=int, metavar="N", help="run: the target, if several")
    p.add_argument("--color", default="plain", choices=("plain", "quality", "area", "curvature"),
                   help="colour map: plain, triangle quality Q, face area / mean, curvature "
                        "(Eq. 1; of the original for a task of a run)")
    p.add_argument("--size", type=_size, default=(800, 800), metavar="WxH",
                   help="picture size in pixels (default 800x800)")
    p.add_argument("--no-edges", action="store_true", help="do not draw the edges")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..errors import RemeshError
    from ..reports.show import show

    try:
        shown = show(args.source, args.out, mesh=args.mesh, method=args.method,
                     target=args.target, color=args.color, size=args.size,
                     edges=not args.no_edges)
    except RemeshError as exc:
        print(f"remeshbench show: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {shown.path} ({shown.title})")
    return 0
