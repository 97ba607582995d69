"""Adaptivity, the product's main promise: short edges where the surface bends, long where flat.

The oracle is independent of the code under test (tests/_adaptivity_oracle.py: plain numpy/scipy
normal spread on a dense area-uniform sampling of the INPUT surface; neither remeshbench.metrics
nor the compiled core). Every method runs through its registered adapter (remeshbench.methods.load)
at ~3000 output vertices, one thread.

Bounds were chosen from measurement (16 Dec 2026, this commit): the measured value is written
beside each bound. Outputs are deterministic (same input and parameters -> identical mesh, any
thread count), so the margins only have to absorb code changes that keep the behaviour, not noise.

Two findings the measurements showed and the tests encode rather than hide:
- On the torus knot the max principal curvature is the same everywhere (1 / tube radius), so the
  max-based sizings (csf paper variant, Dunyach) have nothing to adapt to: their rank correlation
  there is ~0 (measured +0.021 and +0.002). The paper variant's rank classes then follow the
  mesh's jitter. The knot is therefore used for the "near zero" checks, not the "negative" ones.
- The authors-code variant is not adaptive on the genus-3 plate (rho +0.000) nor on the CAD box
  (-0.105): it is held to the bar only where it adapts (bumpy sphere, open patch, gear).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from _adaptivity_oracle import (CurvatureOracle, area_curvature_correlation, bumpy_sphere,
                                decile_edge_ratio)
from remeshbench.datasets import procedural
from remeshbench.methods import load
from remeshbench.methods.size_search import search_window

TARGET = 3000


@functools.lru_cache(maxsize=None)
def _mesh(name):
    if name == "bumpy_sphere":
        return bumpy_sphere(6000)
    sizes = {"torus_knot": 8000, "open_patch": 5000, "genus3": 8000, "cad_gear": 3000,
             "cad_box": 2000}
    return procedural.make(name, sizes[name])


@functools.lru_cache(maxsize=None)
def _oracle(name):
    return CurvatureOracle(*_mesh(name))


@functools.lru_cache(maxsize=None)
def _run(method, name):
    with search_window((0.95, 1.05)):  # comparable sizes across methods: a narrower window
        out = load(method, threads=1).remesh(*_mesh(name), target_vertices=TARGET)
    assert abs(len(out.vertices) - TARGET) <= 0.05 * TARGET
    return out.vertices, out.faces


# (method, mesh, max rank correlation area~curvature, min edge-length ratio low/high decile)
# measured values in the comments: rho, ratio.
ADAPTIVE = [
    ("csf", "bumpy_sphere", -0.50, 1.40),               # -0.694, 1.65
    ("csf", "open_patch", -0.60, 1.50),                 # -0.798, 1.76
    ("csf", "genus3", -0.45, 1.35),                     # -0.640, 1.61
    ("csf", "cad_gear", -0.20, 1.05),                   # -0.310, 1.11
    ("csf", "cad_box", -0.30, 1.10),                    # -0.459, 1.22
    ("csf-authors-code", "bumpy_sphere", -0.25, 1.12),  # -0.392, 1.24
    ("csf-authors-code", "open_patch", -0.65, 1.90),    # -0.861, 2.41
    ("csf-authors-code", "cad_gear", -0.20, 1.05),      # -0.313, 1.11
    ("adaptive-dunyach", "bumpy_sphere", -0.50, 1.45),  # -0.671, 1.73
    ("adaptive-dunyach", "open_patch", -0.70, 2.10),    # -0.882, 2.68
    ("adaptive-dunyach", "genus3", -0.60, 1.40),        # -0.757, 1.65
    ("adaptive-dunyach", "cad_gear", -0.10, 1.60),      # -0.210, 2.10
    ("csf-nosmooth", "bumpy_sphere", -0.50, 1.35),      # -0.678, 1.61
    ("csf-nosmooth", "open_patch", -0.60, 1.45),        # -0.813, 1.74
    ("csf-nosmooth", "genus3", -0.55, 1.45),            # -0.713, 1.76
    ("csf-nosmooth", "cad_gear", -0.20, 1.05),          # -0.307, 1.12
    ("csf-nosmooth", "cad_box", -0.30, 1.08),           # -0.428, 1.19
]


@pytest.mark.parametrize("method, mesh, rho_max, ratio_min", ADAPTIVE,
                         ids=[f"{m}-{s}" for m, s, *_ in ADAPTIVE])
def test_faces_shrink_where_the_surface_bends(method, mesh, rho_max, ratio_min):
    v, f = _run(method, mesh)
    rho = area_curvature_correlation(_oracle(mesh), v, f)
    ratio = decile_edge_ratio(_oracle(mesh), v, f)
    assert rho <= rho_max, f"{method} on {mesh}: area~curvature rank correlation {rho:+.3f}"
    assert ratio >= ratio_min, (f"{method} on {mesh}: median edge in the flattest decile is only "
                                f"{ratio:.2f}x that in the most curved one")


# uniform sizing: measured rho / ratio per mesh. |rho| <= 0.12 and ratio within 7 % of 1 hold on
# every mesh with margin; the adaptive bounds above are all beyond these.
UNIFORM = {"bumpy_sphere": (-0.001, 0.99), "open_patch": (+0.034, 1.00), "genus3": (-0.033, 1.03),
           "cad_gear": (+0.067, 0.99), "cad_box": (-0.013, 1.00), "torus_knot": (-0.023, 1.01)}


@pytest.mark.parametrize("mesh", sorted(UNIFORM))
def test_uniform_sizing_does_not_follow_curvature(mesh):
    v, f = _run("isotropic-ours", mesh)
    rho = area_curvature_correlation(_oracle(mesh), v, f)
    ratio = decile_edge_ratio(_oracle(mesh), v, f)
    assert abs(rho) <= 0.12, f"uniform sizing on {mesh}: rho {rho:+.3f} (measured {UNIFORM[mesh]})"
    assert 0.93 <= ratio <= 1.07, f"uniform sizing on {mesh}: decile ratio {ratio:.2f}"


@pytest.mark.parametrize("method, measured", [("csf", 0.021), ("adaptive-dunyach", 0.002)])
def test_constant_max_curvature_gives_no_adaptivity(method, measured):
    # the knot's tube has max principal curvature 1/0.3 everywhere (module docstring): a sizing
    # from max curvature must not invent a size trend there
    v, f = _run(method, "torus_knot")
    rho = area_curvature_correlation(_oracle("torus_knot"), v, f)
    assert abs(rho) <= 0.12, f"{method} on the torus knot: rho {rho:+.3f} (measured {measured:+.3f})"


# ---- the smoothing (Eqs. 2-4) matters -------------------------------------------------------


def _edges(f):
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0)


def _abrupt_fraction(field):
    """Fraction of input edges whose two target lengths differ by more than 1.5x."""
    length = np.asarray(field["target_length"])
    e = _edges(np.asarray(field["faces"]))
    return float(np.mean(np.abs(np.log(length[e[:, 0]] / length[e[:, 1]])) > np.log(1.5)))


# The paper's point of smoothing (Sec. 3): a field without abrupt changes, so neighbouring
# vertices get similar sizes. Measured fraction of input edges with a >1.5x size jump, smoothed /
# raw: knot 0.224 / 0.414, bumpy sphere 0.113 / 0.279, sphere 0.193 / 0.348, genus3 0.073 / 0.112.
# Bound: smoothing removes at least a quarter of the abrupt jumps (worst measured ratio 0.65).
# The OUTPUT meshes of csf and csf-nosmooth do not differ consistently in Q_min, Q_avg or area
# jumps between neighbouring faces (measured; the split/collapse hysteresis evens them out), so
# the check is on the field the remesher is given.
@pytest.mark.parametrize("mesh", ["torus_knot", "bumpy_sphere", "sphere", "genus3"])
def test_smoothing_removes_abrupt_size_jumps(mesh):
    from remeshbench.methods.csf import csf_field

    v, f = _mesh(mesh) if mesh != "sphere" else procedural.sphere(5000)
    smoothed = _abrupt_fraction(csf_field(v, f))
    raw = _abrupt_fraction(csf_field(v, f, smoothing=False))
    assert raw > 0.1, f"raw field on {mesh} has too few jumps ({raw:.3f}) to show anything"
    assert smoothed <= 0.75 * raw, f"{mesh}: smoothed {smoothed:.3f} vs raw {raw:.3f}"


@pytest.mark.parametrize("variant", ["paper", "authors-code"])
def test_nosmooth_field_is_the_raw_field_classified(variant):
    # csf-nosmooth must be exactly "the same engine minus Eqs. 2-4": the same raw values and l
    # as the smoothed field, and classes taken on the raw values (recomputed here with numpy:
    # the class of a vertex is the number of thresholds below its value).
    from remeshbench.methods.csf import csf_field

    v, f = procedural.torus(3000)
    full = csf_field(v, f, variant=variant)
    bare = csf_field(v, f, variant=variant, smoothing=False)
    np.testing.assert_array_equal(bare["raw"], full["raw"])
    np.testing.assert_array_equal(bare["smoothed"], bare["raw"])
    assert bare["mean_edge"] == full["mean_edge"]
    assert bare["iterations"] == 0 and len(bare["trace"]) == 0
    assert not np.array_equal(full["smoothed"], full["raw"])  # the full field did smooth
    cls = np.asarray(bare["vertex_class"])
    thresholds = np.asarray(bare["thresholds"])
    raw = np.asarray(bare["raw"])
    # every vertex lies between the thresholds of its class (ties at a threshold go either way)
    lo = np.concatenate([[-np.inf], thresholds])[cls]
    hi = np.concatenate([thresholds, [np.inf]])[cls]
    assert np.all((raw >= lo) & (raw <= hi))
    factors = np.array([1.8, 1.4, 1.0, 0.8, 0.6])
    np.testing.assert_allclose(bare["target_length"], factors[cls] * bare["mean_edge"], rtol=1e-15)


def test_nosmooth_method_runs_without_smoothing():
    out = load("csf-nosmooth").remesh(*procedural.torus(2000), target_vertices=1000)
    assert out.info["smoothing"] is False
    assert out.info["field"]["iterations"] == 0
    out = load("csf").remesh(*procedural.torus(2000), target_vertices=1000)
    assert out.info["smoothing"] is True and out.info["field"]["iterations"] > 0
