"""The study's statistics (ergimit/stats.py) against scipy/statsmodels on known data, the per-subject values,
the excluded-subject count, and degenerate input (NaN and a note, never an exception or a warning)."""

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
    """method.md §5: a paired t of 9.07 with df 23 gives p ~ 5e-9; Welch (df ~ 29) gives the printed 5.7e-10."""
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
