"""``remeshbench remesh IN OUT --method NAME``: remesh one file with any method, write the result.

The method runs in a child process (:func:`remeshbench.bench.isolation.run_isolated`), so a
method that crashes, hangs or exhausts memory gives a status and a message instead of a dead
shell. Everything that can be checked is checked before the method runs: the method's name and
availability, the parameters, the output path (format from its extension, a folder that exists
and can be written) and the input file. docs/cli.md describes the choices.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import textwrap
from pathlib import Path

from .._json import jsonable
from ..errors import InvalidInputError, RemeshError
from ..results import Status
from ._progress import Elapsed

#: Keys of our engine's parameters that have their own flag (methods of family "ours" only).
SHORTCUTS = ("variant", "scale", "iterations", "threads")

EXIT_CODES = """\
exit codes:
  0  status ok: the result is valid and written
  1  the method failed: exception, crash, timeout, oom, or invalid_output (the invalid mesh is
     still written when it can be, for inspection; "written" in --json says whether it was)
  2  nothing was run: bad arguments, unknown method, unreadable input file, unusable output path
  3  target_not_reached: a valid mesh outside the asked vertex count (written)
  4  unavailable: the method's package is not installed (the message names the install command)
"""
_EXIT = {Status.OK: 0, Status.TARGET_NOT_REACHED: 3, Status.UNAVAILABLE: 4}  # every other: 1


def register(sub) -> None:
    p = sub.add_parser("remesh", help="remesh one mesh file (OBJ, PLY, OFF, STL) with any method",
                       description=textwrap.fill(
                           "Remesh one mesh file with any method (ours or a third party's), run in"
                           ' a child process so that a crash, hang or memory blow-up is reported '
                           "as a status, and write the result in the format of the output's "
                           'extension.', 79),
                       epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("input", help="input mesh file")
    p.add_argument("output", help="output mesh file; the format follows the extension")
    p.add_argument("--method", default="csf",
                   help="method name (see 'remeshbench methods') or module:Class (default: csf)")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--target-vertices", type=int, metavar="N",
                      help="vertex count to aim for")
    size.add_argument("--scale", type=float,
                      help="global target-length multiplier (our engine's methods)")
    p.add_argument("--variant", choices=["paper", "authors-code"],
                   help="CSF variant (our engine's methods)")
    p.add_argument("--iterations", type=int,
                   help="edge-reconnection iterations (our engine's methods)")
    p.add_argument("--threads", type=int,
                   help="worker threads, default all cores (our engine's methods)")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="a parameter of the method, repeatable; VALUE is read as JSON when it "
                        "parses (3, 0.5, true, [1,2], \"x\"), else taken as a string")
    p.add_argument("--timeout", type=float, default=3600.0, metavar="S",
                   help="seconds before the method is killed (status timeout; default 3600)")
    p.add_argument("--memory-mb", type=int, metavar="M",
                   help="address-space limit of the method's process (status oom when hit)")
    p.add_argument("--mkdir", action="store_true",
                   help="create the output's folder when it does not exist (else an error)")
    p.add_argument("--json", action="store_true",
                   help="print the result as one JSON object, the last line of stdout")
    p.set_defaults(func=run)


def parse_params(items) -> dict:
    """``["k=v", ...]`` -> dict; each value as JSON when it parses, else the string itself.

    Raises
    ------
    InvalidInputError
        An item without ``=`` or with an empty key, or a key given twice.
    """
    params: dict = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InvalidInputError(f"--param {item!r}: expected KEY=VALUE")
        if key in params:
            raise InvalidInputError(f"--param {key} given twice")
        try:
            params[key] = json.loads(text)
        except ValueError:
            params[key] = text
    return params


def _method_params(args, info) -> dict:
    params = parse_params(args.param)
    for key in SHORTCUTS:
        value = getattr(args, key)
        if value is None:
            continue
        if info.family != "ours":
            raise InvalidInputError(
                f"--{key} is a shortcut for our engine's methods (csf, csf-authors-code, "
                f"isotropic-ours, adaptive-dunyach, csf-nosmooth); for {info.name} pass "
                f"--param {key}=VALUE if it takes that parameter")
        if key in params:
            raise InvalidInputError(f"{key} given both as --{key} and as --param {key}=...")
        params[key] = value
    return params


def _emit(args, record: dict, text: str) -> None:
    """The human line (stdout for ok, stderr otherwise) or the JSON record (stdout, one line)."""
    if args.json:
        if text and record["status"] != Status.OK:
            print(text, file=sys.stderr)
        print(json.dumps(jsonable(record, nan_to_none=True), default=str))
    else:
        print(text, file=sys.stdout if record["status"] == Status.OK else sys.stderr)


def _refuse(args, record: dict, err: RemeshError) -> int:
    """Nothing was run: a typed error found by the checks before the method starts."""
    record.update(status=Status.EXCEPTION, error_type=type(err).__name__, error=str(err))
    _emit(args, record, f"remeshbench remesh: {type(err).__name__}: {err}")
    return 2


def _kill_children() -> None:
    """Ctrl-C: the method's process runs in its own session (so the terminal's SIGINT does not
    reach it); end it and its process group, else it would run on unseen."""
    children: set[int] = set()
    for task in Path(f"/proc/{os.getpid()}/task").glob("*"):
        try:
            children.update(int(pid) for pid in (task / "children").read_text().split())
        except (OSError, ValueError):
            pass
    for pid in children:
        try:
            os.killpg(pid, signal.SIGKILL)
        except OSError:
            try:  # not yet the leader of its own group
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass


def _judge(vertices, faces) -> tuple[str, bool, str]:
    """(status change or "", whether the mesh can be written, why) for a mesh a method returned.

    The same judgement as the runner's (metrics.validity.validity_problems on the validity
    fields): non-manifold edges or vertices, duplicate or zero-area faces make ``invalid_output``;
    such a mesh is still written (the user asked for the file and may want to look at it; it is
    not repaired). Content no file can hold -- wrong shapes, non-finite coordinates, indices out
    of range, an empty mesh -- is ``invalid_output`` and not written.
    """
    # start-up cost: `remeshbench --help` imports every subcommand's module, so the work is
    # imported when the command runs
    import numpy as np

    from ..metrics import mesh_problems, validity, validity_problems

    vertices, faces = np.asarray(vertices), np.asarray(faces)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
        return Status.INVALID_OUTPUT, False, (f"output arrays have shapes {vertices.shape} and "
                                         f"{faces.shape}, not (n, 3) and (m, 3)")
    found = mesh_problems(vertices, faces)
    if found:
        return Status.INVALID_OUTPUT, False, "; ".join(found)
    why = validity_problems(validity(vertices, faces))
    return (Status.INVALID_OUTPUT, True, why) if why else ("", True, "")


def run(args) -> int:
    # start-up cost: `remeshbench --help` imports every subcommand's module, so the work is
    # imported when the command runs
    from ..bench.isolation import run_isolated
    from ..io import check_output_path, read_mesh, write_mesh
    from ..methods import get_info, is_available

    record: dict = {"input": args.input, "output": args.output, "method": args.method,
                    "method_version": "", "params": {}, "target_vertices": args.target_vertices,
                    "status": "", "error": "", "vertices": None, "faces": None,
                    "seconds": None, "written": False}
    # -- checks, before anything runs
    try:
        info = get_info(args.method)
        record["params"] = params = _method_params(args, info)
        available, why = is_available(args.method)
        if not available:
            record.update(status=Status.UNAVAILABLE, error=why)
            _emit(args, record, f"remeshbench remesh: {args.method} is unavailable: {why}")
            return _EXIT[Status.UNAVAILABLE]
        if args.timeout is not None and not args.timeout > 0:
            raise InvalidInputError(f"--timeout must be > 0 seconds, got {args.timeout:g}")
        check_output_path(args.output, mkdir=args.mkdir,
                          hint=" (create it, or pass --mkdir to have it created)")
        mesh = read_mesh(args.input)
    except RemeshError as err:
        return _refuse(args, record, err)

    if mesh.notes:  # what reading changed (polygons triangulated, STL corners merged): said
        record["input_notes"] = list(mesh.notes)
        if not args.json:
            for note in mesh.notes:
                print(f"remeshbench remesh: {args.input}: {note}", file=sys.stderr)

    # -- the method, in its own process
    label = f"remeshing {Path(args.input).name} with {args.method}"
    try:
        with Elapsed(label):
            result = run_isolated(args.method, mesh.vertices, mesh.faces, params=params,
                                  target_vertices=args.target_vertices, timeout=args.timeout,
                                  memory_mb=args.memory_mb)
    except KeyboardInterrupt:
        _kill_children()
        print("remeshbench remesh: interrupted; the method's process was stopped", file=sys.stderr)
        return 130
    record.update(status=result.status, error=result.error, seconds=result.seconds,
                  wall_seconds=result.wall_seconds, peak_rss_mb=result.peak_rss_mb,
                  method_version=result.method_version)
    error_type = getattr(result, "error_type", "")  # when the isolation layer reports it
    if error_type:
        record["error_type"] = error_type
    variant = (result.info or {}).get("variant", params.get("variant"))
    if variant is not None:
        record["variant"] = variant

    # -- judge and write what came back
    if result.vertices is not None:
        change, writable, why = _judge(result.vertices, result.faces)
        if change and record["status"] == Status.OK:
            record.update(status=change, error=why)
        elif why:
            record["error"] = "; ".join(x for x in (record["error"], why) if x)
        record.update(vertices=int(len(result.vertices)), faces=int(len(result.faces)))
        if writable:
            try:
                write_mesh(args.output, result.vertices, result.faces)
                record["written"] = True
            except RemeshError as err:  # e.g. the disk filled up while the method ran
                record.update(status=Status.EXCEPTION, error_type=type(err).__name__, error=str(err))
    if args.json:
        record["info"] = result.info
    _emit(args, record, _summary(args, record))
    return _EXIT.get(record["status"], 1)


def _summary(args, record: dict) -> str:
    version = f" {record['method_version']}" if record["method_version"] else ""
    ran = f"{args.method}{version}" + (f", variant {record['variant']}" if "variant" in record
                                       else "")
    seconds = record["seconds"]
    took = f" in {seconds:.3f} s" if isinstance(seconds, float) and math.isfinite(seconds) else ""
    size = (f"{record['vertices']} vertices, {record['faces']} faces"
            if record["vertices"] is not None else "no mesh")
    if record["status"] == Status.OK:
        return f"{args.output}: {size}{took} ({ran})"
    where = (f"written to {args.output}" if record["written"] else f"{args.output} not written")
    return (f"remeshbench remesh: {record['status']}: {record['error'] or 'no message'} "
            f"[{ran}; {size}{took}; {where}]")
