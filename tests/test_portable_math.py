"""The CPU-independent elementary functions of the procedural meshes: constants, accuracy
against glibc's libm (itself within 1 ulp of exact), special values, refused arguments."""

import math
from decimal import Decimal, getcontext
from fractions import Fraction

import numpy as np
import pytest

from remeshbench.mesh import portable_math as pm


def ulps(got, ref):
    """|got - ref| in units of the last place of ref (of the smallest normal near zero)."""
    ref = np.asarray(ref, dtype=np.float64)
    return np.abs(np.asarray(got) - ref) / np.maximum(np.spacing(np.abs(ref)), np.spacing(2.0 ** -1022))


def test_constants_are_derived_right():
    assert float(pm._PI) == math.pi
    getcontext().prec = 100
    ln2 = Decimal(2).ln()
    assert abs(Decimal(pm._LN2.numerator) / Decimal(pm._LN2.denominator) - ln2) < Decimal("1e-80")
    # the parts of pi/2 and ln 2: short enough for exact products, together accurate to ~2^-115
    for part, bits in ((pm._PIO2_1, 33), (pm._PIO2_2, 33), (pm._LN2_HI, 42)):
        odd = Fraction(part).numerator  # part = odd / 2^k: its significant bits
        assert odd % 2 == 1 and odd.bit_length() <= bits
    rest = pm._PIO2 - Fraction(pm._PIO2_1) - Fraction(pm._PIO2_2) - Fraction(pm._PIO2_3)
    assert abs(rest) < Fraction(1, 2 ** 115)
    assert pm._SIN[0] == -1 / 6 and pm._COS[0] == 1 / 24 and pm._EXP[:3] == [1.0, 1.0, 0.5]


def test_sincos_within_two_ulp_of_libm():
    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(-10, 10, 100_000), rng.uniform(-1e3, 1e3, 30_000),
                        rng.uniform(-pm.SINCOS_MAX_ABS, pm.SINCOS_MAX_ABS, 30_000),
                        np.arange(-2000, 2000) * (math.pi / 2),  # next to the quadrant borders
                        rng.uniform(-1e-3, 1e-3, 10_000)])
    s, c = pm.sincos(x)
    ref_s, ref_c = np.array([math.sin(t) for t in x]), np.array([math.cos(t) for t in x])
    # measured: sin 1 ulp, cos 2 ulp; where the value is near 0 the error is absolute (< 2^-52)
    assert ulps(s, ref_s)[np.abs(ref_s) > 1e-10].max() <= 2
    assert ulps(c, ref_c)[np.abs(ref_c) > 1e-10].max() <= 2
    assert np.abs(s - ref_s).max() <= 2.0 ** -52 and np.abs(c - ref_c).max() <= 2.0 ** -52
    assert pm.sincos(0.0) == (0.0, 1.0)
    assert pm.sincos(np.zeros((2, 3)))[0].shape == (2, 3)


@pytest.mark.parametrize("bad", [np.inf, np.nan, 1e7])
def test_sincos_refuses_what_it_cannot_reduce(bad):
    with pytest.raises(ValueError, match="sincos"):
        pm.sincos(np.array([0.5, bad]))


def test_exp_within_two_ulp_of_libm_and_its_special_values():
    rng = np.random.default_rng(6)
    x = np.concatenate([rng.uniform(-20, 20, 100_000), rng.uniform(-708, 709, 50_000), [1e-20, -1e-20]])
    ref = np.array([math.exp(t) for t in x])
    assert ulps(pm.exp(x), ref).max() <= 2  # measured 1
    tiny = np.array([-740.0, -745.0])  # subnormal results: one rounding, as libm's
    assert np.array_equal(pm.exp(tiny), [math.exp(t) for t in tiny])
    out = pm.exp(np.array([0.0, -800.0, 800.0, -np.inf, np.inf, np.nan]))
    assert out[0] == 1.0 and out[1] == 0.0 and out[2] == np.inf and out[3] == 0.0
    assert out[4] == np.inf and np.isnan(out[5])


def test_atan2_within_three_ulp_of_libm_with_ieee_signed_zeros():
    rng = np.random.default_rng(7)
    y = rng.normal(size=100_000) * 10.0 ** rng.uniform(-5, 5, 100_000)
    x = rng.normal(size=100_000) * 10.0 ** rng.uniform(-5, 5, 100_000)
    ref = np.array([math.atan2(a, b) for a, b in zip(y, x)])
    assert ulps(pm.atan2(y, x), ref).max() <= 3  # measured 2
    u = np.linspace(0.0, 1.0, 20_001)  # both sides of the tan(pi/8) branch point
    assert ulps(pm.atan2(u, 1.0), [math.atan(t) for t in u]).max() <= 3
    for a, b in [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0), (1.0, 0.0), (-1.0, -0.0),
                 (0.0, -2.0), (-0.0, -2.0)]:
        got = float(pm.atan2(a, b))
        assert got == math.atan2(a, b) and math.copysign(1, got) == math.copysign(1, math.atan2(a, b))
    with pytest.raises(ValueError, match="finite"):
        pm.atan2(np.array([1.0, np.inf]), 1.0)


def test_uniform_draws_what_rng_uniform_draws():
    # same stream position afterwards, values within an ulp (bit-identical where numpy's C code
    # is not compiled with fused multiply-adds, as on x86_64)
    a, b = np.random.default_rng(3), np.random.default_rng(3)
    mine, numpys = pm.uniform(a, -0.3, 0.3, 10_000), b.uniform(-0.3, 0.3, 10_000)
    assert ulps(mine, numpys).max() <= 1 and a.random() == b.random()
    assert isinstance(pm.uniform(a, 0.0, 2.0), float)


def test_dot_and_norm_rows():
    a = np.array([[1.0, 2.0, 2.0], [3.0, 0.0, 4.0]])
    assert np.array_equal(pm.norm_rows(a), [3.0, 5.0])
    assert np.array_equal(pm.dot_rows(a, a[::-1]), [11.0, 11.0])
