#!/usr/bin/env bash
# Installs remeshbench and everything it needs on a fresh Debian machine (run as root).
# Idempotent: Debian packages are installed only when missing; pip builds the C++ core from source.
set -euo pipefail
cd "$(dirname "$0")/.."
py=${PYTHON:-python3}

# Debian packages: open3d needs libusb-1.0-0 at import time; libgomp1 for its OpenMP kernels.
missing=()
for pkg in libusb-1.0-0 libgomp1; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The package with its test and competitor extras (competitor versions are pinned there).
"$py" -m pip install --disable-pip-version-check -q ".[test,competitors]"
