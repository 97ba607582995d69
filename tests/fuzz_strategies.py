"""Hypothesis strategies for fuzzing the C++ core through its Python API.

Shared by ``tests/test_fuzz_core.py`` (a small budget, run by CI) and ``scripts/fuzz-campaign``
(a long campaign that writes failing cases into ``tests/corpus/``).

- :func:`meshes`: small meshes that are valid or broken in one of the ways real files are
  (jitter, holes, duplicated or collapsed vertices, flipped faces, NaN, bad indices, bad shapes).
- :func:`remesh_params`: random parameter values of :func:`remeshbench.methods.csf.remesh`,
  in range and out of range.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from remeshbench.datasets import procedural

BASES = ("sphere", "torus", "open_patch", "cad_box", "tetra")


def _tetra():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], np.int64)
    return v, f


def base_mesh(name: str, n: int, seed: int):
    if name == "tetra":
        return _tetra()
    return procedural.make(name, n, seed=seed)


DEFECTS = ("none", "jitter", "holes", "duplicate_vertices", "collapse_vertices", "flip_face",
           "nan", "out_of_range", "negative_index", "scale_tiny", "scale_huge", "drop_to_one_face")
BROKEN = {"nan", "out_of_range", "negative_index"}


@st.composite
def meshes(draw, defects=DEFECTS):
    """``(vertices, faces, defect)``: a small mesh with at most one kind of defect applied."""
    name = draw(st.sampled_from(BASES))
    n = draw(st.integers(60, 400))
    seed = draw(st.integers(0, 2**16))
    v, f = base_mesh(name, n, seed)
    v, f = np.array(v, float), np.array(f, np.int64)
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    defect = draw(st.sampled_from(defects))
    edge = float(np.linalg.norm(v[f[:, 0]] - v[f[:, 1]], axis=1).mean())
    if defect == "jitter":
        v = v + rng.normal(scale=draw(st.floats(0.01, 0.8)) * edge, size=v.shape)
    elif defect == "holes":
        keep = rng.random(len(f)) > draw(st.floats(0.01, 0.5))
        f = f[keep] if keep.any() else f[:1]
    elif defect == "duplicate_vertices":
        k = min(len(v), draw(st.integers(1, 20)))
        idx = rng.choice(len(v), k, replace=False)
        v = np.r_[v, v[idx]]
        remap = dict(zip(idx.tolist(), range(len(v) - k, len(v))))
        faces_using = rng.random(len(f)) < 0.5
        for i in np.flatnonzero(faces_using):
            f[i] = [remap.get(int(x), int(x)) for x in f[i]]
    elif defect == "collapse_vertices":
        k = min(len(f), draw(st.integers(1, 10)))
        for i in rng.choice(len(f), k, replace=False):
            v[f[i, 1]] = v[f[i, 0]]
    elif defect == "flip_face":
        i = int(rng.integers(len(f)))
        f[i] = f[i][::-1]
    elif defect == "nan":
        v[int(rng.integers(len(v))), int(rng.integers(3))] = draw(
            st.sampled_from([np.nan, np.inf, -np.inf]))
    elif defect == "out_of_range":
        f[int(rng.integers(len(f))), int(rng.integers(3))] = len(v) + draw(st.integers(0, 10**6))
    elif defect == "negative_index":
        f[int(rng.integers(len(f))), int(rng.integers(3))] = -draw(st.integers(1, 10**6))
    elif defect == "scale_tiny":
        v = v * 1e-9
    elif defect == "scale_huge":
        v = v * 1e9
    elif defect == "drop_to_one_face":
        f = f[:1]
    return v, f, defect


@st.composite
def remesh_params(draw):
    """Keyword arguments of ``csf.remesh``: mostly sensible, sometimes out of range."""
    params = {
        "variant": draw(st.sampled_from(["paper", "authors-code"])),
        "sizing": draw(st.sampled_from([None, "uniform", "dunyach"])),
        "iterations": draw(st.integers(0, 6)),
        "threads": draw(st.sampled_from([1, 2])),
    }
    if draw(st.booleans()):
        params["target_vertices"] = draw(st.integers(4, 800))
    else:
        params["scale"] = draw(st.floats(0.2, 5.0))
    if draw(st.integers(0, 9)) == 0:  # an out-of-range value now and then
        key, value = draw(st.sampled_from([
            ("iterations", -1), ("scale", 0.0), ("scale", float("nan")), ("target_vertices", 0),
            ("mu", 1.5), ("k", 4), ("tol", -1.0), ("factors", (1.0, -1.0, 1.0, 1.0, 1.0)),
            ("variant", "nope"), ("sizing", "nope"), ("threads", -3)]))
        params[key] = value
    return params
