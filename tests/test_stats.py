"""The study's statistics (ergimit/stats/) against independent computations on known data: the paired tests,
the per-subject values and excluded subjects, degenerate input (NaN and a note, never an exception or a
warning); TOST, BCa bootstrap, the mixed model with identical copies collapsed, learning across sets, power;
the commands and the tables' documentation."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from scipy import stats
from statsmodels.stats.multitest import multipletests

from ergimit.stats import COMPARISON_COLUMNS, COMPARISONS, compare, format_table, holm, paired_test, subject_values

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


def test_paper_figures_read_as_welch_not_paired():
    """docs/method.md §6.2: a paired t of 9.07 with df 23 gives p ~ 5e-9; Welch (df ~ 29) gives the printed 5.7e-10."""
    assert 2 * stats.t.sf(9.07, 23) == pytest.approx(5e-9, rel=0.2)
    assert 2 * stats.t.sf(9.07, 29) < 1e-9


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
    assert table["p_holm"].to_numpy() == pytest.approx(multipletests(table["p"], method="holm")[1])


def test_format_table_writes_repr_floats_and_blank_nan():
    frame = pd.DataFrame({"name": ["a, b", "c"], "x": [0.1, np.nan], "n": [1, 2]})
    assert format_table(frame) == 'name,x,n\n"a, b",0.1,1\nc,,2\n'


# --------------------------------------------------------------------------- beside the paper's tests

def test_tost_is_the_larger_of_two_one_sided_scipy_tests():
    from ergimit.stats.robustness import tost

    d = A - B
    low, high = -0.5, 2.0
    r = tost(A, B, low, high, alpha=0.05)
    p_lower = stats.ttest_1samp(d - low, 0.0, alternative="greater").pvalue
    p_upper = stats.ttest_1samp(d - high, 0.0, alternative="less").pvalue
    assert r["p_lower"] == pytest.approx(p_lower) and r["p_upper"] == pytest.approx(p_upper)
    assert r["p_tost"] == pytest.approx(max(p_lower, p_upper))
    half = stats.t.ppf(0.95, 9) * d.std(ddof=1) / np.sqrt(10)
    assert (r["ci90_low"], r["ci90_high"]) == pytest.approx((d.mean() - half, d.mean() + half))
    # the 90 % CI inside the margin <=> equivalent at 5 %
    assert (r["equivalent"] == "yes") == (low < r["ci90_low"] and r["ci90_high"] < high)
    assert tost(A, B, -0.1, 0.1)["equivalent"] == "no"
    assert np.isnan(tost([1.0], [2.0], -1, 1)["p_tost"])


def test_equivalence_margin_is_a_share_of_the_demos_mean():
    from ergimit.stats.robustness import equivalence

    subjects = [f"S{i:02d}" for i in range(1, 13)]
    values = subject_values(metrics_frame(np.random.default_rng(4), subjects), subjects)
    table = equivalence(values, subjects, margin_share=0.25).set_index("outcome")
    demos = values[values.outcome == "success_time_s"]["demos"].mean()
    row = table.loc["success_time_s"]
    assert row["margin_high"] == pytest.approx(0.25 * demos) and row["margin_low"] == pytest.approx(-0.25 * demos)
    assert row["comparison"] == "posonly_vs_demos" and row["n_pairs"] == 12
    d = (values[values.outcome == "success_time_s"]["posonly"] - values[values.outcome == "success_time_s"]["demos"])
    assert row["mean_diff"] == pytest.approx(d.mean())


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


def test_mixed_model_on_balanced_data_estimates_the_paired_mean_difference():
    import statsmodels.formula.api as smf

    from ergimit.stats.robustness import MIXED_COLUMNS, mixed_model

    subjects = [f"S{i:02d}" for i in range(1, 16)]
    m = long_metrics(np.random.default_rng(8), subjects)
    table = mixed_model(m, subjects)
    assert list(table.columns) == list(MIXED_COLUMNS) and len(table) == 4 * len(COMPARISONS)
    values = subject_values(m, subjects)
    paired = compare(values, subjects).set_index(["comparison", "outcome"])
    rows = table.set_index(["comparison", "outcome", "random_effects"])
    for c, o in paired.index:     # balanced: the GLS estimate is the difference of the group means
        for random_effects in ("intercept", "intercept + slope"):
            assert rows.loc[(c, o, random_effects), "estimate"] == pytest.approx(paired.loc[(c, o), "mean_diff"],
                                                                                 rel=1e-5, abs=1e-12)
    assert (table["n_collapsed"] == 0).all() and (table["n_obs"] == 90).all()
    # the Wald test against statsmodels fitted directly
    d = m[m.source.isin(["posneg", "demo_pos"])].assign(x=lambda f: (f.source == "posneg").astype(float))
    ref = smf.mixedlm("success_time_s ~ x", d, groups=d["subject"]).fit(reml=True)
    row = rows.loc[("posneg_vs_demos", "success_time_s", "intercept")]
    assert row["se"] == pytest.approx(ref.bse["x"], rel=1e-3) and row["p"] == pytest.approx(ref.pvalues["x"], rel=1e-2)
    assert row["subject_var"] == pytest.approx(float(ref.cov_re.iloc[0, 0]), rel=1e-3) and np.isnan(row["slope_var"])
    family = table[table.random_effects == "intercept"]
    assert family["p_holm"].to_numpy() == pytest.approx(multipletests(family["p"], method="holm")[1])


def test_mixed_model_with_a_random_slope_has_the_paired_t_standard_error():
    """Balanced, with the effect varying between subjects: the random-slope model's SE is that of the paired
    t on subject means (REML = ANOVA estimates), the intercept-only model's is smaller (it ignores that spread)."""
    from ergimit.stats.robustness import mixed_model

    rng = np.random.default_rng(14)
    subjects = [f"S{i:02d}" for i in range(1, 21)]
    rows = []
    for s in subjects:
        u, v = rng.normal(0, 2), rng.normal(0, 1.5)      # subject level, subject's own effect
        rows += [(s, "demo_pos", f"s3a{k}", 5 + u + rng.normal(0, 0.3), 0.004) for k in range(3)]
        rows += [(s, "posonly", str(k), 6 + u + v + rng.normal(0, 0.3), 0.003) for k in range(3)]
    m = pd.DataFrame(rows, columns=["subject", "source", "item", "success_time_s", "ergodic_metric"])
    table = mixed_model(m, subjects).set_index(["comparison", "outcome", "random_effects"])
    values = subject_values(m, subjects).query("outcome == 'success_time_s'")
    d = (values["posonly"] - values["demos"]).to_numpy()
    paired_se = d.std(ddof=1) / np.sqrt(d.size)
    slope = table.loc[("posonly_vs_demos", "success_time_s", "intercept + slope")]
    assert slope["se"] == pytest.approx(paired_se, rel=1e-3) and slope["slope_var"] > 1.0
    assert table.loc[("posonly_vs_demos", "success_time_s", "intercept"), "se"] < 0.8 * paired_se


