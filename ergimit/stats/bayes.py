"""The JZS Bayes factor of a one-sample or paired t test (Rouder, Speckman, Sun, Morey & Iverson 2009).

BF10 compares H1: the standardised effect delta ~ Cauchy(0, r) with H0: delta = 0, from the t statistic
alone. With N the effective sample size (n for a one-sample or paired test, n_a n_b / (n_a + n_b) for two
independent samples) and nu the t test's degrees of freedom (Rouder et al. 2009, eq. 1, with the prior
scale r):

    BF10 = integral_0^inf (1 + N g r^2)^(-1/2) (1 + t^2 / ((1 + N g r^2) nu))^(-(nu + 1) / 2)
                         (2 pi)^(-1/2) g^(-3/2) exp(-1 / (2 g)) dg  /  (1 + t^2 / nu)^(-(nu + 1) / 2)

g is the variance of delta under a normal prior, and its inverse-chi-square(1) mixing density makes the
prior on delta Cauchy. The integral is one-dimensional and smooth: scipy `quad` computes it. The
integrand is scaled by the denominator before integrating, so that large t (a tiny denominator) does not
underflow.
"""

from __future__ import annotations

import math

import numpy as np

R_MEDIUM = math.sqrt(2) / 2   # the "medium" Cauchy scale, 0.707 (BayesFactor, JASP, pingouin)


def jzs_bf10(t: float, n: float, df: float | None = None, r: float = R_MEDIUM) -> float:
    """BF10 of a t statistic under the JZS prior with Cauchy scale r.

    Parameters
    ----------
    t : float
        The t statistic.
    n : float
        Effective sample size N: the number of pairs of a paired test (one-sample: observations).
    df : float, optional
        Degrees of freedom of the t test; n - 1 if not given (one-sample or paired).
    r : float
        Scale of the Cauchy prior on the standardised effect (default sqrt(2) / 2).

    Returns
    -------
    float
        BF10 (> 1 favours an effect, < 1 no effect); NaN for a non-finite t, n < 2 or df <= 0.
    """
    from scipy.integrate import quad

    nu = n - 1 if df is None else df
    if not (np.isfinite(t) and np.isfinite(n) and n >= 2 and nu > 0 and r > 0):
        return float("nan")
    log_null = -(nu + 1) / 2 * math.log1p(t * t / nu)

    def integrand(g: float) -> float:
        if g <= 0:
            return 0.0
        a = 1 + n * g * r * r
        log_f = (-0.5 * math.log(a) - (nu + 1) / 2 * math.log1p(t * t / (a * nu)) - 0.5 * math.log(2 * math.pi)
                 - 1.5 * math.log(g) - 1 / (2 * g) - log_null)
        return math.exp(log_f)

    value, _ = quad(integrand, 0, np.inf, limit=200, epsabs=0, epsrel=1e-10)
    return float(value)
