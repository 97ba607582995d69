"""Elementary functions whose results do not depend on the CPU: the procedural meshes'
coordinates (:mod:`remeshbench.datasets.procedural`) and the cleaning's zero-area test.

Why: numpy's float64 ``sin``, ``cos``, ``exp``, ``arctan2`` ... and Python's ``math`` versions run
CPU-specific code: numpy dispatches them to AVX-512 (SVML) kernels where the CPU has AVX-512 and
to the C library otherwise, and glibc's libm itself picks FMA / non-FMA variants at load time
(``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA`` changes ``math.sin`` in the last bit). BLAS
(``@``, ``np.dot``, 1-D ``np.linalg.norm``, ``np.linalg.qr``) picks a kernel per CPU too
(``OPENBLAS_CORETYPE``). Each of these is accurate to about an ulp, but not the *same* ulp
everywhere, so a mesh made with them has different bytes -- a different checksum -- on another
machine.

What is here uses only numpy's ``+ - * /``, ``sqrt`` (IEEE 754 requires all five correctly
rounded, so every CPU returns the same bits; numpy applies each as its own ufunc, so no compiler
can fuse a multiply and an add into one FMA) and exact operations (``rint``, ``abs``,
comparisons, ``where``, integer bit manipulation). Constants are derived here from exact rational
series (:class:`fractions.Fraction`), the polynomials are Taylor series truncated where the rest
is below 2^-55 relative.

Accuracy, measured against glibc's libm (itself within 1 ulp of exact) in
``tests/test_portable_math.py``: :func:`sincos` and :func:`exp` within 2 ulp of it, :func:`atan2`
within 3 ulp (1, 2, 1 and 2 ulp seen for sin, cos, exp and atan2 on 400,000 arguments each).
"""

from __future__ import annotations

from fractions import Fraction
from math import factorial, sqrt

import numpy as np

__all__ = ["sincos", "exp", "atan2", "dot_rows", "norm_rows", "uniform", "SINCOS_MAX_ABS"]


# -- constants, derived from exact series ------------------------------------------------------------

def _atan_inverse(k: int, terms: int) -> Fraction:
    """atan(1/k) by its alternating Taylor series (error below the first omitted term)."""
    return sum(Fraction((-1) ** i, (2 * i + 1) * k ** (2 * i + 1)) for i in range(terms))


_PI = 16 * _atan_inverse(5, 60) - 4 * _atan_inverse(239, 30)  # Machin; error < 10^-80
# ln 2 = 2 atanh(1/3) = 2 sum 1 / ((2i + 1) 3^(2i + 1)); error < 10^-80
_LN2 = 2 * sum(Fraction(1, (2 * i + 1) * 3 ** (2 * i + 1)) for i in range(90))


def _to_bits(value: Fraction, bits: int) -> float:
    """``value`` rounded to ``bits`` significant bits (nearest), as a float (exact for bits <= 53)."""
    sign = -1 if value < 0 else 1
    value = abs(value)
    exponent = value.numerator.bit_length() - value.denominator.bit_length()
    if Fraction(2) ** exponent > value:
        exponent -= 1
    scale = Fraction(2) ** (bits - 1 - exponent)
    return sign * float(round(value * scale) / scale)


# pi/2 in three parts: the first two have 33 significant bits, so n * part is exact for |n| < 2^20
_PIO2 = _PI / 2
_PIO2_1 = _to_bits(_PIO2, 33)
_PIO2_2 = _to_bits(_PIO2 - Fraction(_PIO2_1), 33)
_PIO2_3 = float(_PIO2 - Fraction(_PIO2_1) - Fraction(_PIO2_2))
_TWO_OVER_PI = float(1 / _PIO2)
_PIO2_HI = float(_PIO2)
_PIO2_LO = float(_PIO2 - Fraction(_PIO2_HI))
_PI_HI = float(_PI)
_PI_LO = float(_PI - Fraction(_PI_HI))
_PIO4_HI = float(_PI / 4)
_PIO4_LO = float(_PI / 4 - Fraction(_PIO4_HI))
_TAN_PI_8 = sqrt(2.0) - 1.0  # branch point of atan; any value near tan(pi/8) would do
# ln 2 in two parts: the first has 42 significant bits, so k * part is exact for |k| < 2^11
_LN2_HI = _to_bits(_LN2, 42)
_LN2_LO = float(_LN2 - Fraction(_LN2_HI))
_INV_LN2 = float(1 / _LN2)

