"""Elementary functions in plain IEEE-754 double arithmetic: the same bits on every machine.

The closed loops of the study are chaotic: a last-bit difference in one step becomes a different
run within seconds. libm's and NumPy's sin, cos, exp and log are not the same bits everywhere:
glibc picks an FMA-built variant at load time on CPUs that have FMA, and NumPy runs SIMD (SVML)
loops on AVX-512 machines. So every number that feeds a table or a figure is computed with these
functions instead: an argument reduction and a Taylor polynomial evaluated by Horner's rule in a
fixed order, compiled without ``fastmath`` (no reassociation, no FMA contraction), so that every
step is one correctly rounded IEEE-754 operation and the result depends on the inputs alone.
``docs/engine.md`` ("Bit-for-bit on every machine") says what this costs and what it covers.

Accuracy: within 2 units in the last place of the correctly rounded value on the ranges the
package uses (tests compare with 50-digit references); sin and cos reduce exactly for
|x| < 2^19 pi and lose accuracy, not determinism, beyond.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, vectorize

# pi/2 as p1 + p2 + p3, p1 and p2 with 33 significant bits: n * p1 and n * p2 are exact for |n| < 2^20
_PIO2_1 = 1.5707963267341256
_PIO2_2 = 6.077100506303966e-11
_PIO2_3 = 2.0222662487959506e-21
_TWO_OVER_PI = 0.6366197723675814
# ln 2 as hi + lo, hi with 32 significant bits
_LN2_HI = 0.6931471806019545
_LN2_LO = -4.2009150726810846e-11
_INV_LN2 = 1.4426950408889634
_SQRT_HALF = 0.7071067811865476


@njit(cache=True, inline="always")
def _sin_kernel(r):
    """sin r for |r| <= pi/4: Taylor series to r^19 (truncation below 1e-19 relative)."""
    r2 = r * r
    p = -1.0 / 121645100408832000.0
    p = p * r2 + 1.0 / 355687428096000.0
    p = p * r2 - 1.0 / 1307674368000.0
    p = p * r2 + 1.0 / 6227020800.0
    p = p * r2 - 1.0 / 39916800.0
    p = p * r2 + 1.0 / 362880.0
    p = p * r2 - 1.0 / 5040.0
    p = p * r2 + 1.0 / 120.0
    p = p * r2 - 1.0 / 6.0
    return r + r * (r2 * p)


@njit(cache=True, inline="always")
def _cos_kernel(r):
    """cos r for |r| <= pi/4: Taylor series to r^20."""
    r2 = r * r
    p = 1.0 / 2432902008176640000.0
    p = p * r2 - 1.0 / 6402373705728000.0
    p = p * r2 + 1.0 / 20922789888000.0
    p = p * r2 - 1.0 / 87178291200.0
    p = p * r2 + 1.0 / 479001600.0
    p = p * r2 - 1.0 / 3628800.0
    p = p * r2 + 1.0 / 40320.0
    p = p * r2 - 1.0 / 720.0
    p = p * r2 + 1.0 / 24.0
    h = 0.5 * r2
    w = 1.0 - h
    return w + (((1.0 - w) - h) + r2 * r2 * p)


@njit(cache=True, inline="always")
def _reduce(x):
    """x = n pi/2 + r with |r| <= ~pi/4; returns (r, n mod 4)."""
    n = np.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - n * _PIO2_1) - n * _PIO2_2) - n * _PIO2_3
    q = int(n - 4.0 * np.floor(n * 0.25))
    return r, q


@njit(cache=True, inline="always")
def sincos(x):
    """(sin x, cos x) with one argument reduction."""
    if not np.isfinite(x):
        return np.nan, np.nan
    r, q = _reduce(x)
    s = _sin_kernel(r)
    c = _cos_kernel(r)
    if q == 0:
        return s, c
    if q == 1:
        return c, -s
    if q == 2:
        return -s, -c
    return -c, s


@njit(cache=True, inline="always")
def sin(x):
    """sin x."""
    return sincos(x)[0]


@njit(cache=True, inline="always")
def cos(x):
    """cos x."""
    return sincos(x)[1]


@njit(cache=True, inline="always")
def _expm1_taylor(r):
    """exp(r) - 1 for |r| <= 0.35 (Taylor series to r^14)."""
    p = 1.0 / 87178291200.0
    p = p * r + 1.0 / 6227020800.0
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    return r + r * (r * p)


@njit(cache=True, inline="always")
def exp(x):
    """e^x: x = n ln 2 + r, e^x = 2^n e^r."""
    if x != x:
        return np.nan
    if x > 709.782712893384:
        return np.inf
    if x < -745.1332191019412:
        return 0.0
    n = np.floor(x * _INV_LN2 + 0.5)
    r = (x - n * _LN2_HI) - n * _LN2_LO
    return math.ldexp(1.0 + _expm1_taylor(r), int(n))


@njit(cache=True, inline="always")
def expm1(x):
    """e^x - 1, accurate near 0."""
    if -0.34 <= x <= 0.34:
        return _expm1_taylor(x)
    return exp(x) - 1.0


@njit(cache=True, inline="always")
def tanh(x):
    """tanh x = expm1(2|x|) / (expm1(2|x|) + 2), signed."""
    a = abs(x)
    if a != a:
        return np.nan
    if a > 22.0:
        t = 1.0
    else:
        e = expm1(2.0 * a) if 2.0 * a > 0.34 else _expm1_taylor(2.0 * a)
        t = e / (e + 2.0)
    return t if x >= 0.0 else -t


@njit(cache=True, inline="always")
def log(x):
    """Natural log: x = 2^e m, sqrt(1/2) <= m < sqrt(2), log m = 2 atanh((m - 1)/(m + 1))."""
    if x != x or x < 0.0:
        return np.nan
    if x == 0.0:
        return -np.inf
    if x == np.inf:
        return np.inf
    m, e = math.frexp(x)
    if m < _SQRT_HALF:
        m = m * 2.0
        e -= 1
    s = (m - 1.0) / (m + 1.0)
    s2 = s * s
    p = 1.0 / 23.0
    p = p * s2 + 1.0 / 21.0
    p = p * s2 + 1.0 / 19.0
    p = p * s2 + 1.0 / 17.0
    p = p * s2 + 1.0 / 15.0
    p = p * s2 + 1.0 / 13.0
    p = p * s2 + 1.0 / 11.0
    p = p * s2 + 1.0 / 9.0
    p = p * s2 + 1.0 / 7.0
    p = p * s2 + 1.0 / 5.0
    p = p * s2 + 1.0 / 3.0
    f = m - 1.0
    log_m = f - s * (f - 2.0 * s2 * p)   # 2s(1 + s2 p) written around f = m - 1 for accuracy near 1
    return e * _LN2_HI + (e * _LN2_LO + log_m)


@njit(cache=True, inline="always")
def power(x, y):
    """x^y for x >= 0: exact repeated squaring for integer y, e^(y log x) otherwise."""
    if y == 1.0:
        return x
    if y == np.floor(y) and abs(y) <= 64.0:
        n = int(abs(y))
        acc = 1.0
        b = x
        while n > 0:
            if n & 1:
                acc *= b
            b *= b
            n >>= 1
        return acc if y >= 0.0 else 1.0 / acc
    if x == 0.0:
        return 0.0 if y > 0.0 else np.inf
    return exp(y * log(x))


# Array forms for NumPy code (learning, densities, figures): ufuncs over the scalar kernels, so the
# same bits as inside the compiled controllers.

@vectorize(["float64(float64)"], cache=True)
def cos_array(x):
    """cos of every element of x (array or scalar), the kernels' bits."""
    return cos(x)


