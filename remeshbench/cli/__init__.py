"""The ``remeshbench`` command line. Each subcommand lives in its own module of this package and
exposes ``register(subparsers)``; this module only assembles them, turns the reST of docstrings
used as help texts into plain text, and makes a typed error a one-line message, not a traceback.
"""

from __future__ import annotations

import argparse
import re
import sys

from .. import __version__
from ..errors import RemeshError
from . import check_method, compare, datasets, evaluate, history, methods, remesh, report, run, show

#: The subcommand modules, in the order of ``--help``; each has ``register(subparsers)`` and
#: imports what its command needs only when it runs (start-up cost of ``--help``).
_COMMANDS = (remesh, evaluate, datasets, methods, run, report, show, compare, history, check_method)

#: The top-level --help text (plain text, not the module docstring: that one is for developers).
DESCRIPTION = (
    "remeshbench remeshes triangle meshes with the CSF method and its competitors, measures each "
    "result against its original, and runs benchmark suites that end in the paper's tables and "
    "figures. Run 'remeshbench COMMAND --help' for the options of one command.")

_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`(~?)([^`<]*?)(?:\s*<[^>]*>)?`")


def plain_text(text: str) -> str:
    """Help text without reST markup: ``code`` -> 'code', :func:`~a.b.c` -> c (a.b.c without ~)."""
    text = _ROLE.sub(lambda m: m.group(2).rsplit(".", 1)[-1] if m.group(1) else m.group(2), text)
    text = re.sub(r"``([^`]+)``", r"'\1'", text)
    return re.sub(r"(?<![\w`])`([^`]+)`(?![\w`])", r"'\1'", text)


def _plain_subparsers(sub) -> None:
    """Every subcommand's description/help/epilog goes through :func:`plain_text` (modules pass
    their docstrings)."""
    add_parser = sub.add_parser

    def add(name, **kwargs):
        for key in ("description", "help", "epilog"):
            if isinstance(kwargs.get(key), str):
                kwargs[key] = plain_text(kwargs[key])
        return add_parser(name, **kwargs)

    sub.add_parser = add


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="remeshbench", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"remeshbench {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _plain_subparsers(sub)
    for module in _COMMANDS:
        module.register(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except RemeshError as err:  # a typed error no command caught: one line, no traceback
        print(f"remeshbench {args.command}: {type(err).__name__}: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"remeshbench {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
