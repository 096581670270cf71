"""Learning across sets (docs/method.md §6.6): does success improve from set to set, so that the last set is
the best and the first the worst, as the selection rule assumes (positives from set 3, negatives from set 1)?

`attempt_table` gives every attempt's success time in the study's success set; `learning` reports per set
the share of successful attempts (success time > 0), the mean success time and how many subjects have it as
their best and as their worst set (by mean success time), then every later-vs-earlier contrast from two
GEE models with subject clusters and exchangeable working correlation (statsmodels): logistic for success
(odds ratio) and Gaussian for success time (difference in s), Holm over all the contrasts.
"""

from __future__ import annotations

import warnings
from itertools import combinations

import numpy as np
import pandas as pd

from .paired import holm, whole_numbers

ATTEMPT_COLUMNS = ("subject", "set", "attempt", "label", "success_time_s", "duration_s")
LEARNING_COLUMNS = ("term", "outcome", "model", "unit", "estimate", "se", "ci_low", "ci_high", "z", "p", "p_holm",
                    "n_obs", "n_subjects", "n_best", "n_worst", "note")
MODELS = {"success": ("GEE logistic (exchangeable; subject clusters)", "odds ratio"),
          "success_time_s": ("GEE Gaussian (exchangeable; subject clusters)", "s")}


def attempt_table(study, subjects: list[str]) -> pd.DataFrame:
    """ATTEMPT_COLUMNS for every attempt of `subjects` (success judged by the study's protocol)."""
    from ..study.select import subject_attempts

    rows = [(s, a.set, a.attempt, a.label, a.success_time_s, a.duration_s)
            for s in subjects for a, _ in subject_attempts(study, s)]
    return pd.DataFrame(rows, columns=list(ATTEMPT_COLUMNS))


def learning(attempts: pd.DataFrame) -> pd.DataFrame:
    """LEARNING_COLUMNS: per-set rows (`set<i>`), then `set<j>_vs_set<i>` contrasts (j > i) of both models."""
    data = attempts[attempts["label"].fillna("") == ""].copy()
    data["success"] = (data["success_time_s"] > 0).astype(float)
    sets = sorted(int(s) for s in data["set"].unique())
    n_subjects = int(data["subject"].nunique())
    by_subject = data.groupby(["subject", "set"])["success_time_s"].mean().unstack("set")
    complete = by_subject.dropna()
    best = complete.idxmax(axis=1)[complete.nunique(axis=1) > 1] if len(sets) > 1 else pd.Series(dtype=float)
    worst = complete.idxmin(axis=1)[complete.nunique(axis=1) > 1] if len(sets) > 1 else pd.Series(dtype=float)
    rows = []
    for s in sets:
        one = data[data["set"] == s]
        common = {"term": f"set{s}", "model": "observed", "se": np.nan, "ci_low": np.nan, "ci_high": np.nan,
                  "z": np.nan, "p": np.nan, "n_obs": len(one), "n_subjects": int(one["subject"].nunique()),
                  "n_best": int((best == s).sum()), "n_worst": int((worst == s).sum()), "note": ""}
        rows.append({**common, "outcome": "success", "unit": "share", "estimate": float(one["success"].mean())})
        rows.append({**common, "outcome": "success_time_s", "unit": "s",
                     "estimate": float(one["success_time_s"].mean())})
    contrasts = [(j, i) for i, j in combinations(sets, 2)]
    for outcome in MODELS:
        rows += _gee_contrasts(data, outcome, sets, contrasts, n_subjects)
    table = pd.DataFrame(rows)
    table["p_holm"] = holm(table["p"].to_numpy(float))
    return whole_numbers(table[list(LEARNING_COLUMNS)], ("n_best", "n_worst"))


def _gee_contrasts(data: pd.DataFrame, outcome: str, sets: list[int], contrasts, n_subjects: int) -> list[dict]:
    import statsmodels.api as sm
    import statsmodels.formula.api as smf

    model, unit = MODELS[outcome]
    base = {"outcome": outcome, "model": model, "unit": unit, "n_obs": len(data), "n_subjects": n_subjects,
            "n_best": np.nan, "n_worst": np.nan}
    empty = dict.fromkeys(("estimate", "se", "ci_low", "ci_high", "z", "p"), np.nan)
    if not contrasts:
        return []
    note = ""
    if n_subjects < 2:
        note = "fewer than 2 subjects: no model"
    elif data[outcome].nunique() < 2:
        note = f"{outcome} is the same in every attempt: no model"
    if note:
        return [{**base, **empty, "term": f"set{j}_vs_set{i}", "note": note} for j, i in contrasts]
    family = sm.families.Binomial() if outcome == "success" else sm.families.Gaussian()
    frame = data.sort_values(["subject", "set", "attempt"]).reset_index(drop=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = smf.gee(f"{outcome} ~ C(set)", "subject", frame, family=family,
                      cov_struct=sm.cov_struct.Exchangeable()).fit()
    note = "; ".join(sorted({str(w.message).split("\n")[0].rstrip(".") for w in caught}))
    names = list(res.params.index)
    rows = []
    for j, i in contrasts:
        L = np.zeros(len(names))
        for s, sign in ((j, 1.0), (i, -1.0)):
            if s != sets[0]:
                L[names.index(f"C(set)[T.{s}]")] = sign
        t = res.t_test(L)
        est, se = float(np.squeeze(t.effect)), float(np.squeeze(t.sd))
        low, high = (float(v) for v in np.squeeze(t.conf_int()))
        if outcome == "success":
            est, low, high = np.exp(est), np.exp(low), np.exp(high)   # log odds ratio -> odds ratio
        rows.append({**base, "term": f"set{j}_vs_set{i}", "estimate": est, "se": se, "ci_low": low, "ci_high": high,
                     "z": float(np.squeeze(t.tvalue)), "p": float(np.squeeze(t.pvalue)), "note": note})
    return rows
