"""What a reviewer asks for beside the paired tests (docs/method.md §6.3-6.5).

- `noninferiority`: one-sided non-inferiority t tests of the paper's "at least as good" / "comparable" claims,
  the margin a fixed share of what the reference achieves over the failed attempts (docs/method.md §6.3).
- `bootstrap`: BCa bootstrap CIs (scipy `bootstrap`) of every comparison's paired mean difference.
- `mixed_model`: a linear mixed model (statsmodels `mixedlm`) on the seed- and attempt-level rows of
  metrics.csv where the design allows one (random intercept and slope per subject, demo attempts a level of
  their own), marked not applicable with the reason where it does not. Identical copies (rows of one subject
  and source with the same success time and the same ergodic metric, e.g. seeds that gave the same run) are
  collapsed to one row and counted.
Degenerate input gives NaN and a note, never an exception.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
from scipy import stats

from .paired import COMPARISONS, GROUPS, OUTCOMES, holm

# the paper's "at least as good as" / "comparable to" claims: posonly vs the subjects' demos (§V.A), and posneg
# vs "expert task executions" (Fig. 4), the expert's demos
NONINFERIORITY_COMPARISONS = (("posonly_vs_demos", "posonly", "demos"), ("posneg_vs_expert", "posneg", "expert_demos"))
EXPERT_SUBJECT = "expert"
NONINFERIORITY_COLUMNS = ("comparison", "outcome", "better", "a", "b", "design", "n_pairs", "mean_a", "mean_b",
                          "mean_diff", "failures", "effect", "margin_share", "margin", "bound", "ci_low", "ci_high",
                          "t", "df", "p_t", "shapiro_p", "wilcoxon_p", "lead", "p", "p_holm", "alpha", "noninferior",
                          "share_needed", "note")
BOOTSTRAP_COLUMNS = ("comparison", "outcome", "a", "b", "n_pairs", "mean_diff", "ci_low", "ci_high", "se",
                     "confidence", "method", "resamples", "seed", "note")
MIXED_COLUMNS = ("comparison", "outcome", "a", "b", "term", "family", "model", "n_subjects", "n_obs", "n_collapsed",
                 "collapsed", "estimate", "se", "z", "p", "p_holm", "ci_low", "ci_high", "subject_var", "slope_var",
                 "attempt_var", "seed_var", "converged", "note")


def pairs(values: pd.DataFrame, subjects: list[str], outcome: str, a: str, b: str):
    """(subjects with both values, a values, b values) of one comparison, in `subjects` order."""
    v = values[values["outcome"] == outcome].set_index("subject").reindex(subjects)
    both = v[a].notna() & v[b].notna()
    kept = [s for s in subjects if both[s]]
    return kept, v.loc[kept, a].to_numpy(float), v.loc[kept, b].to_numpy(float)


def _comparison(name: str) -> tuple[str, str]:
    return next((a, b) for n, a, b in COMPARISONS if n == name)


# ------------------------------------------------------------------------------------- non-inferiority


def noninferiority_test(gain, margin: float, alpha: float = 0.05) -> dict:
    """One-sided test of H0: gain <= -margin against H1: gain > -margin (Schuirmann 1987's one side), gain = the
    per-subject advantage of a over b in the outcome's better direction: the t test of the mean, and the Wilcoxon
    signed-rank test of gain + margin; the lead test and its p by the rule of the paired tests (LEAD_RULE: the
    Wilcoxon leads where Shapiro-Wilk rejects normal gains). Also the one-sided (1 - alpha) lower confidence
    bound of mean(gain): non-inferiority by the t test at alpha is that bound above -margin."""
    from .paired import lead_test

    gain = np.asarray(gain, float)
    n = int(gain.size)
    out = {"t": np.nan, "df": np.nan, "p_t": np.nan, "shapiro_p": np.nan, "wilcoxon_p": np.nan, "lead": "",
           "p": np.nan, "lower_bound": np.nan, "note": ""}
    if n < 2 or np.std(gain) == 0 or not np.isfinite(margin) or margin <= 0:
        out["note"] = ("fewer than 2 pairs" if n < 2 else "the differences have zero variance" if np.std(gain) == 0
                       else "no margin: the reference is no better than the failed attempts")
        return out
    se = gain.std(ddof=1) / np.sqrt(n)
    t = (gain.mean() + margin) / se
    out.update(t=float(t), df=float(n - 1), p_t=float(stats.t.sf(t, n - 1)),
               lower_bound=float(gain.mean() - stats.t.isf(alpha, n - 1) * se))
    if n >= 3:
        out["shapiro_p"] = float(stats.shapiro(gain).pvalue)
    shifted = gain + margin
    if np.any(shifted != 0):
        out["wilcoxon_p"] = float(stats.wilcoxon(shifted[shifted != 0], alternative="greater").pvalue)
    out["lead"] = lead_test(out["shapiro_p"])
    out["p"] = out["wilcoxon_p"] if out["lead"] == "wilcoxon" else out["p_t"]
    return out


def _failures(values: pd.DataFrame, subjects: list[str], outcome: str) -> float:
    """The mean of the failed attempts (demo_neg: the negatives, unsuccessful by the selection rule) over subjects."""
    v = values[(values["outcome"] == outcome) & values["subject"].isin(subjects)]["demo_neg"].dropna()
    return float(v.mean()) if len(v) else np.nan


def noninferiority(values: pd.DataFrame, subjects: list[str], margin_share: float, alpha: float = 0.05) -> pd.DataFrame:
    """The non-inferiority table (NONINFERIORITY_COLUMNS) of the paper's "at least as good" / "comparable" claims.

    The margin is a share of what the reference b achieves over failure: delta = margin_share * |mean(b) -
    mean(failed attempts)|, the failed attempts being the subjects' negatives (demo_neg) over the same subjects;
    for success time they have none by the selection rule, so delta = margin_share * mean(b). posonly vs demos
    pairs subjects; posneg vs expert tests the subjects' posneg values against the mean of the expert's demos
    (a fixed reference: the expert's demos are the optimal controller's, their own spread is not in the test).
    Holm over the table's rows."""
    expert = values[values["subject"] == EXPERT_SUBJECT].set_index("outcome")
    rows = []
    for name, a, b in NONINFERIORITY_COMPARISONS:
        for outcome, sign in OUTCOMES.items():
            if b == "expert_demos":
                kept, va, _ = pairs(values, subjects, outcome, a, a)
                ref = float(expert.loc[outcome, "demos"]) if outcome in expert.index else np.nan
                vb = np.full(va.shape, ref)
                design = "one-sample against the mean of b"
            else:
                kept, va, vb = pairs(values, subjects, outcome, a, b)
                design = "paired"
            failures = _failures(values, kept, outcome)
            mean_b = float(vb.mean()) if vb.size else np.nan
            effect = sign * (mean_b - failures) if np.isfinite(failures) else np.nan
            margin = margin_share * effect if np.isfinite(effect) and effect > 0 else np.nan
            gain = sign * (va - vb)
            test = noninferiority_test(gain[np.isfinite(gain)], margin, alpha)
            if not np.isfinite(failures):
                test["note"] = "no failed attempts to scale the margin"
            d = va - vb
            ci = (np.nan, np.nan)
            if d.size >= 2 and np.std(d) > 0:
                half = stats.t.isf(alpha, d.size - 1) * d.std(ddof=1) / np.sqrt(d.size)
                ci = (float(d.mean() - half), float(d.mean() + half))
            lb = test.pop("lower_bound")
            rows.append({"comparison": name, "outcome": outcome, "better": "higher" if sign > 0 else "lower",
                         "a": a, "b": b, "design": design, "n_pairs": int(d.size),
                         "mean_a": float(va.mean()) if va.size else np.nan, "mean_b": mean_b,
                         "mean_diff": float(d.mean()) if d.size else np.nan, "failures": failures, "effect": effect,
                         "margin_share": margin_share, "margin": margin, "bound": -sign * margin,
                         "ci_low": ci[0], "ci_high": ci[1],
                         "share_needed": max(0.0, -lb) / effect if np.isfinite(lb) and effect > 0 else np.nan,
                         "alpha": alpha, **test})
    table = pd.DataFrame(rows)
    table["p_holm"] = holm(table["p"].to_numpy(float))
    table["noninferior"] = ["" if not np.isfinite(p) else "yes" if p < alpha else "no" for p in table["p_holm"]]
    return table[list(NONINFERIORITY_COLUMNS)]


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


# why a comparison gets no mixed model: the reconstruction is learned from the very attempts it is compared with
NOT_APPLICABLE = {
    "posonly": "not applicable: posonly is learned from the same 3 demo attempts it is compared with, so its seeds "
               "depend on those attempts (an attempt-level effect shared by both groups with an unknown loading), "
               "which a linear mixed model with independent levels does not represent; the paired test on subject "
               "means, which needs only independent subjects, is the analysis of this design",
    "posneg": "not applicable: posneg is learned from the same 3 demo attempts it is compared with (and 3 "
              "negatives), so its seeds depend on those attempts (an attempt-level effect shared by both groups with "
              "an unknown loading), which a linear mixed model with independent levels does not represent; the "
              "paired test on subject means, which needs only independent subjects, is the analysis of this design",
}
MODELS = {
    "seeds": "y ~ x + (1 + x | subject); residual: seed to seed",
    "attempts": "y ~ x + (1 + x | subject) + demo attempt (demo rows); residual: seed to seed",
}
# what the optimiser's warnings mean, in the table's words (never the raw messages)
FIT_PROBLEMS = (("converge", "the optimiser did not converge"),
                ("Hessian", "the Hessian is not positive definite (standard errors unreliable)"),
                ("singular", "a random-effect covariance is singular (a variance at its boundary, 0)"),
                ("boundary", "a variance is at its boundary (0)"))


def mixed_fit(frame: pd.DataFrame, attempts: bool) -> dict:
    """`y ~ x` with a random intercept and a random x effect per subject (REML, statsmodels mixedlm); with
    `attempts`, each demo attempt (rows with x = 0 and an `attempt` id) is a level of its own, so that demo
    attempts and reconstruction seeds have separate variances (demo rows: attempt_var + seed_var, seeds: seed_var).
    y is fitted in units of its standard deviation (the metric's 1e-3 scale stalls the optimiser) and scaled
    back. A fit that does not converge, or whose Hessian is not positive definite, gives its estimate but no
    inference (se, z, p, CI empty), and says why."""
    import statsmodels.formula.api as smf

    out = dict.fromkeys(("estimate", "se", "z", "p", "ci_low", "ci_high", "subject_var", "slope_var",
                         "attempt_var", "seed_var"), np.nan)
    out.update(converged="", note="")
    if frame["subject"].nunique() < 2 or frame["x"].nunique() < 2:
        out["note"] = "fewer than 2 subjects or only one group: no model"
        return out
    if np.std(frame["y"]) == 0:
        out["note"] = "the outcome has zero variance: no model"
        return out
    scale = float(np.std(frame["y"], ddof=1))
    frame = frame.assign(y=frame["y"] / scale)
    vc = {"attempt": "0 + C(attempt):demo"} if attempts else None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            res = smf.mixedlm("y ~ x", frame, groups=frame["subject"], re_formula="~x", vc_formula=vc).fit(reml=True)
        except (np.linalg.LinAlgError, ValueError) as exc:
            out["note"] = f"the model could not be fitted ({type(exc).__name__})"
            return out
    messages = " ".join(str(w.message) for w in caught)
    problems = [text for key, text in FIT_PROBLEMS if key.lower() in messages.lower()]
    if res.converged and FIT_PROBLEMS[0][1] in problems:   # a first optimiser failed, statsmodels' retry converged
        problems[problems.index(FIT_PROBLEMS[0][1])] = "converged on statsmodels' second optimiser"
    if not res.converged and FIT_PROBLEMS[0][1] not in problems:
        problems.insert(0, FIT_PROBLEMS[0][1])
    good = res.converged and FIT_PROBLEMS[1][1] not in problems
    variances = [float(res.cov_re.iloc[0, 0]), float(res.cov_re.iloc[1, 1]), float(res.scale), *map(float, res.vcomp)]
    if min(variances) < 1e-6 and not any("boundary" in p for p in problems):   # y in sd units: 1e-6 is nothing
        problems.append(FIT_PROBLEMS[3][1])
    out.update(estimate=scale * float(res.params["x"]), subject_var=scale**2 * float(res.cov_re.iloc[0, 0]),
               slope_var=scale**2 * float(res.cov_re.iloc[1, 1]), seed_var=scale**2 * float(res.scale),
               attempt_var=scale**2 * float(res.vcomp[0]) if attempts and len(res.vcomp) else np.nan,
               converged="yes" if good else "no")
    if good:
        ci = res.conf_int().loc["x"]
        out.update(se=scale * float(res.bse["x"]), z=float(res.tvalues["x"]), p=float(res.pvalues["x"]),
                   ci_low=scale * float(ci[0]), ci_high=scale * float(ci[1]))
    else:
        problems.append("no inference from this fit")
    out["note"] = "; ".join(dict.fromkeys(problems))
    return out


def mixed_model(metrics: pd.DataFrame, subjects: list[str]) -> pd.DataFrame:
    """The mixed-model table (MIXED_COLUMNS), a check of the paired tests on seed- and attempt-level rows.

    A comparison of a reconstruction with the demos it was learned from (posonly, posneg vs demos) is marked
    not applicable (NOT_APPLICABLE says why). posneg vs posonly: every seed of both, random intercept and slope
    per subject, seeds as the residual. negonly vs demos (not learned from the positive demos): every demo
    attempt and every seed, demo attempts a level of their own. x = 1 for a, 0 for b; the estimate is a - b.
    Holm over the fitted rows of the paper's family."""
    from .paired import PAPER_FAMILY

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
        attempts = b == "demos"
        for outcome in OUTCOMES:
            row = {"comparison": name, "outcome": outcome, "term": f"{a} - {b}", "a": a, "b": b,
                   "family": "paper" if name in PAPER_FAMILY else "descriptive",
                   "model": MODELS["attempts" if attempts else "seeds"], "n_subjects": int(data["subject"].nunique()),
                   "n_obs": len(data), "n_collapsed": sum(dropped.values()), "collapsed": collapsed}
            if attempts and a in NOT_APPLICABLE:
                rows.append({**row, "model": "", **dict.fromkeys(("estimate", "se", "z", "p", "ci_low", "ci_high",
                                                                  "subject_var", "slope_var", "attempt_var",
                                                                  "seed_var"), np.nan),
                             "converged": "", "note": NOT_APPLICABLE[a]})
                continue
            is_demo = (data["source"] == GROUPS["demos"]).to_numpy()
            frame = pd.DataFrame({"subject": data["subject"].to_numpy(), "y": data[outcome].to_numpy(float),
                                  "x": data["source"].map(sources).to_numpy(float),
                                  "attempt": np.where(is_demo, data["subject"].to_numpy() + "/"
                                                      + data["item"].astype(str).to_numpy(), "seed"),
                                  "demo": is_demo.astype(float)})
            rows.append({**row, **mixed_fit(frame, attempts)})
    table = pd.DataFrame(rows)
    table["p_holm"] = np.nan
    paper = table["family"] == "paper"
    table.loc[paper, "p_holm"] = holm(table.loc[paper, "p"].to_numpy(float))
    return table[list(MIXED_COLUMNS)]
