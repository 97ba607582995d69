#!/usr/bin/env bash
# Installs remeshbench and everything it needs, on a bare Debian 12 machine as root or anywhere
# with the packages already there.
#
#   bash scripts/setup.sh              # set up (idempotent; a second run with nothing changed is quick)
#   bash scripts/setup.sh --dry-run    # print what it would do, change nothing
#   bash scripts/setup.sh --print-venv # print the virtual environment it uses, and nothing else
#
# 1. Debian packages listed in scripts/debian-packages.txt, only those missing (apt-get as root).
# 2. A virtual environment: the active one ($VIRTUAL_ENV) if any, else .venv in the checkout
#    (Debian's python3 is externally managed, PEP 668: no pip install into it).
# 3. pip install ".[test,competitors]" into it, which builds the C++ core (scikit-build-core +
#    nanobind from PyPI), skipped when the sources are unchanged since the last install
#    (stamp: <venv>/.remeshbench-install-stamp) and the installed core imports. The build runs in
#    the venv (its build requirements installed there), so CMake's build dir (build/) stays valid
#    and a Python-only change does not recompile the core.
# 4. Post-install steps of the package itself (scripts/post-setup.sh, when present).
#
# Environment: PYTHON (interpreter to make the venv with, default python3), REMESHBENCH_VENV (venv
# path instead of .venv), REMESHBENCH_EXTRAS (default test,competitors), DPKG_QUERY / APT_GET
# (commands, replaceable in tests: tests/test_setup_script.py). docs/setup.md has the details.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
dry=0
print_venv=0
for arg in "$@"; do
  case "$arg" in
    --dry-run) dry=1 ;;
    --print-venv) print_venv=1 ;;
    -h|--help) sed -n '2,20s/^# \{0,1\}//p' "$0"; exit 0 ;;
    *) echo "setup: unknown argument '$arg' (known: --dry-run, --print-venv, --help)" >&2; exit 2 ;;
  esac
done
py=${PYTHON:-python3}
extras=${REMESHBENCH_EXTRAS:-test,competitors}
dpkg_query=${DPKG_QUERY:-dpkg-query}
apt_get=${APT_GET:-apt-get}
say() { echo "setup: $*"; }

# The virtual environment: an active one wins (the user chose it), else the checkout's .venv.
if [ -n "${VIRTUAL_ENV:-}" ] && [ -x "$VIRTUAL_ENV/bin/python" ]; then
  venv=$VIRTUAL_ENV
  venv_active=1
else
  venv=${REMESHBENCH_VENV:-$root/.venv}
  venv_active=0
fi
if [ $print_venv -eq 1 ]; then echo "$venv"; exit 0; fi
[ $dry -eq 1 ] && say "dry run: nothing is installed or changed"

# --- 1. Debian packages -------------------------------------------------------------------------
wanted=()
while read -r pkg _; do
  case "$pkg" in ""|\#*) continue ;; esac
  wanted+=("$pkg")
done < scripts/debian-packages.txt
missing=()
if command -v "$dpkg_query" >/dev/null 2>&1; then
  for pkg in "${wanted[@]}"; do
    "$dpkg_query" -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done
else
  say "no $dpkg_query (not Debian?): skipping Debian packages; install the equivalents of: ${wanted[*]}"
fi
if [ ${#missing[@]} -gt 0 ]; then
  say "Debian packages to install: ${missing[*]}"
  if [ $dry -eq 0 ]; then
    if [ "$(id -u)" -ne 0 ]; then
      say "not root: run 'sudo apt-get install ${missing[*]}' first, then this script again" >&2
      exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    "$apt_get" update -qq
    "$apt_get" install -y -qq --no-install-recommends "${missing[@]}"
  fi
else
  say "Debian packages: all present"
fi

# --- 2. The virtual environment -----------------------------------------------------------------
is_venv() {  # a working interpreter that runs in a virtual environment
  [ -x "$1/bin/python" ] \
    && "$1/bin/python" -c "import sys; sys.exit(sys.prefix == sys.base_prefix)" 2>/dev/null
}
if [ $venv_active -eq 1 ]; then
  say "using the active virtual environment $venv"
elif is_venv "$venv"; then
  say "reusing the virtual environment $venv"
else
  say "creating the virtual environment $venv with $py"
  if [ $dry -eq 0 ]; then
    rm -rf "$venv"
    "$py" -m venv "$venv"
    "$venv/bin/python" -m pip install --disable-pip-version-check -q --upgrade pip
  fi
fi

# --- 3. The package -----------------------------------------------------------------------------
# What an install depends on: the sources that go into the wheel and the asked extras.
stamp_file=$venv/.remeshbench-install-stamp
stamp=$( { echo "extras=$extras"; find pyproject.toml CMakeLists.txt cpp remeshbench -type f \
           ! -name '*.pyc' ! -name '*.so' ! -path '*/__pycache__/*' -print0 | sort -z \
           | xargs -0 sha256sum; } | sha256sum | cut -d' ' -f1)
# The import check runs outside the checkout and ignores PYTHON* variables: from the checkout,
# `import remeshbench` would find the source tree (and a developer's linked _core*.so) instead of
# what is installed in the venv.
core_imports() { (cd / && "$venv/bin/python" -E -c "import remeshbench._core") 2>/dev/null; }
if [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$stamp" ] && core_imports; then
  say "remeshbench is installed and up to date in $venv (nothing to build)"
else
  if [ ! -f "$stamp_file" ]; then why="not installed by this script yet"
  elif [ "$(cat "$stamp_file")" != "$stamp" ]; then why="the sources changed since the last install"
  else why="the installed core does not import"; fi
  say "installing remeshbench[$extras] into $venv ($why; builds the C++ core)"
  if [ $dry -eq 0 ]; then
    # The build requirements go into the venv and the wheel is built without pip's isolated
    # build environment: that one lives in a new temporary folder each time, so CMake would see
    # nanobind move and recompile the whole core after a Python-only change. Built in the venv,
    # CMake's build dir (build/<wheel tag>) stays valid and only what changed is rebuilt.
    # (No tomllib before Python 3.11: then pip's isolated build, which always works.)
    read_requires='import tomllib
with open("pyproject.toml", "rb") as fh:
    print("\n".join(tomllib.load(fh)["build-system"]["requires"]))'
    build_reqs=$("$venv/bin/python" -c "$read_requires" 2>/dev/null || true)
    if [ -n "$build_reqs" ]; then
      mapfile -t reqs <<< "$build_reqs"
      "$venv/bin/python" -m pip install --disable-pip-version-check -q "${reqs[@]}"
      "$venv/bin/python" -m pip install --disable-pip-version-check -q --no-build-isolation ".[$extras]"
    else
      "$venv/bin/python" -m pip install --disable-pip-version-check -q ".[$extras]"
    fi
    echo "$stamp" > "$stamp_file"
  fi
fi

# --- 4. Post-install steps ----------------------------------------------------------------------
if [ -f scripts/post-setup.sh ]; then
  say "post-install steps (scripts/post-setup.sh)"
  if [ $dry -eq 0 ]; then PATH="$venv/bin:$PATH" bash scripts/post-setup.sh; fi
fi
say "done: $venv/bin/remeshbench, $venv/bin/pytest"
