"""Run specifications: TOML parsing, shipped presets, CLI overrides, errors naming file and key."""

import pytest

from remeshbench.bench.plan import targets_for
from remeshbench.bench.spec import (ALL_AVAILABLE, GroupSpec, SpecError, list_presets, load_preset,
                                    load_spec, parse_spec)
from remeshbench.cli import build_parser
from remeshbench.cli.run import build_spec


def _args(*argv):
    return build_parser().parse_args(["run", *argv])


PAPER_METHODS = ["adaptive-dunyach", "cvt-lloyd", "particle", "delaunay-gpu", "csf",
                 "csf-authors-code"]


def test_presets_ship_the_papers_protocol():
    assert {"default", "paper", "paper-small"} <= set(list_presets())
    paper = load_preset("paper")
    quality, timing, grid = paper.groups
    assert (quality.name, timing.name, grid.name) == ("quality", "timing", "timing-grid")
    assert quality.suites == ["paper-shrec", "paper-modelnet"]
    assert [m.name for m in quality.methods] == PAPER_METHODS
    assert quality.targets == [10000] and quality.window == (0.9, 1.3)
    # Figure 16: the paper's methods at 10k over the paper's inputs, 3 repeats, one at a time
    assert timing.suites == ["scaling"] and timing.timing and timing.repeats == 3
    assert timing.suite_options == {"sizes": [5000, 10000, 50000, 100000]}
    assert [(m.name, m.label) for m in timing.methods] == [
        ("adaptive-dunyach", "adaptive-dunyach"), ("cvt-lloyd", "cvt-lloyd"),
        ("particle", "particle"), ("delaunay-gpu", "delaunay-gpu"), ("csf", "csf"),
        ("csf", "csf-1thread")]
    assert timing.methods[-1].params == {"threads": 1}
    assert timing.targets == [10000] and timing.max_target_ratio is None
    # Table 5's other rows: ours over 1k, 5k, 50k, never above the input (the paper's "-")
    assert grid.timing and grid.repeats == 3 and grid.suite_options == timing.suite_options
    assert [(m.label, m.params) for m in grid.methods] == [("csf", {}),
                                                          ("csf-1thread", {"threads": 1})]
    assert grid.targets == [1000, 5000, 50000] and grid.max_target_ratio == 1.0
    assert grid.max_target_action == "skip"
    default = load_preset("default")
    assert default.groups[0].suites == ["builtin"] and default.groups[0].methods == ALL_AVAILABLE
    # one limit per group, for every method (a method entry cannot carry its own): 16 CPU s,
    # wall backstop 10 x that (the preset's comment gives the measurement behind 16)
    assert [(g.timeout, g.wall_backstop) for g in default.groups] == [(16, 10)]
    # the cap belongs to the default preset: its all-available methods include simplifiers
    assert default.groups[0].max_target_ratio == 0.5


#: Vertex counts of every stand-in of the paper preset (docs/datasets.md), smallest to largest.
STANDIN_SIZES = [1138, 1197, 1264, 3897, 5246, 5400, 8231, 8629, 9210, 9770, 10000, 12977,
                 15843, 17495, 23984, 26002, 44460, 50068]


def test_the_paper_preset_asks_every_model_for_10k_without_a_cap():
    """The paper's protocol: every quality-group method asked for 10,000 vertices whatever the
    input (the paper's methods refine as well as coarsen). Putting max_target_ratio = 0.5 back
    into the preset asks the 1.2k hand for 598 vertices, and this goes red."""
    quality, timing, _ = load_preset("paper").groups
    assert quality.max_target_ratio is None
    for n in STANDIN_SIZES:
        assert targets_for(n, quality) == [10000], n
    assert targets_for(5000, timing) == [10000]  # Figure 16's 5k input is refined too
    small = load_preset("paper-small")
    assert [m.name for m in small.groups[0].methods] == PAPER_METHODS
    assert small.groups[0].window == quality.window and small.groups[0].max_target_ratio is None
    assert targets_for(1197, small.groups[0]) == [10000]  # the paper's target, refined 8x


