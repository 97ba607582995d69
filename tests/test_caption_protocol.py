"""What a table's caption says about the targets: no cap, a cap lowering them, or targets above
the input left out (reports.protocol.target_text, from run.json's spec)."""

from types import SimpleNamespace

import pandas as pd

from remeshbench.reports.protocol import target_text


def _run(**groups):
    return SimpleNamespace(meta={"spec": {"groups": groups}})


def test_the_caption_says_how_targets_above_the_input_were_treated():
    part = pd.DataFrame({"target_vertices": [1000.0, 5000.0]})
    skip = _run(grid={"max_target_ratio": 1.0, "max_target_action": "skip"})
    assert "targets above 1 x the input's vertices not run" in target_text(skip, part, ["grid"])
    cap = _run(grid={"max_target_ratio": 0.5})  # no action recorded: an older run, "cap"
    assert "each capped at 0.5 x the input's vertices" in target_text(cap, part, ["grid"])
    mixed = target_text(_run(grid={"max_target_ratio": 1.0, "max_target_action": "skip"},
                             timing={"max_target_ratio": None}), part, ["grid", "timing"])
    assert "not run in group grid; no cap in timing" in mixed
    assert "no cap: smaller inputs are refined" in target_text(_run(q={"window": [0.9, 1.3]}), part, ["q"])
