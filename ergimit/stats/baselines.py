"""The task definitions against the field's standard learners (docs/method.md §6.9, table `baselines.csv`).

Per subject and outcome a method's value is the mean over its seeds (reconstructions and baseline runs
alike: seed s of both starts from the same hanging state). The comparisons: posneg vs each baseline,
posonly vs each baseline, and bc-neg vs bc (do negatives help a learner outside ergodic imitation?);
each pairs the subjects that have both values and reports what the paper's comparisons report (paired t
with the 95 % CI of the mean difference, Cohen's d_z, Wilcoxon signed-rank with the rank-biserial r, Welch
t; `ergimit.stats.paired.paired_test`), with Holm's adjustment over this table's own rows: a family of its
own, kept apart from the paper's family of 8 so that adding baselines moves none of the paper's numbers.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..baselines import BASELINE_SOURCES
from .paired import OUTCOMES, holm, paired_test

METHODS = ("demos", "posonly", "negonly", "posneg") + BASELINE_SOURCES   # value columns (demos: the positives)
BASELINE_COMPARISONS = tuple((f"{a}_vs_{b}", a, b) for a in ("posneg", "posonly") for b in BASELINE_SOURCES) + (
    ("bc-neg_vs_bc", "bc-neg", "bc"),)
BASELINE_COLUMNS = ("comparison", "outcome", "better", "a", "b", "n_subjects", "n_excluded", "excluded", "n_pairs",
                    "mean_a", "mean_b", "mean_diff", "ci_low", "ci_high", "t", "df", "p", "cohen_dz", "wilcoxon_W",
                    "wilcoxon_p", "rank_biserial_r", "p_holm", "welch_t", "welch_df", "welch_p", "note")
_SOURCE = {"demos": "demo_pos"}


def method_values(metrics: pd.DataFrame, subjects: list[str]) -> pd.DataFrame:
    """One row per (subject, outcome) with each method's mean over its seeds (NaN where the subject has none)."""
    means = metrics.groupby(["subject", "source"], sort=False)[list(OUTCOMES)].mean()
    rows = []
    for subject in subjects:
        for outcome in OUTCOMES:
            row = {"subject": subject, "outcome": outcome}
            for method in METHODS + ("expert",):
                key = (subject, _SOURCE.get(method, method))
                row[method] = float(means.loc[key, outcome]) if key in means.index else np.nan
            rows.append(row)
    return pd.DataFrame(rows, columns=["subject", "outcome", *METHODS, "expert"])


def compare_baselines(values: pd.DataFrame, subjects: list[str]) -> pd.DataFrame:
    """The baselines table (BASELINE_COLUMNS) over `subjects`, Holm-adjusted over its own rows."""
    rows = []
    for name, a, b in BASELINE_COMPARISONS:
        for outcome, sign in OUTCOMES.items():
            v = values[values["outcome"] == outcome].set_index("subject").reindex(subjects)
            both = v[a].notna() & v[b].notna()
            excluded = [f"{s}: no {'/'.join(g for g in (a, b) if np.isnan(v.loc[s, g]))}"
                        for s in subjects if not both[s]]
            rows.append({"comparison": name, "outcome": outcome, "better": "higher" if sign > 0 else "lower",
                         "a": a, "b": b, "n_subjects": len(subjects), "n_excluded": len(excluded),
                         "excluded": "; ".join(excluded), **paired_test(v.loc[both, a], v.loc[both, b])})
    table = pd.DataFrame(rows)
    table["p_holm"] = holm(table["p"].to_numpy(float))
    return table[list(BASELINE_COLUMNS)]


def judge(row, alpha: float = 0.05) -> str:
    """One comparison on one outcome, by the rule of `ergimit.reports.baselines`: "a better" / "b better"
    (Holm-adjusted paired p < alpha, by the sign of the mean difference and the outcome's better direction),
    "a ahead, not significant" / "b ahead, not significant", or "no test" (fewer than 2 pairs or no variance)."""
    diff, p = row["mean_diff"], row["p_holm"]
    if not np.isfinite(diff) or not np.isfinite(p):
        return "no test"
    sign = 1.0 if row["better"] == "higher" else -1.0
    ahead = "a" if sign * diff > 0 else "b" if sign * diff < 0 else None
    if ahead is None:
        return "no test"
    return f"{ahead} better" if p < alpha else f"{ahead} ahead, not significant"
