"""What a table's caption says about the protocol behind its numbers: the size asked of every
method (and whether it was capped), the acceptance window, each method's iterations, which models
are the paper's and which stand in for them (with their cards), and where the protocol is
written down (docs/protocol.md). A reader can tell from the caption alone whether a row is
comparable with the paper's row beside it.

Everything is read from the run: run.json's spec (``window``, ``max_target_ratio`` of each group)
and mesh metadata (``card``, ``source``), and the records (``target_vertices``, ``info``).
"""

from __future__ import annotations

from .selection import finite

__all__ = ["PROTOCOL_DOC", "DEFAULT_WINDOW", "group_spec", "window_of", "target_text",
           "window_text", "iterations_text", "model_kind", "data_lines", "count_text"]

#: The page that states the comparison protocol (size search, window, seconds, repeats, seeds).
PROTOCOL_DOC = "docs/protocol.md"

#: The paper's window ("9,000~13,000" for 10,000) and the harness's default (docs/protocol.md).
DEFAULT_WINDOW = (0.9, 1.3)


def count_text(n) -> str:
    """``"10,000"``; ``"?"`` for no number."""
    return f"{int(round(float(n))):,}" if finite(n) else "?"


def group_spec(run, group: str) -> dict:
    """The spec of one group as run.json records it ({} when the run does not say)."""
    spec = (run.meta or {}).get("spec")
    groups = spec.get("groups") if isinstance(spec, dict) else None
    entry = groups.get(group) if isinstance(groups, dict) else None
    return entry if isinstance(entry, dict) else {}


def window_of(run, groups) -> tuple | None:
    """The window ``(low, high)`` of the first of ``groups`` whose spec has one; the default
    when run.json has no spec at all; None when a group's spec turned it off (``window = []``)."""
    specs = [group_spec(run, g) for g in groups]
    for spec in specs:
        if "window" in spec:
            window = spec["window"]
            return tuple(float(x) for x in window) if window else None
    return DEFAULT_WINDOW


def _caps(run, groups) -> dict:
    """group -> ``(max_target_ratio, max_target_action)`` (ratio None: no cap), for the groups
    run.json has a spec of."""
    out = {}
    for g in groups:
        spec = group_spec(run, g)
        if spec:
            ratio = spec.get("max_target_ratio")
            out[g] = (float(ratio) if finite(ratio) else None,
                      spec.get("max_target_action") or "cap")
    return out


def _cap_text(ratio: float, action: str) -> str:
    if action == "skip":
        return f"targets above {ratio:g} x the input's vertices not run"
    return f"capped at {ratio:g} x the input's vertices"


def target_text(run, part, groups, several: str = "see the target column") -> str:
    """One sentence: the vertex count(s) asked and whether a cap lowered (or left out) some
    (``several``: where a table with more than one target shows each)."""
    targets = sorted({int(t) for t in part["target_vertices"] if finite(t)}) if len(part) else []
    caps = _caps(run, groups)
    if not targets:
        return "Target: not recorded."
    if len(targets) == 1:
        text = f"Target: {count_text(targets[0])} vertices asked of every method on every model"
    else:
        text = f"Targets: {', '.join(count_text(t) for t in targets)} vertices ({several})"
    capped = {g: c for g, c in caps.items() if c[0] is not None}
    if capped and len(capped) == len(caps):
        text += (", each " + ", ".join(sorted({_cap_text(*c) for c in capped.values()}))
                 + " (max_target_ratio)")
    elif capped:
        text += (" (" + "; ".join(f"{_cap_text(*c)} in group {g}" for g, c in capped.items())
                 + "; no cap in " + ", ".join(g for g in caps if g not in capped) + ")")
    elif caps:
        text += " whatever the input's size (no cap: smaller inputs are refined)"
    return text + "."


_OUT_MARK = "marked 'out' in the v column with its size in a footnote"


def window_text(window, targets, mark: str = _OUT_MARK) -> str:
    """The acceptance window in words, with its vertex range when there is one target
    (``mark``: how the table shows a result outside it)."""
    if window is None:
        return ("Window: none (every valid result is `ok`, whatever its size); output vertices "
                "are shown per method.")
    low, high = window
    span = ""
    if len(targets) == 1:
        t = targets[0]
        span = f" = {count_text(low * t)}-{count_text(high * t)} vertices"
    return (f"Window: [{low:g}, {high:g}] x target{span} (the paper's 9,000~13,000 for 10,000): a "
            f"result inside is `ok`; outside, `target_not_reached`, kept, measured and {mark}.")


def _record_iterations(info) -> dict:
    """kind -> count of one record's ``info``: our engine's edge-reconnection loop (a list of
    per-iteration entries), the CSF smoothing (``field.iterations``), a Lloyd or particle count
    (``iterations``) and the dual-mesh Lloyd (``mesh_iterations``)."""
    if not isinstance(info, dict):
        return {}
    out = {}
    value = info.get("iterations")
    if isinstance(value, list):
        out["edge reconnection"] = len(value)
    elif finite(value):
        out["sample Lloyd" if "mesh_iterations" in info else "relaxation"] = int(value)
    if finite(info.get("mesh_iterations")):
        out["dual-mesh Lloyd"] = int(info["mesh_iterations"])
    field = info.get("field")
    if isinstance(field, dict) and finite(field.get("iterations")):
        out["CSF smoothing"] = int(field["iterations"])
    return out


def iterations_text(part, methods) -> str:
    """One sentence: per method, the iterations its records report (a range over the models),
    e.g. ``csf 5 edge reconnection + 6-11 CSF smoothing; particle 50 relaxation``. Methods
    whose records report none are left out (they have no iteration count)."""
    if not len(part) or "info" not in part.columns:
        return ""
    pieces = []
    for method in methods:
        counts: dict = {}
        for info in part.loc[part["method"] == method, "info"]:
            for kind, n in _record_iterations(info).items():
                counts.setdefault(kind, []).append(n)
        if counts:
            kinds = " + ".join(f"{min(v)}" + (f"-{max(v)}" if max(v) != min(v) else "") + f" {k}"
                               for k, v in counts.items())
            pieces.append(f"{method} {kinds}")
    return ("Iterations (as each method's records report them): " + "; ".join(pieces) + "."
            if pieces else "")


def model_kind(mesh: str, model, standin: bool) -> str:
    """``"paper's"`` (one of the paper's models), ``"stand-in"`` or ``"not in paper"``."""
    if standin:
        return "stand-in"
    return "paper's" if model else "not in paper"


def data_lines(meshes, matched, standins, meta) -> list:
    """One line per model: its input size, whether it is the paper's model or a stand-in (for
    which paper model, with the stand-in's card), or a model the paper did not use."""
    lines = []
    for mesh in meshes:
        info = meta.get(mesh) or {}
        size = info.get("vertices")
        head = f"{mesh} ({count_text(size)} v)" if finite(size) else mesh
        model = matched.get(mesh)
        if mesh in standins:
            card = info.get("card") or info.get("note") or "no card recorded"
            target = f" for the paper's '{model}'" if model else ""
            lines.append(f"{head}: stand-in{target}; card: {card}")
        elif model:
            lines.append(f"{head}: the paper's '{model}'")
        else:
            lines.append(f"{head}: not one of the paper's models")
    return lines
