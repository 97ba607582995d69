"""The ``remeshbench`` command line. Each subcommand lives in its own module of this package and
exposes ``register(subparsers)``; this module only assembles them."""

from __future__ import annotations

import argparse
import importlib
import sys

# Subcommand modules, imported lazily only when present, so the CLI grows one file at a time.
_COMMANDS = ["remesh", "evaluate", "datasets", "methods", "run", "report", "compare", "history",
             "check_method"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="remeshbench", description=__doc__.split("\n")[0])
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"remeshbench {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in _COMMANDS:
        try:
            module = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"{__name__}.{name}":
                continue
            raise
        module.register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