def test_no_cap_and_a_mesh_list_in_a_spec(tmp_path):
    spec = parse_spec({"groups": {"g": {"suites": ["quick"], "max_target_ratio": False,
                                        "meshes": ["pymeshlab/bone"]}}}, "here")
    assert spec.groups[0].max_target_ratio is None and spec.groups[0].meshes == ["pymeshlab/bone"]
    assert parse_spec({"groups": {"g": {"suites": ["quick"]}}}).groups[0].max_target_ratio is None
    with pytest.raises(SpecError, match="groups.g.max_target_ratio: must be > 0"):
        parse_spec({"groups": {"g": {"suites": ["quick"], "max_target_ratio": 0}}}, "here")
    with pytest.raises(SpecError, match="groups.g.meshes: expected a non-empty list"):
        parse_spec({"groups": {"g": {"suites": ["quick"], "meshes": []}}}, "here")
    assert build_spec(_args("--preset", "default", "--max-target-ratio", "none")).groups[
        0].max_target_ratio is None
    assert build_spec(_args("--preset", "paper", "--max-target-ratio", "0.5")).groups[
        0].max_target_ratio == 0.5


def test_a_mesh_list_picks_members_and_names_unknown_ids():
    from remeshbench.bench.plan import resolve_suites
    from remeshbench.errors import InvalidInputError

    spec = parse_spec({"groups": {"g": {"suites": ["quick", "scaling"],
                                        "suite_options": {"sizes": [500]},
                                        "meshes": ["procedural/sphere-n2000-s0"]}}})
    suites = resolve_suites(spec)
    assert list(suites) == [("g", "quick")]  # scaling has none of them: left out
    assert [e.id for e in suites[("g", "quick")].entries] == ["procedural/sphere-n2000-s0"]
    spec.groups[0].meshes = ["procedural/sphere-n2000-s0", "no/such-mesh"]
    with pytest.raises(InvalidInputError, match="no/such-mesh not in suite"):
        resolve_suites(spec)