def test_mixed_model_counts_identical_seeds_once():
    from ergimit.stats.robustness import collapse_copies, mixed_model

    subjects = [f"S{i:02d}" for i in range(1, 13)]
    m = long_metrics(np.random.default_rng(9), subjects, copies={"S02", "S05"})
    kept, dropped = collapse_copies(m)
    assert dropped == {("S02", "posonly"): 2, ("S05", "posonly"): 2} and len(kept) == len(m) - 4
    rows = mixed_model(m, subjects).set_index(["comparison", "outcome", "random_effects"])
    row = rows.loc[("posonly_vs_demos", "success_time_s", "intercept")]
    assert row["n_obs"] == 12 * 6 - 4 and row["n_collapsed"] == 4
    assert row["collapsed"] == ("S02 posonly: 2 identical copies counted once; "
                                "S05 posonly: 2 identical copies counted once")
    assert rows.loc[("posneg_vs_demos", "success_time_s", "intercept"), "n_collapsed"] == 0
    # the same fit as on the data with the copies removed by hand
    by_hand = m.drop(m[(m.subject.isin(["S02", "S05"])) & (m.source == "posonly") & (m["item"] != "0")].index)
    ref = mixed_model(by_hand, subjects).set_index(["comparison", "outcome", "random_effects"])
    assert row["estimate"] == pytest.approx(ref.loc[("posonly_vs_demos", "success_time_s", "intercept"), "estimate"])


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
    assert design["m"] == 8 and design["alpha_holm"] == pytest.approx(0.05 / 8)
    assert power_by_scipy(design["min_dz_holm"], 24, 0.05 / 8) == pytest.approx(0.8, abs=1e-4)
    assert power_by_scipy(design["min_dz_unadjusted"], 24, 0.05) == pytest.approx(0.8, abs=1e-4)
    for _, row in table.iloc[1:].iterrows():
        for col, alpha in (("n_needed_holm", 0.05 / 8), ("n_needed_unadjusted", 0.05)):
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
        for n, alpha in ((n_holm, 0.05 / 8), (n_raw, 0.05)):
            assert upper(dz, n, alpha) >= 0.8 and (n == 2 or upper(dz, n - 1, alpha) < 0.8), (dz, n, alpha)
    assert big["n_needed_holm"].iloc[0] == 4   # statsmodels' own solver says 2.88 here
    assert big["n_needed_holm"].iloc[3:6].isna().all() and "d_z = 0" in big["note"].iloc[3]
    assert "more than 100000" in big["note"].iloc[5]


# --------------------------------------------------------------------------- commands and documentation

def run_ergimit(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "ergimit", *map(str, args)], capture_output=True, text=True)


def test_stats_review_writes_four_deterministic_tables_and_refuses_a_bad_margin(tmp_path):
    import json

    from ergimit.study.results import write_metrics

    subjects = [f"S{i:02d}" for i in range(1, 9)]
    m = long_metrics(np.random.default_rng(13), subjects, copies={"S03"})
    write_metrics(tmp_path / "metrics.csv", list(m.itertuples(index=False, name=None)))
    (tmp_path / "study.json").write_text(json.dumps({"subjects": subjects}))
    names = ("equivalence", "bootstrap", "mixed_model", "power")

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
    assert mixed.loc[mixed.comparison == "posonly_vs_demos", "n_collapsed"].eq(2).all() and len(mixed) == 16
    bad = tmp_path / "bad"
    bad.mkdir()
    r = review(bad, "--margin", "1.5")
    assert r.returncode == 2
    assert r.stderr.strip() == "ergimit stats-review: error: --margin must be between 0 and 1 (exclusive), got 1.5."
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
    from ergimit.stats.robustness import BOOTSTRAP_COLUMNS, EQUIVALENCE_COLUMNS, MIXED_COLUMNS
    from ergimit.stats_docs import table_docs

    docs = table_docs()
    expected = {"comparisons": COMPARISON_COLUMNS, "subjects": VALUE_COLUMNS, "equivalence": EQUIVALENCE_COLUMNS,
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
