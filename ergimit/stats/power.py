"""Power and sensitivity of the paired design (docs/method.md §6.7), statsmodels `TTestPower`.

For the study's number of subjects: the smallest |d_z| a two-sided paired t detects with the target
power at alpha / m (the first, strictest step of Holm over the m comparisons) and at alpha unadjusted;
for each observed d_z (comparisons.csv): the subjects a new study would need to detect it likewise.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from scipy import stats

from .paired import whole_numbers

POWER_COLUMNS = ("comparison", "outcome", "n_pairs", "cohen_dz", "alpha", "m", "alpha_holm", "power",
                 "min_dz_holm", "min_dz_unadjusted", "n_needed_holm", "n_needed_unadjusted", "note")
N_MAX = 100_000   # more subjects than this is reported as "more than N_MAX"


def min_effect(n: int, alpha: float, power: float) -> float:
    """The smallest |d_z| a two-sided paired t on n pairs detects with `power` at `alpha`."""
    from statsmodels.stats.power import TTestPower

    if n < 2:
        return np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return float(np.squeeze(TTestPower().solve_power(effect_size=None, nobs=n, alpha=alpha, power=power)))


def _power(dz: float, n: int, alpha: float) -> float:
    """Two-sided paired-t power from scipy's noncentral t, the check of statsmodels' roots (the wrong-sign
    tail, below alpha / 2, underflows to NaN for a large noncentrality and counts as 0 there)."""
    c, nc = stats.t.isf(alpha / 2, n - 1), abs(dz) * np.sqrt(n)
    return float(stats.nct.sf(c, n - 1, nc) + np.nan_to_num(stats.nct.cdf(-c, n - 1, nc)))


def subjects_needed(dz: float, alpha: float, power: float) -> tuple[float, str]:
    """(the fewest pairs n >= 2 whose two-sided paired t detects |dz| with `power` at `alpha`; note).

    statsmodels' solve_power, rounded up and checked with scipy's noncentral t (n reaches the power and
    n - 1 does not). For |dz| beyond ~4 statsmodels' solver returns NaN or a wrong root at n < 5; there the
    first n from 2 up that reaches the power is taken."""
    from statsmodels.stats.power import TTestPower

    if not np.isfinite(dz):
        return np.nan, ""
    if dz == 0:
        return np.nan, "d_z = 0: no number of subjects detects it"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        n0 = float(np.squeeze(TTestPower().solve_power(effect_size=abs(dz), nobs=None, alpha=alpha, power=power)))
    if np.isfinite(n0) and n0 > N_MAX:
        return np.nan, f"a d_z of {abs(dz):.3g} needs more than {N_MAX} subjects"
    if np.isfinite(n0):
        n = int(max(2, np.ceil(n0 - 1e-9)))
        if _power(dz, n, alpha) >= power and (n == 2 or _power(dz, n - 1, alpha) < power):
            return float(n), ""
    for n in range(2, 51):
        if _power(dz, n, alpha) >= power:
            return float(n), ""
    return np.nan, f"no solution for a d_z of {abs(dz):.3g}"


def power_table(comparisons: pd.DataFrame, n_subjects: int, alpha: float, power: float) -> pd.DataFrame:
    """POWER_COLUMNS: a `design` row for n_subjects, then one row per comparisons.csv row."""
    family = comparisons["family"] == "paper" if "family" in comparisons else np.ones(len(comparisons), bool)
    m = int(np.asarray(family).sum()) or len(comparisons)
    a_holm = alpha / m
    rows = [{"comparison": "design", "outcome": "", "n_pairs": n_subjects, "cohen_dz": np.nan,
             "n_needed_holm": np.nan, "n_needed_unadjusted": np.nan, "note": ""}]
    for r in comparisons.itertuples(index=False):
        n_holm, note_holm = subjects_needed(r.cohen_dz, a_holm, power)
        n_raw, note_raw = subjects_needed(r.cohen_dz, alpha, power)
        rows.append({"comparison": r.comparison, "outcome": r.outcome, "n_pairs": int(r.n_pairs),
                     "cohen_dz": r.cohen_dz, "n_needed_holm": n_holm, "n_needed_unadjusted": n_raw,
                     "note": "; ".join(dict.fromkeys(n for n in (note_holm, note_raw) if n))})
    for row in rows:
        row.update(alpha=alpha, m=m, alpha_holm=a_holm, power=power,
                   min_dz_holm=min_effect(row["n_pairs"], a_holm, power),
                   min_dz_unadjusted=min_effect(row["n_pairs"], alpha, power))
    return whole_numbers(pd.DataFrame(rows)[list(POWER_COLUMNS)], ("n_needed_holm", "n_needed_unadjusted"))
