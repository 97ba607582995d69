#!/usr/bin/env bash
# Post-install steps of remeshbench, run by scripts/setup.sh (with the venv's bin on PATH).
#
# Installs the Debian mesh data (libcgal-demo, glmark2-data) into the user cache with
# `remeshbench datasets install all` (apt-get download + dpkg-deb -x; no root, nothing outside
# ~/.cache/remeshbench or $REMESHBENCH_CACHE changes) and prepares the `real` suite, so the
# README's main job runs on real meshes. Idempotent: installed sources are skipped and prepared
# meshes come from the cache, so a second run takes a second or two. Never fails the setup: when
# apt-get download is impossible (offline, no apt) it warns and the suites that need the data list
# their members as not installed.
set -uo pipefail
cd "$(dirname "$0")/.."
say() { echo "post-setup: $*"; }
if ! command -v remeshbench >/dev/null 2>&1; then
  say "WARNING: no remeshbench on PATH; skipped the data install (run: remeshbench datasets install all)"
  exit 0
fi
if remeshbench datasets install all; then
  say "Debian mesh data installed, real suite prepared"
else
  say "WARNING: some Debian mesh data could not be installed (see above); the builtin suite still"
  say "         works; retry later with: remeshbench datasets install all"
fi
exit 0
