"""The study's statistics (ergimit/stats/) against independent computations on known data: the paired tests,
the per-subject values and excluded subjects, degenerate input (NaN and a note, never an exception or a
warning); the lead-test rule, BF10, non-inferiority, BCa bootstrap, the mixed model (not applicable where the design
rules it out, identical copies collapsed), learning across sets, power;
the commands and the tables' documentation."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from scipy import stats
from statsmodels.stats.multitest import multipletests

from ergimit.stats import COMPARISON_COLUMNS, COMPARISONS, compare, holm, paired_test, subject_values

from ergimit.fileio import format_table

A = np.array([5.1, 7.3, 2.2, 9.8, 4.4, 6.0, 3.3, 8.1, 5.5, 7.7])
B = np.array([3.0, 6.9, 2.5, 7.1, 2.0, 5.2, 3.1, 5.0, 4.9, 6.0])


def test_paired_test_matches_scipy():
    r = paired_test(A, B)
    d = A - B
    t = stats.ttest_rel(A, B)
    assert r["n_pairs"] == 10 and r["df"] == 9
    assert r["t"] == pytest.approx(t.statistic) and r["p"] == pytest.approx(t.pvalue)
    assert r["mean_diff"] == pytest.approx(d.mean())
    half = stats.t.ppf(0.975, 9) * d.std(ddof=1) / np.sqrt(10)
    assert (r["ci_low"], r["ci_high"]) == pytest.approx((d.mean() - half, d.mean() + half))
    assert r["cohen_dz"] == pytest.approx(d.mean() / d.std(ddof=1))
    w = stats.wilcoxon(A, B)
    assert r["wilcoxon_W"] == w.statistic and r["wilcoxon_p"] == pytest.approx(w.pvalue)
    welch = stats.ttest_ind(A, B, equal_var=False)
    assert r["welch_t"] == pytest.approx(welch.statistic) and r["welch_p"] == pytest.approx(welch.pvalue)
    assert r["welch_df"] == pytest.approx(welch.df) and 9 < r["welch_df"] < 18
    assert r["note"] == ""


def test_rank_biserial_r_by_hand():
    # differences 1, -2, 3, 4: ranks 1, 2, 3, 4; R+ = 8, R- = 2; r = (8 - 2) / 10
    r = paired_test([1.0, 0.0, 3.0, 4.0], [0.0, 2.0, 0.0, 0.0])
    assert r["rank_biserial_r"] == pytest.approx(0.6)
    assert r["wilcoxon_W"] == 2.0        # two-sided: min(R+, R-)
    # all improvements: r = 1; zero differences are dropped (Wilcoxon's own zero_method)
    assert paired_test([2.0, 3.0, 1.0], [1.0, 1.0, 1.0])["rank_biserial_r"] == 1.0


def test_the_papers_printed_figures_fit_no_single_statistic():
    """docs/method.md §6.2: Welch t = 9.07 with df ~ 29 fits p = 5.7e-10, but t = 0.24 gives p >= 0.81 for any df
    (the printed p is 0.06), and F = 0.68 as an F(1, df) gives p >= 0.41 (printed 0.002)."""
    assert 2 * stats.t.sf(9.07, 29) == pytest.approx(5.7e-10, rel=0.3)
    for df in (1, 5, 23, 29, 1000, 1e6):
        assert 2 * stats.t.sf(0.24, df) > 0.8 and stats.f.sf(0.68, 1, df) > 0.4


def test_shapiro_decides_which_test_leads():
    from ergimit.stats.paired import SHAPIRO_ALPHA, lead_test

    normal = paired_test(A, B)
    assert normal["shapiro_p"] == pytest.approx(stats.shapiro(A - B).pvalue) and normal["shapiro_p"] > SHAPIRO_ALPHA
    assert normal["lead"] == "t" and normal["p_lead"] == normal["p"]
    skewed = np.r_[np.zeros(12), 0.1, 0.2, 9.0, 12.0]          # mostly zero, two large: not normal
    r = paired_test(skewed + 1.0, np.ones_like(skewed) + np.linspace(0, 0.01, skewed.size))
    assert r["shapiro_p"] < SHAPIRO_ALPHA and r["lead"] == "wilcoxon" and r["p_lead"] == r["wilcoxon_p"]
    assert lead_test(np.nan) == "t" and lead_test(0.049) == "wilcoxon" and lead_test(0.05) == "t"
    two = paired_test([1.0, 2.0], [0.0, 0.5])                   # 2 pairs: no Shapiro-Wilk, the t leads
    assert np.isnan(two["shapiro_p"]) and two["lead"] == "t" and "no Shapiro-Wilk" in two["note"]


def test_bf10_of_the_paired_t():
    from ergimit.stats.bayes import jzs_bf10

    r = paired_test(A, B)
    assert r["bf10"] == pytest.approx(jzs_bf10(r["t"], 10)) and r["bf10"] > 1


@pytest.mark.parametrize("a, b, note", [
    ([1.0], [2.0], "1 pair"),
    ([], [], "0 pairs"),
    ([1.0, 2.0, 3.0], [0.0, 1.0, 2.0], "zero variance"),
    ([1.0, 1.0, 1.0], [1.0, 1.0, 1.0], "all differences are zero"),
])
def test_degenerate_input_gives_nan_and_a_note(a, b, note):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = paired_test(a, b)
    assert note in r["note"]
    assert np.isnan(r["t"]) and np.isnan(r["p"]) and np.isnan(r["cohen_dz"]) and np.isnan(r["ci_low"])
    assert r["n_pairs"] == len(a)


def test_holm_matches_statsmodels_and_keeps_nan():
    p = np.array([0.01, np.nan, 0.04, 0.03, 0.5])
    out = holm(p)
    assert np.isnan(out[1])
    assert out[[0, 2, 3, 4]] == pytest.approx(multipletests(p[[0, 2, 3, 4]], method="holm")[1])
    assert np.isnan(holm(np.array([np.nan, np.nan]))).all()


def metrics_frame(rng, subjects):
    """Synthetic metrics.csv rows: 3 positive demos, 3 negative, 2 seeds of each definition a subject."""
    rows = []
    for i, s in enumerate(subjects):
        for k in range(3):
            rows += [(s, "demo_pos", f"s3a{k + 1}", 5.0 + i + k, 0.004), (s, "demo_neg", f"s1a{k + 1}", 0.0, 0.006)]
        for source, base in (("posonly", 6.0), ("negonly", 1.0), ("posneg", 12.0)):
            for seed in (0, 1):
                rows.append((s, source, str(seed), base + i + rng.normal(0, 1), 0.003 - 0.001 * (source == "posneg")
                             + rng.normal(0, 1e-4)))
    return pd.DataFrame(rows, columns=["subject", "source", "item", "success_time_s", "ergodic_metric"])


def test_subject_values_are_means_over_demos_and_seeds():
    m = metrics_frame(np.random.default_rng(1), ["S01", "S02"])
    v = subject_values(m, ["S01", "S02"]).set_index(["subject", "outcome"])
    assert v.loc[("S01", "success_time_s"), "demos"] == pytest.approx(6.0)   # mean of 5, 6, 7
    seeds = m[(m.subject == "S02") & (m.source == "posneg")]["success_time_s"]
    assert v.loc[("S02", "success_time_s"), "posneg"] == pytest.approx(seeds.mean())
    assert np.isnan(v.loc[("S01", "success_time_s"), "expert"])


def test_compare_counts_excluded_subjects_and_adjusts_the_family():
    subjects = [f"S{i:02d}" for i in range(1, 9)]
    m = metrics_frame(np.random.default_rng(2), subjects)
    m = m[~((m.subject == "S03") & (m.source.isin(["negonly", "posneg"])))]     # S03: no negatives
    table = compare(subject_values(m, subjects), subjects)
    assert list(table.columns) == list(COMPARISON_COLUMNS)
    assert len(table) == 2 * len(COMPARISONS)
    rows = table.set_index(["comparison", "outcome"])
    posneg = rows.loc[("posneg_vs_demos", "success_time_s")]
    assert posneg["n_pairs"] == 7 and posneg["n_excluded"] == 1 and posneg["excluded"] == "S03: no posneg"
    assert rows.loc[("posneg_vs_posonly", "ergodic_metric"), "excluded"] == "S03: no posneg"
    assert rows.loc[("posonly_vs_demos", "success_time_s"), "n_excluded"] == 0
    assert posneg["mean_diff"] > 0 and posneg["p"] < 0.05
    # the Holm family is the paper's six tests, on the lead test's p; negonly vs demos stays outside it
    paper = table[table.family == "paper"]
    assert len(paper) == 6 and set(paper.comparison) == {"posonly_vs_demos", "posneg_vs_demos", "posneg_vs_posonly"}
    assert paper["p_holm"].to_numpy() == pytest.approx(multipletests(paper["p_lead"], method="holm")[1])
    negonly = table[table.comparison == "negonly_vs_demos"]
    assert (negonly.family == "descriptive").all() and negonly["p_holm"].isna().all()
    assert negonly["note"].str.contains("not a claim of the paper").all()


def test_format_table_writes_repr_floats_and_blank_nan():
    frame = pd.DataFrame({"name": ["a, b", "c"], "x": [0.1, np.nan], "n": [1, 2]})
    assert format_table(frame) == 'name,x,n\n"a, b",0.1,1\nc,,2\n'


# --------------------------------------------------------------------------- beside the paper's tests

def test_noninferiority_test_is_the_one_sided_scipy_t_and_wilcoxon():
    from ergimit.stats.robustness import noninferiority_test

    gain = A - B
    r = noninferiority_test(gain, margin=0.5, alpha=0.05)
    assert r["p_t"] == pytest.approx(stats.ttest_1samp(gain + 0.5, 0.0, alternative="greater").pvalue)
    assert r["wilcoxon_p"] == pytest.approx(stats.wilcoxon(gain + 0.5, alternative="greater").pvalue)
    assert r["lead"] == "t" and r["p"] == r["p_t"] and r["df"] == 9
    # non-inferior at 5 % by the t test <=> the one-sided 95 % lower bound above -margin
    for margin in (0.05, 0.2, 0.5, 1.0):
        t = noninferiority_test(gain, margin)
        assert (t["p_t"] < 0.05) == (t["lower_bound"] > -margin)
    assert "fewer than 2" in noninferiority_test([1.0], 1.0)["note"]
    assert "no margin" in noninferiority_test(gain, float("nan"))["note"]


def test_noninferiority_margin_is_a_share_of_the_references_advantage_over_failure():
    from ergimit.stats.robustness import NONINFERIORITY_COLUMNS, noninferiority

    subjects = [f"S{i:02d}" for i in range(1, 13)]
    m = metrics_frame(np.random.default_rng(4), subjects)
    expert = pd.DataFrame([("expert", "demo_pos", f"a{k}", 27.0 + k, 0.0005) for k in range(3)]
                          + [("expert", "expert", "0", 25.0, 0.0006)], columns=m.columns)
    values = subject_values(pd.concat([m, expert]), subjects + ["expert"])
    table = noninferiority(values, subjects, margin_share=0.25)
    assert list(table.columns) == list(NONINFERIORITY_COLUMNS) and len(table) == 4
    rows = table.set_index(["comparison", "outcome"])
    v = values[values.subject.isin(subjects)].set_index(["outcome", "subject"])
    st = rows.loc[("posonly_vs_demos", "success_time_s")]
    assert st["failures"] == 0.0 and st["margin"] == pytest.approx(0.25 * v.loc["success_time_s", "demos"].mean())
    assert st["bound"] == -st["margin"] and st["n_pairs"] == 12 and st["design"] == "paired"
    em = rows.loc[("posonly_vs_demos", "ergodic_metric")]      # lower is better: the failures' metric is higher
    assert em["effect"] == pytest.approx(0.006 - 0.004) and em["margin"] == pytest.approx(0.25 * 0.002)
    assert em["bound"] == pytest.approx(+0.0005)
    ex = rows.loc[("posneg_vs_expert", "success_time_s")]       # against the mean of the expert's demos
    assert ex["mean_b"] == pytest.approx(28.0) and ex["design"].startswith("one-sample")
    assert ex["mean_diff"] == pytest.approx(v.loc["success_time_s", "posneg"].mean() - 28.0)
    assert ex["noninferior"] == "no" and ex["p"] > 0.5         # posneg ~ 17.5 s: far below the expert
    assert table["p_holm"].to_numpy() == pytest.approx(multipletests(table["p"], method="holm")[1])
    assert (table["noninferior"] == np.where(table["p_holm"] < 0.05, "yes", "no")).all()


def bca_by_hand(x, confidence, resamples, rng):
    """Efron's BCa interval of the mean, written out with numpy (an independent check of scipy's)."""
    n = x.size
    boot = x[rng.integers(0, n, size=(resamples, n))].mean(axis=1)
    z0 = stats.norm.ppf((boot < x.mean()).mean())
    jack = np.array([np.delete(x, i).mean() for i in range(n)])
    u = jack.mean() - jack
    acc = (u**3).sum() / (6 * (u**2).sum() ** 1.5)
    ends = []
    for q in ((1 - confidence) / 2, (1 + confidence) / 2):
        z = stats.norm.ppf(q)
        ends.append(np.quantile(boot, stats.norm.cdf(z0 + (z0 + z) / (1 - acc * (z0 + z)))))
    return ends


def test_bca_interval_agrees_with_efrons_formula_and_is_reproducible():
    from ergimit.stats.robustness import bca_interval

    x = np.random.default_rng(5).exponential(2.0, size=40)      # skewed: BCa differs from percentile
    low, high, se, note = bca_interval(x, 0.95, 20000, np.random.default_rng(0))
    ref = bca_by_hand(x, 0.95, 20000, np.random.default_rng(1))
    width = high - low
    assert low == pytest.approx(ref[0], abs=0.05 * width) and high == pytest.approx(ref[1], abs=0.05 * width)
    assert se == pytest.approx(x.std(ddof=1) / np.sqrt(x.size), rel=0.1) and note == ""
    assert bca_interval(x, 0.95, 20000, np.random.default_rng(0))[:2] == (low, high)
    assert "zero variance" in bca_interval(np.ones(5), 0.95, 1000, np.random.default_rng(0))[3]


def test_bootstrap_table_rows_are_seeded_per_row():
    from ergimit.stats.robustness import bootstrap

    subjects = [f"S{i:02d}" for i in range(1, 11)]
    values = subject_values(metrics_frame(np.random.default_rng(6), subjects), subjects)
    a = bootstrap(values, subjects, 0.95, 2000, seed=7)
    assert len(a) == 2 * len(COMPARISONS) and (a["method"] == "BCa").all()
    assert format_table(a) == format_table(bootstrap(values, subjects, 0.95, 2000, seed=7))
    assert not a["ci_low"].equals(bootstrap(values, subjects, 0.95, 2000, seed=8)["ci_low"])
    assert ((a["ci_low"] < a["mean_diff"]) & (a["mean_diff"] < a["ci_high"])).all()


def long_metrics(rng, subjects, copies=()):
    """metrics.csv rows with a subject effect, 3 demos and 3 seeds per definition; subjects in `copies` get
    three identical posonly seeds (one run written three times)."""
    rows = []
    for i, s in enumerate(subjects):
        u = rng.normal(0, 2)
        for k in range(3):
            rows.append((s, "demo_pos", f"s3a{k + 1}", 5 + u + rng.normal(0, 1),
                         0.004 + 1e-4 * u + rng.normal(0, 2e-4)))
        for source, base in (("posonly", 6.0), ("negonly", 1.0), ("posneg", 12.0)):
            run = (base + u + rng.normal(0, 1), 0.003 + 1e-4 * u + rng.normal(0, 2e-4))
            for seed in range(3):
                st, em = run if (s in copies and source == "posonly") else (base + u + rng.normal(0, 1),
                                                                           0.003 + 1e-4 * u + rng.normal(0, 2e-4))
                rows.append((s, source, str(seed), st, em))
    return pd.DataFrame(rows, columns=["subject", "source", "item", "success_time_s", "ergodic_metric"])


def test_mixed_model_is_not_applicable_to_a_reconstruction_against_its_own_demos():
    from ergimit.stats.robustness import MIXED_COLUMNS, mixed_model

    subjects = [f"S{i:02d}" for i in range(1, 16)]
    m = long_metrics(np.random.default_rng(8), subjects)
    table = mixed_model(m, subjects)
    assert list(table.columns) == list(MIXED_COLUMNS) and len(table) == 2 * len(COMPARISONS)
    rows = table.set_index(["comparison", "outcome"])
    for c in ("posonly_vs_demos", "posneg_vs_demos"):
        for o in ("success_time_s", "ergodic_metric"):
            r = rows.loc[(c, o)]
            assert r["note"].startswith("not applicable: ") and "learned from the same 3 demo attempts" in r["note"]
            assert np.isnan(r["estimate"]) and np.isnan(r["p"]) and r["converged"] == ""
    # the fitted rows carry no raw optimiser messages, and converged is yes only with a usable fit
    fitted = table[table["model"] != ""]
    assert set(fitted.comparison) == {"posneg_vs_posonly", "negonly_vs_demos"}
    for r in fitted.itertuples(index=False):
        assert "Check mle_retvals" not in r.note and "Retrying" not in r.note
        assert (r.converged == "yes") == np.isfinite(r.p)


def test_mixed_model_on_balanced_seeds_has_the_paired_t_estimate_and_standard_error():
    """posneg vs posonly, balanced, with the effect varying between subjects: the random-slope model's estimate
    is the paired mean difference and its SE that of the paired t on subject means (REML = ANOVA estimates)."""
    from ergimit.stats.robustness import mixed_model

    rng = np.random.default_rng(14)
    subjects = [f"S{i:02d}" for i in range(1, 21)]
    rows = []
    for s in subjects:
        u, v = rng.normal(0, 2), rng.normal(0, 1.5)      # subject level, subject's own effect
        rows += [(s, "demo_pos", f"s3a{k}", 5 + u + rng.normal(0, 1.0), 0.004 + rng.normal(0, 1e-4)) for k in range(3)]
        rows += [(s, "posonly", str(k), 6 + u + rng.normal(0, 0.3), 0.003 + rng.normal(0, 1e-4)) for k in range(3)]
        rows += [(s, "posneg", str(k), 9 + u + v + rng.normal(0, 0.3), 0.002 + rng.normal(0, 1e-4)) for k in range(3)]
        rows += [(s, "negonly", str(k), 2 + u + v + rng.normal(0, 0.3), 0.005 + rng.normal(0, 1e-4)) for k in range(3)]
    m = pd.DataFrame(rows, columns=["subject", "source", "item", "success_time_s", "ergodic_metric"])
    table = mixed_model(m, subjects).set_index(["comparison", "outcome"])
    values = subject_values(m, subjects).query("outcome == 'success_time_s'")
    d = (values["posneg"] - values["posonly"]).to_numpy()
    r = table.loc[("posneg_vs_posonly", "success_time_s")]
    assert r["converged"] == "yes" and r["estimate"] == pytest.approx(d.mean(), rel=1e-5)
    assert r["se"] == pytest.approx(d.std(ddof=1) / np.sqrt(d.size), rel=1e-3) and r["slope_var"] > 1.0
    assert r["seed_var"] == pytest.approx(2 * 0.3**2, rel=0.5) and np.isnan(r["attempt_var"])
    # negonly vs demos: demo attempts a level of their own, so their spread (1.0) is apart from the seeds' (0.3)
    n = table.loc[("negonly_vs_demos", "success_time_s")]
    dn = (values["negonly"] - values["demos"]).to_numpy()
    assert n["estimate"] == pytest.approx(dn.mean(), rel=1e-4)
    assert n["attempt_var"] == pytest.approx(1.0, rel=0.6) and n["seed_var"] < 0.3
    fitted = table[table["family"] == "paper"].dropna(subset=["p"])
    assert fitted["p_holm"].to_numpy() == pytest.approx(multipletests(fitted["p"], method="holm")[1])


def test_mixed_model_counts_identical_seeds_once():
    from ergimit.stats.robustness import collapse_copies, mixed_model

    subjects = [f"S{i:02d}" for i in range(1, 13)]
    m = long_metrics(np.random.default_rng(9), subjects, copies={"S02", "S05"})
    kept, dropped = collapse_copies(m)
    assert dropped == {("S02", "posonly"): 2, ("S05", "posonly"): 2} and len(kept) == len(m) - 4
    rows = mixed_model(m, subjects).set_index(["comparison", "outcome"])
    row = rows.loc[("posneg_vs_posonly", "success_time_s")]
    assert row["n_obs"] == 12 * 6 - 4 and row["n_collapsed"] == 4
    assert row["collapsed"] == ("S02 posonly: 2 identical copies counted once; "
                                "S05 posonly: 2 identical copies counted once")
    assert rows.loc[("negonly_vs_demos", "success_time_s"), "n_collapsed"] == 0
    # the same fit as on the data with the copies removed by hand
    by_hand = m.drop(m[(m.subject.isin(["S02", "S05"])) & (m.source == "posonly") & (m["item"] != "0")].index)
    ref = mixed_model(by_hand, subjects).set_index(["comparison", "outcome"])
    assert row["estimate"] == pytest.approx(ref.loc[("posneg_vs_posonly", "success_time_s"), "estimate"])


def attempts_frame(rng, subjects, rates=(0.3, 0.5, 0.7)):
    rows = []
    for s in subjects:
        for st, rate in enumerate(rates, start=1):
            for a in range(1, 21):
                ok = rng.random() < rate
                rows.append((s, st, a, "", float(rng.exponential(2 * st)) if ok else 0.0, 29.98))
    return pd.DataFrame(rows, columns=["subject", "set", "attempt", "label", "success_time_s", "duration_s"])


def test_learning_contrasts_match_the_pooled_shares_of_a_balanced_study():
    from ergimit.stats.learning import LEARNING_COLUMNS, learning

    subjects = [f"S{i:02d}" for i in range(1, 13)]
    att = attempts_frame(np.random.default_rng(10), subjects)
    table = learning(att)
    assert list(table.columns) == list(LEARNING_COLUMNS)
    rows = table.set_index(["term", "outcome"])
    share = att.assign(ok=att.success_time_s > 0).groupby("set")["ok"].mean()
    mean = att.groupby("set")["success_time_s"].mean()
    assert rows.loc[("set3", "success"), "estimate"] == pytest.approx(share[3])
    odds = share / (1 - share)
    # every subject has the same attempts per set: the GEE's estimates are the pooled marginal figures
    assert rows.loc[("set3_vs_set1", "success"), "estimate"] == pytest.approx(odds[3] / odds[1], rel=1e-5)
    assert rows.loc[("set3_vs_set2", "success"), "estimate"] == pytest.approx(odds[3] / odds[2], rel=1e-5)
    assert rows.loc[("set2_vs_set1", "success_time_s"), "estimate"] == pytest.approx(mean[2] - mean[1], rel=1e-6)
    per = att.groupby(["subject", "set"])["success_time_s"].mean().unstack()
    assert rows.loc[("set3", "success"), "n_best"] == int((per.idxmax(axis=1) == 3).sum())
    assert rows.loc[("set1", "success"), "n_worst"] == int((per.idxmin(axis=1) == 1).sum())
    assert rows.loc[("set3_vs_set1", "success"), "p"] < 0.01
    contrasts = table[table.model != "observed"]
    assert contrasts["p_holm"].to_numpy() == pytest.approx(multipletests(contrasts["p"], method="holm")[1])


def test_learning_with_one_subject_gives_notes_not_a_crash():
    from ergimit.stats.learning import learning

    table = learning(attempts_frame(np.random.default_rng(11), ["S01"]))
    contrasts = table[table.model != "observed"]
    assert contrasts["p"].isna().all() and (contrasts["note"] == "fewer than 2 subjects: no model").all()


def power_by_scipy(dz, n, alpha):
    """Two-sided paired-t power from the noncentral t (scipy), independent of statsmodels."""
    c = stats.t.isf(alpha / 2, n - 1)
    return stats.nct.sf(c, n - 1, dz * np.sqrt(n)) + stats.nct.cdf(-c, n - 1, dz * np.sqrt(n))


def test_power_table_against_the_noncentral_t():
    from ergimit.stats.power import POWER_COLUMNS, power_table

    subjects = [f"S{i:02d}" for i in range(1, 25)]
    comparisons = compare(subject_values(long_metrics(np.random.default_rng(12), subjects), subjects), subjects)
    comparisons["cohen_dz"] = [0.45, 0.2, 0.8, -0.6, 1.5, -1.1, 2.5, 3.5]   # the range the noncentral t is exact in
    table = power_table(comparisons, 24, alpha=0.05, power=0.8)
    assert list(table.columns) == list(POWER_COLUMNS) and table.loc[0, "comparison"] == "design"
    design = table.iloc[0]
    assert design["m"] == 6 and design["alpha_holm"] == pytest.approx(0.05 / 6)   # the paper's six tests
    assert power_by_scipy(design["min_dz_holm"], 24, 0.05 / 6) == pytest.approx(0.8, abs=1e-4)
    assert power_by_scipy(design["min_dz_unadjusted"], 24, 0.05) == pytest.approx(0.8, abs=1e-4)
    for _, row in table.iloc[1:].iterrows():
        for col, alpha in (("n_needed_holm", 0.05 / 6), ("n_needed_unadjusted", 0.05)):
            n = row[col]
            assert isinstance(n, int) and n >= 2
            assert power_by_scipy(abs(row["cohen_dz"]), n, alpha) >= 0.8 - 1e-9
            if n > 2:
                assert power_by_scipy(abs(row["cohen_dz"]), n - 1, alpha) < 0.8
    assert table.iloc[1]["n_needed_unadjusted"] == 41    # |d_z| = 0.45 at 5 %, two-sided, 80 %
    comparisons["cohen_dz"] = [6.0, -9.5, 12.7, 0.0, np.nan, 1e-3, 4.5, 5.5]   # where statsmodels' solver fails
    big = power_table(comparisons, 24, alpha=0.05, power=0.8).iloc[1:]
    def upper(dz, n, alpha):   # the right-sign tail alone (the other is below 1e-12 for these effects)
        return stats.nct.sf(stats.t.isf(alpha / 2, n - 1), n - 1, abs(dz) * np.sqrt(n))

    for dz, n_holm, n_raw in zip([6.0, -9.5, 12.7, 4.5, 5.5], *(big[c].iloc[[0, 1, 2, 6, 7]]
                                                                for c in ("n_needed_holm", "n_needed_unadjusted"))):
        for n, alpha in ((n_holm, 0.05 / 6), (n_raw, 0.05)):
            assert upper(dz, n, alpha) >= 0.8 and (n == 2 or upper(dz, n - 1, alpha) < 0.8), (dz, n, alpha)
    assert big["n_needed_holm"].iloc[0] == 4   # statsmodels' own solver says 2.88 here
    assert big["n_needed_holm"].iloc[3:6].isna().all() and "d_z = 0" in big["note"].iloc[3]
    assert "more than 100000" in big["note"].iloc[5]


# --------------------------------------------------------------------------- commands and documentation

def run_ergimit(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "ergimit", *map(str, args)], capture_output=True, text=True)


def test_stats_review_writes_three_deterministic_tables_and_refuses_a_bad_level(tmp_path):
    import json

    from ergimit.study.results import write_metrics

    subjects = [f"S{i:02d}" for i in range(1, 9)]
    m = long_metrics(np.random.default_rng(13), subjects, copies={"S03"})
    write_metrics(tmp_path / "metrics.csv", list(m.itertuples(index=False, name=None)))
    (tmp_path / "study.json").write_text(json.dumps({"subjects": subjects}))
    names = ("bootstrap", "mixed_model", "power")

    def review(out, *extra):
        outs = [x for n in names for x in (f"--out-{n.split('_')[0]}", out / f"{n}.csv")]
        return run_ergimit("stats-review", tmp_path / "metrics.csv", "--validated", tmp_path / "study.json",
                           "--resamples", 500, *outs, *extra)

    first, second = tmp_path / "a", tmp_path / "b"
    for out in (first, second):
        out.mkdir()
        r = review(out)
        assert r.returncode == 0, r.stderr
    for n in names:
        assert (first / f"{n}.csv").read_bytes() == (second / f"{n}.csv").read_bytes()
    mixed = pd.read_csv(first / "mixed_model.csv")
    assert mixed.loc[mixed.comparison == "posneg_vs_posonly", "n_collapsed"].eq(2).all() and len(mixed) == 8
    power = pd.read_csv(first / "power.csv")
    assert (power["m"] == 6).all()                      # the Holm family: the paper's six tests
    bad = tmp_path / "bad"
    bad.mkdir()
    r = review(bad, "--alpha", "1.5")
    assert r.returncode == 2
    assert r.stderr.strip() == "ergimit stats-review: error: --alpha must be between 0 and 1 (exclusive), got 1.5."
    assert not list(bad.iterdir())


def test_stats_writes_the_claims_tables_and_refuses_a_bad_margin(tmp_path):
    import json

    from ergimit.study.results import write_metrics

    subjects = [f"S{i:02d}" for i in range(1, 9)]
    m = long_metrics(np.random.default_rng(13), subjects)
    write_metrics(tmp_path / "metrics.csv", list(m.itertuples(index=False, name=None)))
    (tmp_path / "study.json").write_text(json.dumps({"subjects": subjects}))
    outs = ["--out-comparisons", tmp_path / "c.csv", "--out-subjects", tmp_path / "s.csv",
            "--out-noninferiority", tmp_path / "n.csv"]
    r = run_ergimit("stats", tmp_path / "metrics.csv", "--validated", tmp_path / "study.json", *outs)
    assert r.returncode == 0, r.stderr
    ni = pd.read_csv(tmp_path / "n.csv")
    assert list(ni.comparison) == ["posonly_vs_demos"] * 2 + ["posneg_vs_expert"] * 2
    assert ni.loc[ni.comparison == "posneg_vs_expert", "note"].notna().all()   # no expert in this study
    bad = tmp_path / "bad"
    bad.mkdir()
    r = run_ergimit("stats", tmp_path / "metrics.csv", "--validated", tmp_path / "study.json", "--margin", "1.5",
                    *[bad / o.name if hasattr(o, "name") else o for o in outs])
    assert r.returncode == 2 and "--margin must be between 0 and 1 (exclusive), got 1.5." in r.stderr
    assert not list(bad.iterdir())


def test_stats_learning_on_the_example_study(tmp_path):
    import json
    from pathlib import Path

    study = Path(__file__).resolve().parents[1] / "data" / "raw" / "example-real-operator"
    (tmp_path / "study.json").write_text(json.dumps({"subjects": ["R01"]}))
    r = run_ergimit("stats-learning", study, "--validated", tmp_path / "study.json",
                    "--out-attempts", tmp_path / "attempts.csv", "--out-learning", tmp_path / "learning.csv")
    assert r.returncode == 0, r.stderr
    attempts = pd.read_csv(tmp_path / "attempts.csv")
    assert set(attempts["subject"]) == {"R01"} and (attempts["success_time_s"] >= 0).all()
    learning_table = pd.read_csv(tmp_path / "learning.csv")
    sets = sorted(attempts["set"].unique())          # the example study holds one set of one operator
    expected = {f"set{k}" for k in sets} | {f"set{b}_vs_set{a}" for a, b in zip(sets, sets[1:])}
    assert set(learning_table["term"]) >= expected and len(sets) >= 1
    (tmp_path / "other.json").write_text(json.dumps({"subjects": ["R01", "R02"]}))
    r = run_ergimit("stats-learning", study, "--validated", tmp_path / "other.json",
                    "--out-attempts", tmp_path / "x.csv", "--out-learning", tmp_path / "y.csv")
    assert r.returncode == 2 and "no subject 'R02'" in r.stderr and not (tmp_path / "x.csv").exists()


def test_table_docs_cover_every_column_and_docs_method_lists_them():
    from pathlib import Path

    from ergimit.stats import COMPARISON_COLUMNS, VALUE_COLUMNS
    from ergimit.stats.baselines import BASELINE_COLUMNS
    from ergimit.stats.learning import ATTEMPT_COLUMNS, LEARNING_COLUMNS
    from ergimit.stats.power import POWER_COLUMNS
    from ergimit.arm.summary import ARM_TEST_COLUMNS
    from ergimit.stats.robustness import BOOTSTRAP_COLUMNS, MIXED_COLUMNS, NONINFERIORITY_COLUMNS
    from ergimit.stats.runs import DENSITY_COLUMNS, RUN_COLUMNS
    from ergimit.stats_docs import table_docs

    docs = table_docs()
    expected = {"comparisons": COMPARISON_COLUMNS, "subjects": VALUE_COLUMNS, "noninferiority": NONINFERIORITY_COLUMNS,
                "runs": RUN_COLUMNS, "densities": DENSITY_COLUMNS, "arm_tests": ARM_TEST_COLUMNS,
                "bootstrap": BOOTSTRAP_COLUMNS, "mixed_model": MIXED_COLUMNS, "learning": LEARNING_COLUMNS,
                "power": POWER_COLUMNS, "attempts": ATTEMPT_COLUMNS, "baselines": BASELINE_COLUMNS}
    assert set(docs) == set(expected)
    method = (Path(__file__).resolve().parents[1] / "docs" / "method.md").read_text()
    for name, (title, caption, columns) in docs.items():
        assert list(columns) == list(expected[name]), name
        assert title and len(caption) > 80 and all(columns.values())
        section = method.split(f"\n### `{name}.csv`", 1)[1].split("\n#", 1)[0]
        for column in columns:
            assert f"`{column}`" in section, (name, column)
