"""The paper's tests (docs/method.md §6.1): paired comparisons of reconstructions with demonstrations.

Per subject and outcome, "demos" is the mean over the subject's selected positive demonstrations (the
best attempts it was learned from) and a definition's value is the mean over its reconstruction seeds.
Each comparison a vs b pairs subjects that have both values and reports the paired t (df, two-sided p,
mean difference a - b with its 95 % CI, Cohen's d_z = mean(d) / sd(d)) with its JZS Bayes factor BF10, the
Shapiro-Wilk test of the differences, the Wilcoxon signed-rank test (zeros dropped) with the matched-pairs
rank-biserial r = (R+ - R-) / (R+ + R-), which of the two tests leads (LEAD_RULE), and the lead test's p
Holm-adjusted over the paper's six tests (PAPER_FAMILY; negonly vs demos is not a claim of the paper and is
reported outside the family). The Welch t on the two unpaired samples is kept for reference only: the
paper's printed "F" values do not read as any one statistic (docs/method.md §6.2). Degenerate input (fewer
than 2 pairs, zero variance) gives NaN and a note, never an exception. scipy and statsmodels do every
distribution.
"""

from __future__ import annotations

import csv
import io
import warnings

import numpy as np
import pandas as pd
from scipy import stats
from statsmodels.stats.multitest import multipletests

from .bayes import jzs_bf10

from .. import registry

# outcome -> +1 if higher is better, -1 if lower is better
OUTCOMES = {name: o.sign for name, o in registry.OUTCOMES.items()}
GROUPS = dict(registry.GROUPS)   # per-subject value -> metrics.csv source
COMPARISONS = (("posonly_vs_demos", "posonly", "demos"), ("posneg_vs_demos", "posneg", "demos"),
               ("posneg_vs_posonly", "posneg", "posonly"), ("negonly_vs_demos", "negonly", "demos"))
# the paper's six t tests (§V.A-B): the Holm family; negonly vs demos is descriptive
PAPER_FAMILY = ("posonly_vs_demos", "posneg_vs_demos", "posneg_vs_posonly")
SHAPIRO_ALPHA = 0.05
LEAD_RULE = (f"the Wilcoxon signed-rank test leads where Shapiro-Wilk rejects normal differences "
             f"(p < {SHAPIRO_ALPHA:g}); otherwise the paired t leads")
TEST_FIELDS = ("n_pairs", "mean_a", "mean_b", "mean_diff", "ci_low", "ci_high", "t", "df", "p", "cohen_dz", "bf10",
               "shapiro_W", "shapiro_p", "wilcoxon_W", "wilcoxon_p", "rank_biserial_r", "lead", "p_lead",
               "welch_t", "welch_df", "welch_p")
COMPARISON_COLUMNS = ("comparison", "outcome", "better", "a", "b", "family", "n_subjects", "n_excluded", "excluded",
                      "n_pairs", "mean_a", "mean_b", "mean_diff", "ci_low", "ci_high", "t", "df", "p", "cohen_dz",
                      "bf10", "shapiro_W", "shapiro_p", "wilcoxon_W", "wilcoxon_p", "rank_biserial_r", "lead", "p_lead",
                      "p_holm", "welch_t", "welch_df", "welch_p", "note")
VALUE_COLUMNS = ("subject", "outcome") + tuple(GROUPS)


def subject_values(metrics: pd.DataFrame, subjects: list[str]) -> pd.DataFrame:
    """One row per (subject, outcome) with each group's mean (NaN where the subject has none)."""
    means = metrics.groupby(["subject", "source"], sort=False)[list(OUTCOMES)].mean()
    rows = []
    for subject in subjects:
        for outcome in OUTCOMES:
            row = {"subject": subject, "outcome": outcome}
            for group, source in GROUPS.items():
                row[group] = float(means.loc[(subject, source), outcome]) if (subject, source) in means.index else np.nan
            rows.append(row)
    return pd.DataFrame(rows, columns=list(VALUE_COLUMNS))


