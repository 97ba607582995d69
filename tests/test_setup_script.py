"""scripts/setup.sh's decisions, tried without touching the machine.

The script is copied into a throw-away checkout (with scripts/debian-packages.txt, the real list)
and run with fake ``dpkg-query`` / ``apt-get`` (DPKG_QUERY / APT_GET) and fake Python interpreters
that only log how they were called. So the tests see which Debian packages it would install,
whether it reuses or creates the virtual environment, whether it reinstalls the package (the
stamp), and which environment it uses when one is active -- and nothing is installed.
"""

import os
import shutil
import stat
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "scripts" / "setup.sh"
PACKAGE_LIST = REPO / "scripts" / "debian-packages.txt"

pytestmark = pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")


def _listed_packages():
    names = []
    for line in PACKAGE_LIST.read_text().splitlines():
        words = line.split()
        if words and not words[0].startswith("#"):
            names.append(words[0])
    return names


def _executable(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return path


class Sandbox:
    """A fake checkout plus fake system tools; ``run()`` calls its copy of setup.sh."""

    def __init__(self, tmp: Path):
        self.tmp = tmp
        self.checkout = tmp / "checkout"
        (self.checkout / "scripts").mkdir(parents=True)
        shutil.copy(SCRIPT, self.checkout / "scripts" / "setup.sh")
        shutil.copy(PACKAGE_LIST, self.checkout / "scripts" / "debian-packages.txt")
        # what the install stamp hashes
        (self.checkout / "pyproject.toml").write_text("[project]\nname = 'x'\n")
        (self.checkout / "CMakeLists.txt").write_text("project(x)\n")
        (self.checkout / "cpp").mkdir()
        (self.checkout / "cpp" / "a.cpp").write_text("int a;\n")
        (self.checkout / "remeshbench").mkdir()
        (self.checkout / "remeshbench" / "__init__.py").write_text("")
        self.log = tmp / "calls.log"
        self.log.touch()
        self.installed = tmp / "installed.txt"
        self.installed.write_text("")
        self.dpkg = _executable(tmp / "bin" / "dpkg-query", f"""#!/bin/sh
for a in "$@"; do last=$a; done
if grep -qx "$last" {self.installed}; then printf 'install ok installed'; exit 0; fi
echo "dpkg-query: no packages found matching $last" >&2
exit 1
""")
        self.apt = _executable(tmp / "bin" / "apt-get", f"""#!/bin/sh
echo "apt-get $*" >> {self.log}
""")
        # A fake interpreter: "-m venv DIR" makes DIR/bin/python a copy of itself; the venv check
        # and the import check answer from marker files; everything else is only logged.
        self.python = _executable(tmp / "bin" / "fake-python3", f"""#!/bin/sh
echo "python $*" >> {self.log}
case "$*" in
  *"-m venv "*) mkdir -p "$3/bin"; cp "$0" "$3/bin/python"; exit 0 ;;
  *sys.prefix*) [ -e "$(dirname "$0")/../NOT-A-VENV" ] && exit 1; exit 0 ;;
  *remeshbench._core*) [ -e "$(dirname "$0")/../CORE-BROKEN" ] && exit 1; exit 0 ;;
  *tomllib*) [ -e "$(dirname "$0")/../NO-TOMLLIB" ] && exit 1
             printf 'scikit-build-core>=0.10\nnanobind>=2.4\n'; exit 0 ;;
esac
exit 0
""")

    def make_venv(self, path: Path) -> Path:
        _executable(path / "bin" / "python", self.python.read_text())
        return path

    def run(self, *args, **env):
        full = {k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"}
        full.update(DPKG_QUERY=str(self.dpkg), APT_GET=str(self.apt), PYTHON=str(self.python))
        full.update({k: str(v) for k, v in env.items()})
        self.log.write_text("")
        r = subprocess.run(["bash", str(self.checkout / "scripts" / "setup.sh"), *args],
                           capture_output=True, text=True, env=full, timeout=60)
        r.calls = self.log.read_text().splitlines()
        return r


@pytest.fixture
def box(tmp_path):
    return Sandbox(tmp_path)


def _to_install(stdout: str):
    for line in stdout.splitlines():
        if line.startswith("setup: Debian packages to install: "):
            return line.split(": ", 2)[2].split()
    return []


# --- Debian packages ---------------------------------------------------------------------------


def test_bare_system_would_install_every_listed_package(box):
    r = box.run("--dry-run")
    assert r.returncode == 0, r.stderr
    wanted = _listed_packages()
    for name in ("python3-venv", "python3-dev", "g++", "cmake", "libusb-1.0-0", "libgomp1"):
        assert name in wanted
    assert _to_install(r.stdout) == wanted
    assert not [c for c in r.calls if c.startswith("apt-get")], "a dry run must not call apt-get"


def test_only_missing_packages_are_installed(box):
    wanted = _listed_packages()
    box.installed.write_text("\n".join(wanted[1:]) + "\n")
    r = box.run("--dry-run")
    assert _to_install(r.stdout) == wanted[:1]
    box.installed.write_text("\n".join(wanted) + "\n")
    r = box.run("--dry-run")
    assert "Debian packages: all present" in r.stdout and _to_install(r.stdout) == []


@pytest.mark.skipif(os.geteuid() != 0, reason="apt-get is only called as root")
def test_apt_get_is_called_with_the_missing_packages_only(box):
    wanted = _listed_packages()
    box.installed.write_text("\n".join(wanted[2:]) + "\n")
    box.make_venv(box.checkout / ".venv")
    r = box.run()
    assert r.returncode == 0, r.stderr
    apt = [c for c in r.calls if c.startswith("apt-get")]
    assert apt[0] == "apt-get update -qq"
    assert apt[1] == "apt-get install -y -qq --no-install-recommends " + " ".join(wanted[:2])


def test_without_dpkg_query_packages_are_skipped_with_a_hint(box):
    r = box.run("--dry-run", DPKG_QUERY=box.tmp / "no-such-dpkg-query")
    assert r.returncode == 0
    assert "skipping Debian packages" in r.stdout and "libusb-1.0-0" in r.stdout


# --- the virtual environment -------------------------------------------------------------------


def test_no_venv_is_created_in_the_checkout(box):
    r = box.run("--dry-run")
    assert f"creating the virtual environment {box.checkout / '.venv'}" in r.stdout
    assert not (box.checkout / ".venv").exists()


def test_an_existing_venv_is_reused(box):
    box.make_venv(box.checkout / ".venv")
    r = box.run("--dry-run")
    assert f"reusing the virtual environment {box.checkout / '.venv'}" in r.stdout
    assert "creating" not in r.stdout


def test_a_directory_that_is_not_a_venv_is_replaced(box):
    venv = box.make_venv(box.checkout / ".venv")
    (venv / "NOT-A-VENV").touch()
    r = box.run("--dry-run")
    assert "creating the virtual environment" in r.stdout


def test_creating_the_venv_uses_PYTHON_then_installs(box):
    box.installed.write_text("\n".join(_listed_packages()) + "\n")
    r = box.run()
    assert r.returncode == 0, r.stderr
    venv = box.checkout / ".venv"
    assert r.calls[0] == f"python -m venv {venv}"
    pip = "python -m pip install --disable-pip-version-check -q"
    assert f"{pip} --upgrade pip" in r.calls
    # build requirements into the venv, then a build in it (no isolated build env), in order
    i = r.calls.index(f"{pip} scikit-build-core>=0.10 nanobind>=2.4")
    assert r.calls[i + 1] == f"{pip} --no-build-isolation .[test,competitors]"
    assert (venv / ".remeshbench-install-stamp").exists()


def test_without_tomllib_the_build_is_pips_isolated_one(box):
    venv = box.make_venv(box.checkout / ".venv")
    (venv / "NO-TOMLLIB").touch()
    r = box.run()
    assert r.returncode == 0, r.stderr
    assert "python -m pip install --disable-pip-version-check -q .[test,competitors]" in r.calls
    assert not [c for c in r.calls if "no-build-isolation" in c or "nanobind" in c]


def test_an_active_venv_is_used_instead_of_dot_venv(box):
    active = box.make_venv(box.tmp / "active-env")
    r = box.run("--dry-run", VIRTUAL_ENV=active)
    assert f"using the active virtual environment {active}" in r.stdout
    assert f"into {active}" in r.stdout
    assert box.run("--print-venv", VIRTUAL_ENV=active).stdout.strip() == str(active)
    # an inactive one: .venv in the checkout, or REMESHBENCH_VENV
    assert box.run("--print-venv").stdout.strip() == str(box.checkout / ".venv")
    assert box.run("--print-venv", REMESHBENCH_VENV=box.tmp / "v").stdout.strip() == str(
        box.tmp / "v")


def test_a_stale_VIRTUAL_ENV_without_python_is_ignored(box):
    r = box.run("--print-venv", VIRTUAL_ENV=box.tmp / "gone")
    assert r.stdout.strip() == str(box.checkout / ".venv")


# --- the install stamp ---------------------------------------------------------------------------


def _installs(r):
    return [c for c in r.calls if c.endswith(".[test,competitors]") or "-q .[" in c]


def test_second_run_with_nothing_changed_does_not_reinstall(box):
    box.installed.write_text("\n".join(_listed_packages()) + "\n")
    box.make_venv(box.checkout / ".venv")
    first = box.run()
    assert first.returncode == 0, first.stderr
    assert len(_installs(first)) == 1 and "not installed by this script yet" in first.stdout
    second = box.run()
    assert second.returncode == 0
    assert _installs(second) == [] and "up to date" in second.stdout


def test_changed_sources_or_extras_reinstall(box):
    box.make_venv(box.checkout / ".venv")
    box.run()
    (box.checkout / "cpp" / "a.cpp").write_text("int a = 1;\n")
    r = box.run()
    assert len(_installs(r)) == 1 and "the sources changed" in r.stdout
    assert "up to date" in box.run().stdout
    r = box.run(REMESHBENCH_EXTRAS="test")
    assert "python -m pip install --disable-pip-version-check -q --no-build-isolation .[test]" \
        in r.calls


def test_a_core_that_does_not_import_is_reinstalled(box):
    venv = box.make_venv(box.checkout / ".venv")
    box.run()
    (venv / "CORE-BROKEN").touch()
    r = box.run()
    assert len(_installs(r)) == 1 and "does not import" in r.stdout


def test_dry_run_writes_no_stamp(box):
    venv = box.make_venv(box.checkout / ".venv")
    r = box.run("--dry-run")
    assert "installing remeshbench[test,competitors]" in r.stdout
    assert _installs(r) == [] and not (venv / ".remeshbench-install-stamp").exists()


def test_unknown_argument_is_refused(box):
    r = box.run("--dryrun")
    assert r.returncode == 2 and "unknown argument '--dryrun'" in r.stderr


# --- .ci/run -------------------------------------------------------------------------------------


def _ci(box, pytest_exit: int, **env):
    """.ci/run in the sandbox; the venv's pytest is a fake that logs where it ran and exits with
    ``pytest_exit``."""
    (box.checkout / ".ci").mkdir(exist_ok=True)
    shutil.copy(REPO / ".ci" / "run", box.checkout / ".ci" / "run")
    box.installed.write_text("\n".join(_listed_packages()) + "\n")
    venv = Path(env.get("VIRTUAL_ENV", box.checkout / ".venv"))
    box.make_venv(venv)
    _executable(venv / "bin" / "pytest", f"""#!/bin/sh
echo "pytest $* in $PWD" >> {box.log}
exit {pytest_exit}
""")
    full = {k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"}
    full.update(DPKG_QUERY=str(box.dpkg), APT_GET=str(box.apt), PYTHON=str(box.python),
                PATH="/usr/bin:/bin")  # no other pytest to fall back on
    full.update({k: str(v) for k, v in env.items()})
    box.log.write_text("")
    r = subprocess.run(["bash", str(box.checkout / ".ci" / "run")], capture_output=True,
                       text=True, env=full, timeout=60)
    r.calls = box.log.read_text().splitlines()
    return r


def test_ci_runs_the_venvs_pytest_from_the_checkout(box):
    r = _ci(box, 0)
    assert r.returncode == 0, r.stderr
    assert f"pytest -q in {box.checkout}" in r.calls


def test_ci_uses_the_active_venv(box):
    active = box.tmp / "active-env"
    r = _ci(box, 0, VIRTUAL_ENV=active)
    assert r.returncode == 0, r.stderr
    assert f"pytest -q in {box.checkout}" in r.calls and "using the active" in r.stdout
    assert not (box.checkout / ".venv").exists()


@pytest.mark.parametrize("pytest_exit, ci_exit", [(1, 1), (5, 1)])
def test_ci_fails_when_tests_fail_or_none_were_collected(box, pytest_exit, ci_exit):
    r = _ci(box, pytest_exit)
    assert r.returncode == ci_exit
    if pytest_exit == 5:
        assert "collected no tests" in r.stderr
