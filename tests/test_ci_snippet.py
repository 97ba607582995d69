"""The CI job of docs/track-regressions.md, tested as written.

The job's ``run: |`` block is read from the page (so the page and this test cannot drift) and
run as a shell script on real runs made by ``remeshbench run``: its ``remeshbench`` lines run
verbatim, in order, with the job's ``env``; where it checks out and installs a revision (``git
checkout ... && pip install .``), the test installs the next version of a plug-in instead -- a
remesher whose 0.2.0 runs one edge-reconnection iteration instead of five. That real regression
must fail the job; an unchanged rerun must pass it.
"""

from __future__ import annotations

import os
import re
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from remeshbench.bench.isolation import child_environment

DOC = Path(__file__).resolve().parents[1] / "docs" / "track-regressions.md"
PLUGIN = "ci-remesher"

#: The plug-in's source at one version: our engine with uniform sizing, ITERATIONS iterations.
SOURCE = textwrap.dedent('''
    """A third-party remesher for the CI test (a plain class: the plug-in contract)."""

    ITERATIONS = {iterations}


    class Remesher:
        def __init__(self, **params):
            self.params = params

        def remesh(self, vertices, faces, target_vertices=None):
            from remeshbench.methods.csf import remesh

            return remesh(vertices, faces, target_vertices=target_vertices, sizing="uniform",
                          iterations=ITERATIONS)
''')


def ci_block() -> tuple[dict, list[str]]:
    """The job's ``env`` and the lines of its ``run: |`` block, from the page."""
    text = DOC.read_text()
    section = text[text.index("## In CI"):]
    yaml = re.search(r"```yaml\n(.*?)```", section, re.S).group(1)
    env = dict(re.findall(r"(\w+): ([\w.-]+)", re.search(r"env: \{(.*?)\}", yaml).group(1)))
    lines = yaml.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "- run: |")
    indent = len(lines[start]) - len(lines[start].lstrip()) + 2
    block = []
    for line in lines[start + 1:]:
        if line.strip() and len(line) - len(line.lstrip()) <= indent:
            break
        block.append(line.strip())
    return env, [line for line in block if line]


def as_script(lines: list[str], install: Path) -> str:
    """The block as a bash script: remeshbench lines verbatim, each checkout-and-install line
    replaced by installing the next revision, the venv activation left to the test's PATH."""
    out, revision = [], 0
    for line in lines:
        if line.startswith("remeshbench ") or line == "set -e":
            out.append(line)
        elif line.startswith("git checkout ") and line.endswith("pip install ."):
            out.append(f"{install} {revision}")
            revision += 1
        elif line.startswith(". ") and line.endswith("activate"):
            continue
        else:
            raise AssertionError(f"the CI block has a line this test does not know: {line!r}")
    assert revision == 2, "the CI block should install two revisions (base, then new)"
    return "\n".join(out) + "\n"


def _revisions(root: Path, versions: list[tuple[str, int]]) -> Path:
    """One directory per revision (the plug-in at that version), and an installer script that
    makes revision K the one on the path."""
    for k, (version, iterations) in enumerate(versions):
        rev = root / f"rev{k}"
        (rev / "ci_remesher").mkdir(parents=True)
        (rev / "ci_remesher" / "__init__.py").write_text(SOURCE.format(iterations=iterations))
        info = rev / f"ci_remesher-{version}.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: ci-remesher\n"
                                       f"Version: {version}\n")
        (info / "entry_points.txt").write_text(
            f"[remeshbench.methods]\n{PLUGIN} = ci_remesher:Remesher\n")
    install = root / "install-revision"
    install.write_text(f'#!/bin/sh\nset -e\nrm -rf "{root}/site"\n'
                       f'cp -r "{root}/rev$1" "{root}/site"\n')
    install.chmod(install.stat().st_mode | stat.S_IEXEC)
    return install


def _shim(root: Path) -> Path:
    """A ``remeshbench`` command on PATH running this interpreter (what the venv provides)."""
    bin_dir = root / "bin"
    bin_dir.mkdir()
    shim = bin_dir / "remeshbench"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m remeshbench "$@"\n')
    shim.chmod(shim.stat().st_mode | stat.S_IEXEC)
    return bin_dir


def run_job(root: Path, versions) -> subprocess.CompletedProcess:
    env_vars, lines = ci_block()
    install = _revisions(root, versions)
    script = as_script(lines, install)
    env = child_environment()
    env.update(env_vars, METHODS=PLUGIN)  # the job's env, the method under test swapped in
    env["PATH"] = f"{_shim(root)}{os.pathsep}{env['PATH']}"
    env["PYTHONPATH"] = f"{root / 'site'}{os.pathsep}{env['PYTHONPATH']}"
    work = root / "checkout"
    work.mkdir()
    return subprocess.run(["bash", "-c", script], cwd=work, env=env, capture_output=True,
                          text=True, timeout=1800)


def test_the_block_is_what_the_test_runs():
    env, lines = ci_block()
    assert env["SUITE"] == "quick" and "METHODS" in env
    commands = [line for line in lines if line.startswith("remeshbench ")]
    assert [c.split()[1] for c in commands] == ["run", "run", "compare"]
    assert commands[-1].startswith("remeshbench compare runs/base runs/new")


@pytest.mark.slow
@pytest.mark.parametrize("versions, fails", [
    ([("0.1.0", 5), ("0.2.0", 1)], True),    # 0.2.0 runs one iteration instead of five
    ([("0.1.0", 5), ("0.1.0", 5)], False),   # the same code run again
])
def test_the_ci_job_fails_a_real_regression_and_passes_a_rerun(tmp_path, versions, fails):
    proc = run_job(tmp_path, versions)
    work = tmp_path / "checkout"
    assert (work / "runs" / "base" / "records.csv").exists(), proc.stderr[-3000:]
    assert (work / "runs" / "new" / "records.csv").exists(), proc.stderr[-3000:]
    report = (work / "compare.md").read_text()
    last = proc.stderr.strip().splitlines()[-1]
    if fails:
        assert proc.returncode == 1, report + proc.stderr[-2000:]
        worse = [row for row in report.splitlines() if row.startswith("| worse | quality |")]
        assert worse and all("version changed: 0.1.0 -> 0.2.0" in row for row in worse)
        assert any("Q_min" in row or "Q_avg" in row for row in worse), report
        assert last.startswith("remeshbench compare: FAIL: ") and " 0 missing" in last
    else:
        assert proc.returncode == 0, report + proc.stderr[-2000:]
        assert last.startswith("remeshbench compare: ok: 0 worse, 0 missing, 0 newly failing")