#: |x| above this is refused by :func:`sincos` (n * pi/2 parts exact only for |n| < 2^19).
SINCOS_MAX_ABS = float(2 ** 19 * _PIO2)


# sin r = r + r^3 (-1/3! + r^2/5! - ... + r^14/17!), |r| <= pi/4: the next term is < 2^-62 relative
_SIN = [float(Fraction((-1) ** (i + 1), factorial(2 * i + 3))) for i in range(8)]
# cos r = 1 - r^2/2 + r^4 (1/4! - r^2/6! + ... - r^14/18!): the next term is < 2^-65
_COS = [float(Fraction((-1) ** i, factorial(2 * i + 4))) for i in range(8)]
# exp r = sum r^k / k!, k <= 13, |r| <= ln2 / 2: the next term is < 2^-57 relative
_EXP = [float(Fraction(1, factorial(k))) for k in range(14)]
# atan y = y + y^3 (-1/3 + y^2/5 - ... + y^38/41), |y| <= tan(pi/8): the next term is < 2^-58
_ATAN = [float(Fraction((-1) ** i, 2 * i + 1)) for i in range(1, 21)]


def _horner(z, coefficients):
    """c0 + z (c1 + z (c2 + ...)), evaluated innermost first."""
    acc = np.full_like(z, coefficients[-1])
    for c in coefficients[-2::-1]:
        acc = acc * z + c
    return acc


