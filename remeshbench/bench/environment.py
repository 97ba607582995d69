"""What a result file records about where it was computed: package versions, git commit,
machine, Python, time. Everything needed to say whether two results are comparable."""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

__all__ = ["capture_environment", "PACKAGES"]

# Distributions whose versions change numbers in a report (methods, metrics, numerics).
PACKAGES = ("remeshbench", "numpy", "scipy", "trimesh", "open3d", "open3d-cpu", "pymeshlab",
            "fast-simplification", "pymeshfix", "meshio", "scikit-image", "matplotlib")


def _git_commit() -> dict:
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                                text=True, timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": commit or None, "dirty": bool(dirty) if commit else None}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def _memory_gb() -> float | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                return round(int(line.split()[1]) / 1024**2, 1)
    except OSError:
        pass
    return None


def capture_environment() -> dict:
    """A JSON-serialisable description of this machine and software."""
    from .. import __version__

    packages = {"remeshbench": __version__}  # also when running from a work tree, uninstalled
    for name in PACKAGES[1:]:
        try:
            packages[name] = version(name)
        except PackageNotFoundError:
            continue
    return {
        "timestamp": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "memory_gb": _memory_gb(),
        "packages": packages,
        "git": _git_commit(),
    }
