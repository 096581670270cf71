"""What a reviewer asks for beside the paired tests (docs/method.md §6.3-6.5).

- `equivalence`: TOST (statsmodels `ttost_paired`) of the "comparable" claims: is the paired mean
  difference a - b inside +-margin, the margin a share of the mean of b (the demos) in the same subjects.
- `bootstrap`: BCa bootstrap CIs (scipy `bootstrap`) of every comparison's paired mean difference.
- `mixed_model`: a linear mixed model (statsmodels `mixedlm`) on the seed- and attempt-level rows of
  metrics.csv, `y ~ a-or-b` with a random intercept per subject, a robustness check of the paired t on
  per-subject means. Identical copies (rows of one subject and source with the same success time and the
  same ergodic metric, e.g. seeds that gave the same run) are collapsed to one row and counted.
Degenerate input gives NaN and a note, never an exception.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from scipy import stats

from .paired import COMPARISONS, GROUPS, OUTCOMES, holm

EQUIVALENCE_COMPARISONS = ("posonly_vs_demos",)   # the paper's "comparable to" claims on the same subjects
EQUIVALENCE_COLUMNS = ("comparison", "outcome", "a", "b", "n_pairs", "mean_a", "mean_b", "mean_diff",
                       "margin_share", "margin_low", "margin_high", "ci90_low", "ci90_high", "df",
                       "t_lower", "p_lower", "t_upper", "p_upper", "p_tost", "alpha", "equivalent", "note")
BOOTSTRAP_COLUMNS = ("comparison", "outcome", "a", "b", "n_pairs", "mean_diff", "ci_low", "ci_high", "se",
                     "confidence", "method", "resamples", "seed", "note")
MIXED_COLUMNS = ("comparison", "outcome", "a", "b", "term", "random_effects", "n_subjects", "n_obs", "n_collapsed",
                 "collapsed", "estimate", "se", "z", "p", "p_holm", "ci_low", "ci_high", "subject_var", "slope_var",
                 "residual_var", "converged", "note")
RANDOM_EFFECTS = {"intercept": "~1", "intercept + slope": "~x"}   # per subject


def pairs(values: pd.DataFrame, subjects: list[str], outcome: str, a: str, b: str):
    """(subjects with both values, a values, b values) of one comparison, in `subjects` order."""
    v = values[values["outcome"] == outcome].set_index("subject").reindex(subjects)
    both = v[a].notna() & v[b].notna()
    kept = [s for s in subjects if both[s]]
    return kept, v.loc[kept, a].to_numpy(float), v.loc[kept, b].to_numpy(float)


def _comparison(name: str) -> tuple[str, str]:
    return next((a, b) for n, a, b in COMPARISONS if n == name)


# --------------------------------------------------------------------------------------------- TOST


def tost(a, b, low: float, high: float, alpha: float = 0.05) -> dict:
    """Paired TOST of low < mean(a - b) < high (statsmodels ttost_paired) and the (1 - 2 alpha) CI."""
    from statsmodels.stats.weightstats import ttost_paired

    a, b = np.asarray(a, float), np.asarray(b, float)
    d = a - b
    out = dict.fromkeys(("ci90_low", "ci90_high", "df", "t_lower", "p_lower", "t_upper", "p_upper", "p_tost"),
                        np.nan)
    out.update(n_pairs=int(d.size), mean_a=np.nan, mean_b=np.nan, mean_diff=np.nan, equivalent="", note="")
    if d.size:
        out.update(mean_a=a.mean(), mean_b=b.mean(), mean_diff=d.mean())
    if d.size < 2 or np.std(d) == 0 or not np.isfinite(low) or not np.isfinite(high) or low >= high:
        out["note"] = ("fewer than 2 pairs" if d.size < 2 else "the differences have zero variance"
                       if np.std(d) == 0 else "no margin (the mean of b is zero or missing)")
        return out
    p, (t1, p1, df1), (t2, p2, _) = ttost_paired(a, b, low, high)
    ci = stats.ttest_rel(a, b).confidence_interval(1 - 2 * alpha)
    out.update(ci90_low=ci.low, ci90_high=ci.high, df=float(df1), t_lower=float(t1), p_lower=float(p1),
               t_upper=float(t2), p_upper=float(p2), p_tost=float(p), equivalent="yes" if p < alpha else "no")
    return out


def equivalence(values: pd.DataFrame, subjects: list[str], margin_share: float, alpha: float = 0.05) -> pd.DataFrame:
    """The equivalence table (EQUIVALENCE_COLUMNS): TOST with margin +-margin_share * |mean(b)|."""
    rows = []
    for name in EQUIVALENCE_COMPARISONS:
        a, b = _comparison(name)
        for outcome in OUTCOMES:
            _, va, vb = pairs(values, subjects, outcome, a, b)
            m = margin_share * abs(vb.mean()) if vb.size else np.nan
            m = m if m > 0 else np.nan
            rows.append({"comparison": name, "outcome": outcome, "a": a, "b": b, "margin_share": margin_share,
                         "margin_low": -m, "margin_high": m, "alpha": alpha, **tost(va, vb, -m, m, alpha)})
    return pd.DataFrame(rows)[list(EQUIVALENCE_COLUMNS)]


# ----------------------------------------------------------------------------------------- bootstrap


def bca_interval(d, confidence: float, resamples: int, rng: np.random.Generator) -> tuple[float, float, float, str]:
    """(low, high, bootstrap standard error, note) of the BCa interval of mean(d) (scipy bootstrap)."""
    d = np.asarray(d, float)
    if d.size < 3:
        return np.nan, np.nan, np.nan, f"{d.size} pairs: the bootstrap needs at least 3"
    if np.std(d) == 0:
        return np.nan, np.nan, np.nan, "the differences have zero variance: no bootstrap interval"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = stats.bootstrap((d,), np.mean, n_resamples=resamples, confidence_level=confidence,
                              method="BCa", vectorized=True, rng=rng)
    note = "; ".join(sorted({str(w.message).split(".")[0] for w in caught}))
    return float(res.confidence_interval.low), float(res.confidence_interval.high), float(res.standard_error), note


def bootstrap(values: pd.DataFrame, subjects: list[str], confidence: float, resamples: int, seed: int) -> pd.DataFrame:
    """BCa CIs of every comparison's paired mean difference (BOOTSTRAP_COLUMNS); row i draws from the
    generator seeded with [seed, i], so each row is reproducible on its own."""
    rows = []
    for name, a, b in COMPARISONS:
        for outcome in OUTCOMES:
            _, va, vb = pairs(values, subjects, outcome, a, b)
            d = va - vb
            low, high, se, note = bca_interval(d, confidence, resamples, np.random.default_rng([seed, len(rows)]))
            rows.append({"comparison": name, "outcome": outcome, "a": a, "b": b, "n_pairs": int(d.size),
                         "mean_diff": d.mean() if d.size else np.nan, "ci_low": low, "ci_high": high, "se": se,
                         "confidence": confidence, "method": "BCa", "resamples": resamples, "seed": seed,
                         "note": note})
    return pd.DataFrame(rows)[list(BOOTSTRAP_COLUMNS)]


# -------------------------------------------------------------------------------------- mixed model


def collapse_copies(rows: pd.DataFrame) -> tuple[pd.DataFrame, dict[tuple[str, str], int]]:
    """Rows with duplicates removed: within a (subject, source), rows with the same success time and ergodic
    metric are one run counted once. Returns the kept rows and {(subject, source): rows dropped}."""
    key = ["subject", "source", *OUTCOMES]
    dup = rows.duplicated(subset=key, keep="first")
    dropped = rows[dup].groupby(["subject", "source"], sort=False).size()
    return rows[~dup], {k: int(v) for k, v in dropped.items()}


def mixed_fit(frame: pd.DataFrame, random_effects: str = "intercept") -> dict:
    """`y ~ x` with a random intercept (and with "intercept + slope" a random x effect) per subject (REML,
    statsmodels mixedlm): the effect of x. y is fitted in units of its standard deviation (the metric's
    1e-3 scale stalls the optimiser) and scaled back."""
    import statsmodels.formula.api as smf

    out = dict.fromkeys(("estimate", "se", "z", "p", "ci_low", "ci_high", "subject_var", "slope_var",
                         "residual_var"), np.nan)
    out.update(converged="", note="")
    if frame["subject"].nunique() < 2 or frame["x"].nunique() < 2:
        out["note"] = "fewer than 2 subjects or only one group: no model"
        return out
    if np.std(frame["y"]) == 0:
        out["note"] = "the outcome has zero variance: no model"
        return out
    scale = float(np.std(frame["y"], ddof=1))
    frame = frame.assign(y=frame["y"] / scale)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            res = smf.mixedlm("y ~ x", frame, groups=frame["subject"],
                              re_formula=RANDOM_EFFECTS[random_effects]).fit(reml=True)
        except (np.linalg.LinAlgError, ValueError) as exc:
            out["note"] = f"the model could not be fitted ({exc})"
            return out
    ci = res.conf_int().loc["x"]
    out.update(estimate=scale * float(res.params["x"]), se=scale * float(res.bse["x"]), z=float(res.tvalues["x"]),
               p=float(res.pvalues["x"]), ci_low=scale * float(ci[0]), ci_high=scale * float(ci[1]),
               subject_var=scale**2 * float(res.cov_re.iloc[0, 0]), residual_var=scale**2 * float(res.scale),
               slope_var=scale**2 * float(res.cov_re.iloc[1, 1]) if res.cov_re.shape[0] > 1 else np.nan,
               converged="yes" if res.converged else "no")
    out["note"] = "; ".join(sorted({str(w.message).split("\n")[0].rstrip(".") for w in caught}))
    return out


def mixed_model(metrics: pd.DataFrame, subjects: list[str]) -> pd.DataFrame:
    """The mixed-model table (MIXED_COLUMNS): per comparison and outcome, the model with a random intercept
    per subject and the one with a random intercept and slope; Holm over the rows of each.

    Rows: every demo attempt (source demo_pos) and every reconstruction seed of the subjects that have
    both groups; x = 1 for a, 0 for b; the estimate is the model's a - b."""
    rows = []
    for name, a, b in COMPARISONS:
        sources = {GROUPS[a]: 1.0, GROUPS[b]: 0.0}
        data = metrics[metrics["subject"].isin(subjects) & metrics["source"].isin(sources)]
        both = data.groupby("subject")["source"].nunique()
        data = data[data["subject"].isin(both[both == 2].index)]
        data, dropped = collapse_copies(data)
        collapsed = "; ".join(f"{s} {src}: {n} identical cop{'y' if n == 1 else 'ies'} counted once"
                              for (s, src), n in sorted(dropped.items(), key=lambda kv: (subjects.index(kv[0][0]),
                                                                                        kv[0][1])))
        for outcome in OUTCOMES:
            frame = pd.DataFrame({"subject": data["subject"].to_numpy(), "y": data[outcome].to_numpy(float),
                                  "x": data["source"].map(sources).to_numpy(float)})
            for random_effects in RANDOM_EFFECTS:
                rows.append({"comparison": name, "outcome": outcome, "term": f"{a} - {b}", "a": a, "b": b,
                             "random_effects": random_effects, "n_subjects": int(frame["subject"].nunique()),
                             "n_obs": len(frame), "n_collapsed": sum(dropped.values()), "collapsed": collapsed,
                             **mixed_fit(frame, random_effects)})
    table = pd.DataFrame(rows)
    table["p_holm"] = np.nan
    for random_effects in RANDOM_EFFECTS:
        family = table["random_effects"] == random_effects
        table.loc[family, "p_holm"] = holm(table.loc[family, "p"].to_numpy(float))
    return table[list(MIXED_COLUMNS)]