def test_a_spec_file_round_trips(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text("""
executor = "dask"
jobs = 3
out = "results/mine"
[groups.a]
suites = ["quick"]
methods = ["csf", {name = "csf", label = "csf-1t", params = {threads = 1}}]
targets = [500, 800]
seeds = [0, 1]
repeats = 2
timeout = 30
memory_mb = 2000
samples = 2000
timing = true
repair = false
window = []
""")
    spec = load_spec(path)
    g = spec.groups[0]
    assert (spec.executor, spec.jobs, spec.out, spec.source) == ("dask", 3, "results/mine", str(path))
    assert [m.label for m in g.methods] == ["csf", "csf-1t"] and g.methods[1].params == {"threads": 1}
    assert (g.targets, g.seeds, g.repeats, g.timeout, g.memory_mb, g.samples) == (
        [500, 800], [0, 1], 2, 30.0, 2000, 2000)
    assert g.timing and not g.repair and g.window is None
    assert spec.to_dict()["groups"]["a"]["methods"][1] == {"name": "csf", "label": "csf-1t",
                                                           "params": {"threads": 1}}


@pytest.mark.parametrize("body, key, problem", [
    ('[groups.a]\nsuites = ["quick"]\ntargets = ["many"]', "groups.a.targets[0]", "integer"),
    ('[groups.a]\nsuites = ["quick"]\nrepeats = 0', "groups.a.repeats", ">= 1"),
    ('[groups.a]\nmethods = ["csf"]', "groups.a.suites", "missing"),
    ('[groups.a]\nsuites = ["quick"]\nmethods = "csf"', "groups.a.methods", "all-available"),
    ('[groups.a]\nsuites = ["quick"]\nmethods = [{name = "csf", params = 3}]',
     "groups.a.methods[0].params", "table"),
    ('[groups.a]\nsuites = ["quick"]\nmethods = ["csf", "csf"]', "groups.a.methods[1].label", "twice"),
    ('[groups.a]\nsuites = ["quick"]\ntimeout = -1', "groups.a.timeout", "> 0"),
    ('[groups.a]\nsuites = ["quick"]\ntiming = "yes"', "groups.a.timing", "true or false"),
    ('[groups.a]\nsuites = ["quick"]\nwindow = [1.2, 1.3]', "groups.a.window", "low <= 1"),
    ('[groups.a]\nsuites = ["quick"]\ntargts = [5]', "groups.a", "unknown keys ['targts']"),
    ('executor = "slurm"\n[groups.a]\nsuites = ["quick"]', "executor", "local, dask"),
    ('jobs = 2', "groups", "at least one"),
])
def test_errors_name_the_file_and_the_key(tmp_path, body, key, problem):
    path = tmp_path / "bad.toml"
    path.write_text(body)
    with pytest.raises(SpecError) as err:
        load_spec(path)
    assert str(err.value).startswith(f"{path}: {key}: ") and problem in str(err.value)


def test_unreadable_and_invalid_toml_are_spec_errors(tmp_path):
    with pytest.raises(SpecError, match="cannot read"):
        load_spec(tmp_path / "absent.toml")
    (tmp_path / "x.toml").write_text("[groups.a\n")
    with pytest.raises(SpecError, match="not valid TOML"):
        load_spec(tmp_path / "x.toml")
    with pytest.raises(SpecError, match="unknown preset 'nope' .*default"):
        load_preset("nope")


def test_flags_override_every_group():
    spec = build_spec(_args("--preset", "paper", "--suite", "quick", "--methods", "csf,isotropic-ours",
                            "--target-vertices", "500,900", "--repeats", "2", "--seed", "4",
                            "--timeout", "9", "--samples", "2000", "--limit", "1", "--root", "/x",
                            "--no-repair", "--jobs", "3", "--out", "o"))
    for g in spec.groups:
        assert g.suites == ["quick"] and g.suite_options == {}
        assert [m.name for m in g.methods] == ["csf", "isotropic-ours"]
        assert (g.targets, g.repeats, g.seeds, g.timeout, g.samples, g.limit, g.root, g.repair) == (
            [500, 900], 2, [4], 9.0, 2000, 1, "/x", False)
    assert spec.groups[1].timing  # what a flag does not name stays as the spec says
    assert (spec.jobs, spec.out) == (3, "o") and "--suite" in spec.source


def test_no_arguments_is_the_default_preset():
    spec = build_spec(_args())
    assert spec.source == "preset:default" and spec.out == "results/default"
    assert spec.groups[0].methods == ALL_AVAILABLE


@pytest.mark.parametrize("argv, problem", [
    (["--target-vertices", "5,x"], "--target-vertices"),
    (["--repeats", "0"], "--repeats"),
    (["--scheduler", "tcp://h:1"], "--scheduler needs --executor dask"),
])
def test_bad_flags_are_spec_errors_in_cli_words(argv, problem):
    with pytest.raises(SpecError, match=problem):
        build_spec(_args(*argv))


def test_targets_are_capped_by_the_input_and_deduplicated():
    quality = GroupSpec("q", ["s"], targets=[10000], max_target_ratio=0.5)
    assert targets_for(50000, quality) == [10000] and targets_for(5000, quality) == [2500]
    timing = GroupSpec("t", ["s"], targets=[1000, 5000, 10000, 50000], max_target_ratio=1.0)
    assert targets_for(5000, timing) == [1000, 5000]
    assert targets_for(100000, timing) == [1000, 5000, 10000, 50000]


def test_the_table5_grid_skips_targets_above_the_input_instead_of_lowering_them():
    """The paper's "-" cells: 50k asked of the 10k input is not run. Capped instead, it ran at
    10,010 and folded three extra runs into the 10k x 10k cell (and 5,005 beside 5,000)."""
    _, _, grid = load_preset("paper").groups
    sizes = {n: targets_for(n, grid) for n in (5005, 10010, 50068, 100000)}
    assert sizes == {5005: [1000, 5000], 10010: [1000, 5000], 50068: [1000, 5000, 50000],
                     100000: [1000, 5000, 50000]}
    assert load_preset("paper-small").groups[2].max_target_action == "skip"
    capped = GroupSpec("t", ["s"], targets=[1000, 50000], max_target_ratio=1.0)
    assert targets_for(10010, capped) == [1000, 10010]  # "cap", the default, lowers it
    assert parse_spec({"groups": {"g": {"suites": ["s"], "max_target_ratio": 1.0,
                                        "max_target_action": "skip"}}}).groups[0] \
        .max_target_action == "skip"
    with pytest.raises(SpecError, match="groups.g.max_target_action: expected one of 'cap', "
                                        "'skip', got 'drop'"):
        parse_spec({"groups": {"g": {"suites": ["s"], "max_target_action": "drop"}}}, "here")


def test_parse_spec_without_a_file_names_its_source():
    with pytest.raises(SpecError, match="^here: groups.g.samples: "):
        parse_spec({"groups": {"g": {"suites": ["quick"], "samples": 1.5}}}, "here")
