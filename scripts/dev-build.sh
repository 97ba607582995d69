#!/usr/bin/env bash
# Builds the C++ core in place (build/dev) and links the module into remeshbench/, so tests can run
# from a work tree without `pip install` (used by developers; users run scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
py=${PYTHON:-python3}
cmake -S . -B build/dev -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE="$(command -v "$py")" >/dev/null
cmake --build build/dev
ln -sf "$(ls "$PWD"/build/dev/_core*.so | head -n1)" remeshbench/