def _two_sum(a, b):
    """s = fl(a + b) and the exact error e, a + b = s + e (Knuth; any magnitudes)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


# -- the functions ----------------------------------------------------------------------------------

def sincos(x):
    """Sine and cosine of ``x`` (radians), the same bits on every CPU.

    Parameters
    ----------
    x : (...) float
        Finite, ``|x| <= SINCOS_MAX_ABS`` (~8.2e5).

    Returns
    -------
    sin, cos : (...) float64
        Within 2 ulp of libm's (plus an absolute error below 2^-99 from the three-part pi/2,
        which only shows where the result itself is below ~2^-46).

    Raises
    ------
    ValueError
        Non-finite ``x`` or ``|x| > SINCOS_MAX_ABS``.
    """
    x = np.asarray(x, dtype=np.float64)
    if x.size and not (np.abs(x) <= SINCOS_MAX_ABS).all():
        raise ValueError(f"sincos: arguments must be finite with |x| <= {SINCOS_MAX_ABS:.6g}")
    # x = n pi/2 + r, |r| <= pi/4: x - n P1 and n P2 are exact, the rest is carried as r + rr
    n = np.rint(x * _TWO_OVER_PI)
    t = x - n * _PIO2_1
    r, err = _two_sum(t, -(n * _PIO2_2))
    r, rr = _two_sum(r, err - n * _PIO2_3)
    z = r * r
    s = r + (r * z) * _horner(z, _SIN)
    c = (1.0 - z * 0.5) + (z * z) * _horner(z, _COS)
    # sin(r + rr) = sin r + rr cos r, cos(r + rr) = cos r - rr sin r (|rr| <= ulp(r) / 2)
    s, c = s + rr * c, c - rr * s
    q = n.astype(np.int64) & 3  # the quadrant; & 3 is the right residue for negative n too
    sin = np.where(q == 0, s, np.where(q == 1, c, np.where(q == 2, -s, -c)))
    cos = np.where(q == 0, c, np.where(q == 1, -s, np.where(q == 2, -c, s)))
    return sin, cos


def _pow2(k):
    """2.0 ** k for integer arrays k in [-1022, 1023], built from the exponent bits (exact)."""
    return ((k + 1023).astype(np.int64) << 52).view(np.float64)


def exp(x):
    """e ** ``x``, the same bits on every CPU.

    Parameters
    ----------
    x : (...) float
        Any value: below about -745 gives 0, above about 709.78 gives inf, NaN stays NaN.

    Returns
    -------
    (...) float64
        Within 2 ulp of libm's (where it is a normal float).
    """
    x = np.asarray(x, dtype=np.float64)
    nan = np.isnan(x)
    xs = np.clip(np.where(nan, 0.0, x), -746.0, 710.0)
    # x = k ln2 + r, |r| <= ln2 / 2: x - k LN2_HI is exact (Sterbenz), one rounding after it
    k = np.rint(xs * _INV_LN2)
    r = (xs - k * _LN2_HI) - k * _LN2_LO
    p = _horner(r, _EXP)
    # 2^k in two factors, each a normal float: the first product is exact, the second rounds
    # once (into the subnormal range or to inf where the result is there)
    ki = k.astype(np.int64)
    half = ki >> 1
    with np.errstate(over="ignore"):  # inf is the answer there
        out = (p * _pow2(half)) * _pow2(ki - half)
    return np.where(nan, x, out)


def _atan_unit(a):
    """atan(a) for 0 <= a <= 1: a <= tan(pi/8) directly, else pi/4 + atan((a - 1) / (a + 1))."""
    high = a > _TAN_PI_8
    y = np.where(high, (a - 1.0) / (a + 1.0), a)  # a - 1 is exact for a in [1/2, 1]
    z = y * y
    t = y + (y * z) * _horner(z, _ATAN)
    return np.where(high, _PIO4_HI + (t + _PIO4_LO), t)


def atan2(y, x):
    """The angle of the point (``x``, ``y``) in (-pi, pi], the same bits on every CPU.

    IEEE conventions for signed zeros (``atan2(0, -0) = pi``, ``atan2(-0, x > 0) = -0``).

    Parameters
    ----------
    y, x : (...) float
        Finite, broadcast together.

    Returns
    -------
    (...) float64
        Within 3 ulp of libm's.

    Raises
    ------
    ValueError
        A non-finite argument.
    """
    y, x = np.broadcast_arrays(np.asarray(y, dtype=np.float64), np.asarray(x, dtype=np.float64))
    if not (np.isfinite(y).all() and np.isfinite(x).all()):
        raise ValueError("atan2: arguments must be finite")
    ay, ax = np.abs(y), np.abs(x)
    big, small = np.maximum(ay, ax), np.minimum(ay, ax)
    t = _atan_unit(np.where(big > 0, small / np.where(big > 0, big, 1.0), 0.0))
    left = np.signbit(x)
    # steep: pi/2 -+ t; flat: t or pi - t; the constants' low parts go in before the last rounding
    steep = np.where(left, _PIO2_HI + (t + _PIO2_LO), _PIO2_HI - (t - _PIO2_LO))
    flat = np.where(left, _PI_HI - (t - _PI_LO), t)
    t = np.where(ay > ax, steep, flat)
    return np.where(np.signbit(y), -t, t)


def dot_rows(a, b):
    """Row-wise dot product of (..., 3) arrays as ``(a0 b0 + a1 b1) + a2 b2`` (no BLAS, no einsum).

    Returns
    -------
    (...) float64
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return (a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]) + a[..., 2] * b[..., 2]


def norm_rows(a):
    """Euclidean length of each (..., 3) row, ``sqrt(dot_rows(a, a))``.

    Returns
    -------
    (...) float64
    """
    return np.sqrt(dot_rows(a, a))


def uniform(rng: np.random.Generator, low: float, high: float, size=None):
    """``rng.uniform(low, high, size)`` with the arithmetic done by numpy ufuncs.

    The same draws (``rng.random``: 53 random bits times 2^-53, exact) and the same formula as
    numpy's C code (``low + (high - low) * u``), so on x86_64 the values are bit-identical to
    ``rng.uniform``'s; done as two ufuncs, no compiler can contract them into one fused
    multiply-add (as an aarch64 build of numpy's C code may).

    Returns
    -------
    (size) float64
    """
    low, high = float(low), float(high)
    return low + (high - low) * rng.random(size)
