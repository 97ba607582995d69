"""What a result file records about where it was computed: package versions, git commit,
machine, Python, time. Everything needed to say whether two results are comparable."""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from .. import __version__

__all__ = ["capture_environment", "PACKAGES"]

# Distributions whose versions change numbers in a report (methods, metrics, numerics).
PACKAGES = ("remeshbench", "numpy", "scipy", "trimesh", "open3d", "open3d-cpu", "pymeshlab",
            "fast-simplification", "pymeshfix", "meshio", "scikit-image", "matplotlib")


def _git_commit() -> dict:
    """The commit of the code that runs: the package's own checkout when run from a work tree;
    for an installed package (site-packages is no repository), the checkout in the working
    directory, which is where the README's commands run from (``source`` says which)."""
    for source, where in (("package", Path(__file__).resolve().parent), ("cwd", Path.cwd())):
        try:
            commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                                    text=True, timeout=5).stdout.strip()
            if not commit:
                continue
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                   cwd=where, capture_output=True, text=True,
                                   timeout=5).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            continue
        return {"commit": commit, "dirty": bool(dirty), "source": source}
    return {"commit": None, "dirty": None, "source": None}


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