@vectorize(["float64(float64)"], cache=True)
def sin_array(x):
    """sin of every element of x (array or scalar), the kernels' bits."""
    return sin(x)


@vectorize(["float64(float64)"], cache=True)
def exp_array(x):
    """e^x of every element of x (array or scalar), the kernels' bits."""
    return exp(x)


@vectorize(["float64(float64)"], cache=True)
def log_array(x):
    """Natural log of every element of x (array or scalar), the kernels' bits."""
    return log(x)


# Small dense linear algebra in a fixed order (BLAS and LAPACK pick CPU-specific kernels whose
# summation order, and so last bits, differ between machines).

@njit(cache=True)
def matmul(a, b):
    """a @ b, each entry summed over k in order."""
    out = np.zeros((a.shape[0], b.shape[1]))
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            acc = 0.0
            for k in range(a.shape[1]):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc
    return out


@njit(cache=True)
def solve(a, b):
    """x with a x = b (a square, b a vector) by Gaussian elimination with partial pivoting."""
    n = a.shape[0]
    m = a.copy()
    x = b.copy()
    for c in range(n):
        piv = c
        for r in range(c + 1, n):
            if abs(m[r, c]) > abs(m[piv, c]):
                piv = r
        if piv != c:
            for k in range(n):
                m[c, k], m[piv, k] = m[piv, k], m[c, k]
            x[c], x[piv] = x[piv], x[c]
        for r in range(c + 1, n):
            f = m[r, c] / m[c, c]
            for k in range(c, n):
                m[r, k] -= f * m[c, k]
            x[r] -= f * x[c]
    for c in range(n - 1, -1, -1):
        acc = x[c]
        for k in range(c + 1, n):
            acc -= m[c, k] * x[k]
        x[c] = acc / m[c, c]
    return x


@njit(cache=True)
def min_norm_step(jac, error):
    """The minimum-norm least-squares step J^T (J J^T + 1e-12 I)^-1 e of J dq = e (damped: finite at
    singular configurations, and the damping is far below the entries of J J^T elsewhere)."""
    gram = matmul(jac, jac.T.copy())
    for i in range(gram.shape[0]):
        gram[i, i] += 1e-12
    y = solve(gram, error)
    out = np.zeros(jac.shape[1])
    for j in range(jac.shape[1]):
        acc = 0.0
        for i in range(jac.shape[0]):
            acc += jac[i, j] * y[i]
        out[j] = acc
    return out