def paired_test(a, b) -> dict:
    """Every TEST_FIELDS number of the paired comparison a vs b (equal-length arrays), and a note."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = a - b
    n = int(d.size)
    out = dict.fromkeys(TEST_FIELDS, np.nan)
    out.update(n_pairs=n, lead="")
    notes = []
    if n:
        out.update(mean_a=a.mean(), mean_b=b.mean(), mean_diff=d.mean())
    if n < 2:
        out["note"] = f"{n} pair{'s' if n != 1 else ''}: the tests need at least 2"
        return out
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # degenerate cases are noted below instead
        if np.std(d) == 0:
            notes.append("the differences have zero variance: no paired t, CI or d_z")
        else:
            res = stats.ttest_rel(a, b)
            ci = res.confidence_interval(0.95)
            out.update(t=res.statistic, df=float(res.df), p=res.pvalue, ci_low=ci.low, ci_high=ci.high,
                       cohen_dz=d.mean() / d.std(ddof=1), bf10=jzs_bf10(float(res.statistic), n))
            if n >= 3:
                sw = stats.shapiro(d)
                out.update(shapiro_W=float(sw.statistic), shapiro_p=float(sw.pvalue))
            else:
                notes.append("fewer than 3 pairs: no Shapiro-Wilk test")
        nonzero = d[d != 0]
        if nonzero.size == 0:
            notes.append("all differences are zero: no Wilcoxon test")
        else:
            w = stats.wilcoxon(a, b, zero_method="wilcox")
            ranks = stats.rankdata(np.abs(nonzero))
            out.update(wilcoxon_W=w.statistic, wilcoxon_p=w.pvalue,
                       rank_biserial_r=(ranks[nonzero > 0].sum() - ranks[nonzero < 0].sum()) / ranks.sum())
        if np.std(a) == 0 and np.std(b) == 0:
            notes.append("both samples have zero variance: no Welch t")
        else:
            welch = stats.ttest_ind(a, b, equal_var=False)
            out.update(welch_t=welch.statistic, welch_df=welch.df, welch_p=welch.pvalue)
    out["lead"] = lead_test(out["shapiro_p"])
    out["p_lead"] = out["wilcoxon_p"] if out["lead"] == "wilcoxon" else out["p"]
    out["note"] = "; ".join(notes)
    return out


def lead_test(shapiro_p: float) -> str:
    """Which test's p decides (LEAD_RULE): "wilcoxon" where Shapiro-Wilk rejects normal differences, else "t"."""
    return "wilcoxon" if np.isfinite(shapiro_p) and shapiro_p < SHAPIRO_ALPHA else "t"


def compare(values: pd.DataFrame, subjects: list[str]) -> pd.DataFrame:
    """The comparisons table (COMPARISON_COLUMNS) over `subjects`; the lead tests' p Holm-adjusted over the
    paper's six tests (rows of PAPER_FAMILY)."""
    rows = []
    for name, a, b in COMPARISONS:
        for outcome, sign in OUTCOMES.items():
            v = values[(values["outcome"] == outcome) & values["subject"].isin(subjects)].set_index("subject")
            v = v.reindex(subjects)
            both = v[a].notna() & v[b].notna()
            excluded = [f"{s}: no {'/'.join(g for g in (a, b) if np.isnan(v.loc[s, g]))}"
                        for s in subjects if not both[s]]
            test = paired_test(v.loc[both, a], v.loc[both, b])
            family = "paper" if name in PAPER_FAMILY else "descriptive"
            if family != "paper":
                test["note"] = "; ".join(n for n in ("not a claim of the paper: outside the Holm family",
                                                     test["note"]) if n)
            rows.append({"comparison": name, "outcome": outcome, "better": "higher" if sign > 0 else "lower",
                         "a": a, "b": b, "family": family, "n_subjects": len(subjects), "n_excluded": len(excluded),
                         "excluded": "; ".join(excluded), **test})
    table = pd.DataFrame(rows)
    table["p_holm"] = np.nan
    paper = table["family"] == "paper"
    table.loc[paper, "p_holm"] = holm(table.loc[paper, "p_lead"].to_numpy(float))
    return table[list(COMPARISON_COLUMNS)]


def holm(p: np.ndarray) -> np.ndarray:
    """Holm-adjusted p-values of the finite entries (statsmodels); NaN stays NaN."""
    out = np.full(p.shape, np.nan)
    ok = np.isfinite(p)
    if ok.any():
        out[ok] = multipletests(p[ok], method="holm")[1]
    return out


def whole_numbers(frame: pd.DataFrame, columns) -> pd.DataFrame:
    """`columns` as whole numbers (int) with NaN kept, so that format_table writes 3, not 3.0, and blank."""
    frame = frame.copy()
    for c in columns:
        frame[c] = pd.Series([int(v) if np.isfinite(v) else np.nan for v in frame[c]], index=frame.index,
                             dtype=object)
    return frame


def format_table(frame: pd.DataFrame) -> str:
    """CSV text with floats as repr and NaN as an empty cell (same numbers, same bytes)."""
    def cell(v):
        if isinstance(v, (float, np.floating)):
            return repr(float(v)) if np.isfinite(v) else ""
        return str(v)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(frame.columns)
    for row in frame.itertuples(index=False):
        w.writerow([cell(v) for v in row])
    return buf.getvalue()
