"""Procedural meshes are bit-identical whatever the CPU: the benchmark's input checksums
(``mesh_sha256``) must mean the same mesh on every machine, or runs cannot be compared and the
quality gate breaks on a new CI machine.

Two checks:

- every generator, run in child processes under the dispatch settings this machine can switch
  (OpenBLAS kernels, numpy's SIMD targets, glibc's libm variants), gives the same checksums;
- a few small meshes match checksums committed here (:data:`GOLDEN`), so a machine, or a numpy /
  scipy / scikit-image version, that computes other bits fails loudly, saying what differs.

Changed a generator on purpose? ``python tests/test_procedural_determinism.py`` prints the new
:data:`GOLDEN`; paste it, and regenerate the quality gate's baseline (``scripts/update-baseline``).
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import sys

import numpy as np
import pytest

from remeshbench.datasets import procedural
from remeshbench.datasets.entries import array_sha256

#: generator -> (n_vertices, seed) of the golden meshes (small: the whole table takes ~1 s)
GOLDEN_CASES = {
    "sphere": (500, 1), "torus": (500, 1), "torus_knot": (600, 1), "genus3": (600, 1),
    "open_patch": (500, 1), "cad_cylinder": (300, 1), "cad_box": (300, 1), "cad_gear": (300, 1),
}  # fmt: skip

#: generator -> (vertices, faces, then the first 16 hex digits of: array_sha256, the faces' SHA-256,
#: the SHA-256 of the vertices rounded to 1e-9)
GOLDEN = {
    "sphere": (500, 996, "6ed1c9a789051fe6", "2e43532b3463cabb", "e065b188dc05d273"),
    "torus": (494, 988, "57a97180965e7bb0", "2ae737252a19f040", "e0341e1cc565851d"),
    "torus_knot": (600, 1200, "30cc3c7d53137f59", "c5c4db8a756085dd", "dfdeb4a915ec52e7"),
    "genus3": (601, 1210, "a2e099b023f37f5f", "11c2b7d22755a15e", "9e1150c40b6d5780"),
    "open_patch": (506, 924, "06a39a183f6b852e", "4c2f08fa10e896ef", "a8e1178431e8b020"),
    "cad_cylinder": (300, 596, "e23aea3487b22005", "7c8b1c4e68c9fe7b", "153a3ce302079075"),
    "cad_box": (302, 600, "30bc4f109996d454", "c7ea7b8235172545", "4979dda78e0e353c"),
    "cad_gear": (290, 576, "216d130a801ba5f4", "d145f75333e077ca", "c20013e2a05a6728"),
}
#: what GOLDEN was computed with (a mismatch names these beside this machine's)
GOLDEN_MADE_WITH = {"numpy": "2.4.6", "scipy": "1.17.1", "scikit-image": "0.26.0",
                    "machine": "x86_64", "cpu": "AMD EPYC (AVX2, FMA3, no AVX-512)"}

#: sizes of the dispatch check (as in the quick suite: several thousand coordinates each)
DISPATCH_CASES = {name: (3000, 0) for name in procedural.GENERATORS}


def fingerprint(name: str, n: int, seed: int) -> tuple:
    """(vertices, faces, array_sha256, faces' SHA-256, SHA-256 of the vertices rounded to 1e-9),
    each digest cut to 16 hex digits (64 bits tell any change)."""
    v, f = procedural.make(name, n, seed=seed)
    rounded = np.round(np.ascontiguousarray(v, dtype="<f8"), 9) + 0.0  # + 0.0: no -0.0
    return (len(v), len(f), array_sha256(v, f)[:16],
            hashlib.sha256(np.ascontiguousarray(f, dtype="<i8").tobytes()).hexdigest()[:16],
            hashlib.sha256(rounded.tobytes()).hexdigest()[:16])


def versions() -> dict:
    import scipy
    import skimage

    return {"numpy": np.__version__, "scipy": scipy.__version__,
            "scikit-image": skimage.__version__, "machine": platform.machine(), "cpu": _cpu_name()}


def _what_differs(expected: tuple, got: tuple) -> str:
    if expected[:2] != got[:2]:
        return (f"sizes differ ({expected[0]} vertices / {expected[1]} faces expected, "
                f"{got[0]} / {got[1]} here): the generator or the random stream changed")
    if expected[3] != got[3]:
        return "faces differ (same sizes): connectivity or its order changed"
    if expected[4] == got[4]:
        return ("vertex coordinates differ in their last bits only (faces identical, equal "
                "rounded to 1e-9): CPU- or build-dependent arithmetic on the path to the "
                "coordinates (BLAS, libm or numpy's SIMD sin/cos/exp?)")
    return "vertex coordinates differ by more than 1e-9 (faces identical): the generator changed"


def test_golden_checksums():
    got = {name: fingerprint(name, *case) for name, case in GOLDEN_CASES.items()}
    bad = {name: _what_differs(GOLDEN[name], got[name]) for name in GOLDEN_CASES
           if tuple(GOLDEN.get(name, ())) != got[name]}
    if bad:
        here = versions()
        lines = [f"  procedural/{name}-n{GOLDEN_CASES[name][0]}-s{GOLDEN_CASES[name][1]}: {why}"
                 for name, why in sorted(bad.items())]
        pytest.fail(
            f"{len(bad)} of {len(GOLDEN_CASES)} procedural meshes differ from the committed "
            "checksums, so this machine's inputs are not those of the stored results:\n"
            + "\n".join(lines)
            + f"\n  golden made with {GOLDEN_MADE_WITH}\n  here:            {here}\n"
            "A generator changed on purpose: python tests/test_procedural_determinism.py prints "
            "the new table (paste it here), then scripts/update-baseline.")


def test_fingerprint_sees_a_last_bit_change():
    # the diagnosis above relies on these: one ulp changes the checksum but not the rounded digest
    v, f = procedural.make("torus", 500, seed=1)
    w = v.copy()
    w[7, 1] = np.nextafter(w[7, 1], np.inf)
    assert array_sha256(v, f) != array_sha256(w, f)
    assert np.array_equal(np.round(v, 9), np.round(w, 9))


#: numpy / math functions whose results depend on the CPU (SIMD dispatch, libm variants, BLAS)
CPU_DEPENDENT = {
    np: ("sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh",
         "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "power", "float_power", "hypot",
         "cbrt", "dot", "vdot", "inner", "matmul", "einsum", "tensordot", "interp"),
    np.linalg: ("norm", "qr", "svd", "eig", "eigh", "inv", "solve", "det", "lstsq"),
}
#: Generator methods that use libm (normal: exp / log1p in its rare slow path) or C arithmetic
#: an aarch64 build may fuse (uniform); the generators draw with ``random`` and integers only
CPU_DEPENDENT_DRAWS = ("normal", "standard_normal", "exponential", "gamma", "uniform",
                       "multivariate_normal", "lognormal")


class _CheckedGenerator:
    """A numpy Generator that refuses CPU_DEPENDENT_DRAWS (Generator's type cannot be patched)."""

    def __init__(self, rng, who):
        self._rng, self._who = rng, who

    def __getattr__(self, attr):
        if attr in CPU_DEPENDENT_DRAWS:
            raise AssertionError(f"{self._who} draws with Generator.{attr}")
        return getattr(self._rng, attr)


@pytest.mark.parametrize("name", sorted(procedural.GENERATORS))
def test_generators_call_no_cpu_dependent_function(name, monkeypatch):
    """Our generator code calls none of CPU_DEPENDENT (the dispatch check above only sees what
    differs on this CPU; this one holds on any). ``@`` and third-party internals are not seen."""
    import math

    def forbid(owner, attr):
        def refuse(*args, **kwargs):
            raise AssertionError(f"{name} calls {getattr(owner, '__name__', owner)}.{attr}")
        monkeypatch.setattr(owner, attr, refuse)

    for owner, attrs in CPU_DEPENDENT.items():
        for attr in attrs:
            forbid(owner, attr)
    for attr in ("sin", "cos", "tan", "atan", "atan2", "exp", "expm1", "log", "log1p", "hypot", "pow"):
        forbid(math, attr)
    real_rng = np.random.default_rng
    monkeypatch.setattr(np.random, "default_rng", lambda *a: _CheckedGenerator(real_rng(*a), name))
    n, seed = GOLDEN_CASES[name]
    procedural.make(name, n, seed=seed)


# -- the same checksums under every dispatch setting -----------------------------------------------

def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith(("model name", "Model")):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _numpy_cpu():
    """(features this process may use, numpy's dispatch targets) from numpy's own tables."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:  # numpy 1.x
        from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    return {k for k, on in __cpu_features__.items() if on}, list(__cpu_dispatch__)


def _openblas_core():
    """The kernel OpenBLAS chose in this process (its ``*get_corename*``), or None if unknown."""
    import ctypes

    try:
        with open("/proc/self/maps") as fh:
            libs = {line.split()[-1] for line in fh if "openblas" in line.lower() and ".so" in line}
    except OSError:
        return None
    for path in sorted(libs):
        lib = ctypes.CDLL(path)
        for symbol in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename",
                       "openblas_get_corename64_", "openblas_get_corename"):
            fn = getattr(lib, symbol, None)
            if fn is not None:
                fn.restype = ctypes.c_char_p
                return fn().decode()
    return None


def _canary() -> dict:
    """What the old generators used, on fixed arguments: whether a setting changes them here."""
    import math

    x = np.linspace(-20.0, 20.0, 4001) + 1e-3
    digest = lambda a: hashlib.sha256(np.asarray(a, dtype="<f8").tobytes()).hexdigest()[:12]  # noqa: E731
    m = np.sin(np.arange(64.0).reshape(8, 8))
    return {"np.sin": digest(np.sin(x)), "np.exp": digest(np.exp(x)),
            "math.sin": digest([math.sin(t) for t in x]), "blas": digest(m @ m.T @ m)}


def child_report() -> dict:
    """What one child process reports: checksums, and what it ran on."""
    np.linalg.norm(np.ones(3) @ np.ones(3))  # load BLAS, so its kernel can be read back
    features, _ = _numpy_cpu()
    sums = {name: array_sha256(*procedural.make(name, n, seed=seed))
            for name, (n, seed) in DISPATCH_CASES.items()}
    return {"sums": sums, "features": sorted(features), "openblas": _openblas_core(),
            "canary": _canary()}


def dispatch_settings() -> dict:
    """name -> environment additions, for every switch this CPU and these libraries offer."""
    features, targets = _numpy_cpu()
    settings = {"default": {}, "openblas=Nehalem": {"OPENBLAS_CORETYPE": "Nehalem"}}
    if "AVX2" in features:
        settings["openblas=Haswell"] = {"OPENBLAS_CORETYPE": "Haswell"}
    if "AVX512F" in features:
        settings["openblas=SkylakeX"] = {"OPENBLAS_CORETYPE": "SkylakeX"}
    active = [t for t in targets if t in features]
    for t in active:
        settings[f"numpy without {t}"] = {"NPY_DISABLE_CPU_FEATURES": t}
    if len(active) > 1:
        settings["numpy baseline only"] = {"NPY_DISABLE_CPU_FEATURES": " ".join(active)}
    if platform.system() == "Linux" and platform.machine() in ("x86_64", "AMD64"):
        # glibc picks FMA / AVX2 variants of exp, log, sin, cos, atan2, pow at load time
        libm = "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F"
        settings["libm without FMA"] = {"GLIBC_TUNABLES": libm}
        settings["everything off"] = {"GLIBC_TUNABLES": libm, "OPENBLAS_CORETYPE": "Nehalem",
                                      **({"NPY_DISABLE_CPU_FEATURES": " ".join(active)} if active else {})}
    return settings


def _run_child(extra: dict):
    from remeshbench.bench.isolation import child_environment

    env = child_environment()
    for key in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES",
                "GLIBC_TUNABLES"):
        env.pop(key, None)
    env.update(extra)
    proc = subprocess.run([sys.executable, __file__, "--child"], env=env, capture_output=True,
                          text=True, timeout=600)
    if proc.returncode != 0:
        return None, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1]), ""


@pytest.mark.slow
def test_same_checksums_under_every_dispatch_setting():
    reports, refused = {}, {}
    for name, extra in dispatch_settings().items():
        report, err = _run_child(extra)
        if report is None:
            if "NPY_DISABLE_CPU_FEATURES" in err and name != "default":
                refused[name] = err.strip().splitlines()[-1]  # numpy will not drop that target
                continue
            pytest.fail(f"child under {name} ({extra}) failed:\n{err}")
        reports[name] = report
        # the setting took effect (where it can be read back), or the comparison proves nothing
        for target in extra.get("NPY_DISABLE_CPU_FEATURES", "").split():
            assert target not in report["features"], (name, report["features"])
        if "OPENBLAS_CORETYPE" in extra and report["openblas"] is not None:
            assert extra["OPENBLAS_CORETYPE"].lower() in report["openblas"].lower(), (
                name, report["openblas"])
    assert len(reports) >= 3, (reports.keys(), refused)
    base = reports["default"]["sums"]
    differ = {name: sorted(g for g in base if r["sums"][g] != base[g])
              for name, r in reports.items() if r["sums"] != base}
    canaries = "\n".join(f"  {name}: {r['canary']}" for name, r in reports.items())
    assert not differ, (
        "procedural meshes depend on the CPU dispatch: "
        + "; ".join(f"under {name}: {', '.join(gens)}" for name, gens in differ.items())
        + f"\n(settings numpy refused: {refused or 'none'})\nwhat the settings change here "
        f"(np.sin, np.exp, math.sin, BLAS on fixed arguments):\n{canaries}")


if __name__ == "__main__":
    if sys.argv[1:] == ["--child"]:
        print(json.dumps(child_report()))
    elif not sys.argv[1:]:
        print("GOLDEN = {")
        for name, case in GOLDEN_CASES.items():
            print(f"    {name!r}: {fingerprint(name, *case)!r},".replace("'", '"'))
        print("}")
        print(f"GOLDEN_MADE_WITH = {versions()!r}".replace("'", '"'))
    else:
        sys.exit(f"usage: python {os.path.basename(__file__)} [--child]   (no argument: print GOLDEN)")
