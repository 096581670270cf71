"""The verdict rules of results/summary.md on constructed inputs: each rule's reproduce / partly / does not
reproduce / borderline / not testable; the JZS Bayes factor against published values; the held-inversion and
density numbers behind negonly's verdict and cause; the cleaning claims tested run against run."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from ergimit.reports.summary import (HELD, PAPER_CLAIMS, direction_verdict, expert_verdict, negonly_cause,
                                     negonly_verdict, noninferiority_verdict, robust, summary_markdown)
from ergimit.stats.bayes import jzs_bf10

CLAIMS = {(c.comparison, c.outcome, c.kind): c for c in PAPER_CLAIMS}
POSNEG_TIME = CLAIMS[("posneg_vs_demos", "success_time_s", "direction")]          # paper p = 5.7e-10
POSONLY_TIME = CLAIMS[("posonly_vs_demos", "success_time_s", "direction")]        # paper p = 0.06
POSONLY_METRIC_NI = CLAIMS[("posonly_vs_demos", "ergodic_metric", "noninferiority")]
EXPERT_TIME_NI = CLAIMS[("posneg_vs_expert", "success_time_s", "noninferiority")]


def row(**kw):
    base = {"p_holm": 0.2, "mean_diff": 2.0, "lead": "t", "note": "", "n_pairs": 24}
    return pd.Series({**base, **kw})


# ------------------------------------------------------------------------------------------- BF10

@pytest.mark.parametrize("t, n, df, expected", [
    (3.5, 20, None, 17.185),        # pingouin's documented example 2: paired, t = 3.5, n = 20
    (3.5, 10, 38, 26.743),          # example 1: two independent samples of 20 (N = 20 * 20 / 40, df = 38)
    (-3.5, 20, None, 17.185),       # two-sided: the sign of t does not matter
])
def test_bf10_against_pingouins_documented_values(t, n, df, expected):
    """pingouin.bayesfactor_ttest's examples use r = 0.707 (ours defaults to sqrt(2) / 2 = 0.70711, BayesFactor's)."""
    assert jzs_bf10(t, n, df, r=0.707) == pytest.approx(expected, abs=5e-4)
    assert jzs_bf10(t, n, df) == pytest.approx(expected, rel=1e-4)


def test_bf10_behaves_as_a_bayes_factor():
    assert jzs_bf10(0.0, 24) < 1 / 3                       # t = 0 on 24 pairs: evidence for no effect
    assert jzs_bf10(0.0, 100) < jzs_bf10(0.0, 24)          # more of it with more pairs
    assert jzs_bf10(9.07, 24) > 1e5 and np.isfinite(jzs_bf10(40.0, 24))   # a large t does not overflow
    assert jzs_bf10(2.0, 24, r=1.0) < jzs_bf10(2.0, 24, r=0.5)            # a wider prior penalises a small effect
    assert np.isnan(jzs_bf10(np.nan, 24)) and np.isnan(jzs_bf10(1.0, 1))


# ------------------------------------------------------------------------------------ direction

def test_direction_verdicts():
    assert direction_verdict(POSNEG_TIME, row(p_holm=0.01)).word == "reproduces"
    partly = direction_verdict(POSNEG_TIME, row(p_holm=0.2))
    assert partly.word == "partly" and "not significant" in partly.why
    worse = direction_verdict(POSNEG_TIME, row(p_holm=0.01, mean_diff=-1.0))
    assert worse.word == "does not reproduce" and worse.why == "demos better, significantly"
    assert direction_verdict(POSNEG_TIME, row(p_holm=0.5, mean_diff=-1.0)).why == "demos better, not significantly"
    none = direction_verdict(POSNEG_TIME, row(p_holm=np.nan, note="1 pair: the tests need at least 2"))
    assert none.word == "not testable" and "1 pair" in none.why
    # the paper's own p was 0.06: the direction alone reproduces it, a reversed direction does not
    assert direction_verdict(POSONLY_TIME, row(p_holm=0.4)).word == "reproduces"
    assert direction_verdict(POSONLY_TIME, row(p_holm=0.4, mean_diff=-0.43)).word == "does not reproduce"
    # lower is better for the metric: a negative difference favours a
    metric = CLAIMS[("posneg_vs_demos", "ergodic_metric", "direction")]
    assert direction_verdict(metric, row(p_holm=0.01, mean_diff=-1e-3)).word == "reproduces"
    wilcoxon = direction_verdict(metric, row(p_holm=0.01, mean_diff=-1e-3, lead="wilcoxon"))
    assert "Wilcoxon Holm p = 0.01" in wilcoxon.numbers


# ------------------------------------------------------------------------------ non-inferiority

def ni_row(**kw):
    base = {"p_holm": 0.01, "mean_diff": -0.2, "margin": 1.0, "bound": -1.0, "note": "", "n_pairs": 24}
    return pd.Series({**base, **kw})


def test_noninferiority_verdicts():
    assert noninferiority_verdict(EXPERT_TIME_NI, ni_row()).word == "reproduces"
    within = noninferiority_verdict(EXPERT_TIME_NI, ni_row(p_holm=0.3))
    assert within.word == "partly" and "within the margin" in within.why
    beyond = noninferiority_verdict(EXPERT_TIME_NI, ni_row(p_holm=0.99, mean_diff=-9.4))
    assert beyond.word == "does not reproduce" and "more than the margin" in beyond.why
    none = noninferiority_verdict(EXPERT_TIME_NI, ni_row(p_holm=np.nan, note="no failed attempts to scale the margin"))
    assert none.word == "not testable" and "no failed attempts" in none.why
    # lower is better: a metric difference of +0.8 margins is worse, but within the margin
    metric = {"margin": 1e-3, "bound": 1e-3}
    assert noninferiority_verdict(POSONLY_METRIC_NI, ni_row(p_holm=0.2, mean_diff=8e-4, **metric)).word == "partly"
    assert noninferiority_verdict(POSONLY_METRIC_NI, ni_row(p_holm=0.9, mean_diff=2e-3, **metric)).word == \
        "does not reproduce"


def test_a_verdict_that_changes_on_the_replicate_is_borderline_with_both_numbers():
    main = direction_verdict(POSONLY_TIME, row(p_holm=0.031, mean_diff=-0.52))
    rep = direction_verdict(POSONLY_TIME, row(p_holm=0.076, mean_diff=0.43))
    v = robust(main, rep)
    assert v.word == "borderline"
    assert "does not reproduce (demos better, significantly) in the study, mean posonly − demos -0.52" in v.why
    assert "reproduces (posonly better" in v.why and "0.43" in v.why and "Holm p = 0.076" in v.why
    assert robust(main, direction_verdict(POSONLY_TIME, row(p_holm=0.2, mean_diff=-0.1))) == main
    assert robust(main, None) == main


# ------------------------------------------------------------------------- held inversions

def runs_frame(stays: dict[tuple[str, str], list[float]], duration=30.0, fast=0.0):
    rows = []
    for (subject, definition), longest in stays.items():
        for seed, x in enumerate(longest):
            rows.append({"subject": subject, "definition": definition, "seed": seed, "duration_s": duration,
                         "first_entry_s": 2.0 if x > 0 else np.nan, "longest_stay_s": x, "time_inside_s": x,
                         "final_stay_s": 0.0, "fast_share": fast, "edge_share": fast / 3,
                         "median_abs_theta_dot": 1.0})
    return pd.DataFrame(rows)


def test_negonly_rule_asks_for_a_held_inversion():
    held = runs_frame({("S01", "negonly"): [0.2, 10.5, 0.0], ("S02", "negonly"): [0.0, 0.0, 0.0]})
    assert negonly_verdict(held, ["S01", "S02"], 30.0).word == "reproduces"           # 10.5 s >= 30 / 3
    brief = runs_frame({("S01", "negonly"): [0.2, 0.5, 0.0], ("S02", "negonly"): [0.0, 0.0, 0.0]})
    v = negonly_verdict(brief, ["S01", "S02"], 30.0)
    assert v.word == "partly" and "0.5 s (S01 seed 1) of 10 s asked; 1 of 2 subjects" in v.numbers
    never = runs_frame({("S01", "negonly"): [0.0, 0.0]})
    assert negonly_verdict(never, ["S01"], 30.0).word == "does not reproduce"
    assert negonly_verdict(runs_frame({("S01", "posonly"): [5.0]}), ["S01"], 30.0).word == "not testable"
    assert negonly_verdict(brief, ["S02"], 30.0).word == "does not reproduce"      # S01 is not in the study
    assert HELD * 30.0 == pytest.approx(10.0)


def test_expert_rule_by_the_median_seed():
    assert expert_verdict(runs_frame({("expert", "expert"): [20.0, 16.0, 2.0]}), 30.0).word == "reproduces"
    assert expert_verdict(runs_frame({("expert", "expert"): [20.0, 2.0, 2.0]}), 30.0).word == "partly"
    assert expert_verdict(runs_frame({("expert", "expert"): [3.0, 2.0, 2.0]}), 30.0).word == "does not reproduce"
    assert expert_verdict(runs_frame({}), 30.0).word == "not testable"
    from ergimit.reports.summary import expert_cause

    swings = runs_frame({("expert", "expert"): [2.0, 2.0, 2.0]}).assign(time_inside_s=12.0)
    assert "swing through rather than balance" in expert_cause(swings, 30.0)
    assert expert_cause(runs_frame({("expert", "expert"): [0.0, 0.0]}), 30.0) == \
        "the reconstruction never reaches the upright"


def densities_frame(success, fast, rest, peak=(2.2, 0.0, 3.5)):
    return pd.DataFrame([{"subject": s, "definition": "negonly", "success_x_uniform": success,
                          "fast_x_uniform": fast, "rest_x_uniform": rest, "peak_theta": peak[0],
                          "peak_theta_dot": peak[1], "peak_x_uniform": peak[2], "negative_share": 0.2,
                          "theta_dot_max": 15.0} for s in ("S01", "S02")])


def test_negonly_cause_says_what_the_numbers_hold_and_nothing_else():
    spinning = runs_frame({("S01", "negonly"): [0.2], ("S02", "negonly"): [0.1]}, fast=0.6)
    cause = negonly_cause(spinning, densities_frame(2.1, 1.8, 0.6), ["S01", "S02"], 0.5)
    assert "close to the uniform term alone (2 x" in cause
    assert "outer third of the theta_dot box (|theta_dot| >= 10 rad/s) keeps 1.80 x uniform" in cause
    assert "peak lies outside the success set for 2 of 2 subjects" in cause
    assert "a median 60% of the run at |theta_dot| >= 10 rad/s" in cause
    # a definition with a strong peak on the upright and calm reconstructions: none of those clauses
    calm = runs_frame({("S01", "negonly"): [0.2], ("S02", "negonly"): [0.1]}, fast=0.05)
    other = negonly_cause(calm, densities_frame(9.0, 0.2, 0.9, peak=(0.0, 0.0, 12.0)), ["S01", "S02"], 0.5)
    assert other.startswith("the reconstructions do not stay in the success set") and "uniform term" not in other


# ------------------------------------------------------------------------------ the summary

def tables(posonly_diff: float, p_holm: float):
    comparisons = pd.DataFrame([{
        "comparison": c, "outcome": o, "better": "higher", "a": c.split("_vs_")[0], "b": c.split("_vs_")[1],
        "family": "paper", "n_subjects": 24, "n_excluded": 0, "excluded": "", "n_pairs": 24, "mean_a": 5.0,
        "mean_b": 5.0, "mean_diff": posonly_diff if c == "posonly_vs_demos" else (3.0 if o == "success_time_s" else -1e-3),
        "ci_low": -1.0, "ci_high": 1.0, "t": 1.0, "df": 23.0, "p": p_holm, "cohen_dz": 0.3, "bf10": 0.9,
        "shapiro_W": 0.95, "shapiro_p": 0.3, "wilcoxon_W": 100.0, "wilcoxon_p": 0.1, "rank_biserial_r": 0.2,
        "lead": "t", "p_lead": p_holm, "p_holm": p_holm if c == "posonly_vs_demos" else 1e-4,
        "welch_t": 0.5, "welch_df": 40.0, "welch_p": 0.6, "note": ""}
        for c in ("posonly_vs_demos", "posneg_vs_demos", "posneg_vs_posonly") for o in ("success_time_s", "ergodic_metric")])
    ni = pd.DataFrame([{
        "comparison": c, "outcome": o, "better": "higher", "a": "posonly", "b": "demos", "design": "paired",
        "n_pairs": 24, "mean_a": 5.0, "mean_b": 5.0, "mean_diff": -0.1 if o == "success_time_s" else 1e-5,
        "failures": 0.0, "effect": 5.0, "margin_share": 0.2, "margin": 1.0, "bound": -1.0, "ci_low": -0.5,
        "ci_high": 0.3, "t": 3.0, "df": 23.0, "p_t": 0.003, "shapiro_p": 0.4, "wilcoxon_p": 0.01, "lead": "t",
        "p": 0.003, "p_holm": 0.01, "alpha": 0.05, "noninferior": "yes", "share_needed": 0.1, "note": ""}
        for c in ("posonly_vs_demos", "posneg_vs_expert") for o in ("success_time_s", "ergodic_metric")])
    return comparisons, ni


def test_the_summary_reports_a_changed_verdict_as_borderline_and_states_its_rules():
    subjects = [f"S{i:02d}" for i in range(1, 25)]
    comparisons, ni = tables(-0.52, 0.031)
    rep_comparisons, rep_ni = tables(0.43, 0.076)      # the replicate: the other direction
    values = pd.DataFrame([{"subject": s, "outcome": o, "demos": 5.0, "demo_neg": 0.0, "posonly": 4.5, "negonly": 0.1,
                            "posneg": 8.0, "expert": np.nan} for s in subjects for o in ("success_time_s", "ergodic_metric")])
    runs = runs_frame({("expert", "expert"): [20.0, 21.0, 19.0], **{(s, "negonly"): [0.3, 0.2, 0.1] for s in subjects}},
                      fast=0.5)
    replicate = {"comparisons": rep_comparisons, "noninferiority": rep_ni, "runs": runs, "seeds": [3, 4, 5]}
    text = summary_markdown("lab", subjects, comparisons, ni, values, runs, densities_frame(2.1, 1.8, 0.6),
                            30.0, 0.2, 0.5, replicate)
    table = [l for l in text.splitlines() if l.startswith("| ")]
    assert table[0].count("|") == 11 and table[0].rstrip().endswith("| verdict |")       # 10 columns
    posonly_time = next(l for l in table if l.startswith("| posonly > demos | success time"))
    assert "**borderline**" in posonly_time and "does not reproduce" in posonly_time and "0.076" in posonly_time
    assert "## Verdict rules" in text and "**borderline**, with both verdicts" in text
    assert "no one reading fits its six pairs" in text and "Welch" not in text
    assert "negonly alone can succeed, a held inversion: **partly**" in text
    assert "- **posonly > demos (higher success times), success time**: borderline" in text
    no_rep = summary_markdown("lab", subjects, comparisons, ni, values, runs, densities_frame(2.1, 1.8, 0.6),
                              30.0, 0.2, 0.5, None)
    assert "borderline" not in no_rep.split("## Verdict rules")[1].split("## The paper's tests")[1]
    assert "; no replicate." in no_rep


# ------------------------------------------------------------------------------ runs and densities

def test_runs_table_counts_the_final_stay_and_the_spin():
    from ergimit.stats.runs import density_row, run_row
    from ergimit.trajectories import Trajectory

    t = np.arange(0, 30.0001, 0.05)
    theta = np.where(t >= 20.0, 0.0, np.pi)                 # hangs, then held upright from t = 20 s to the end
    theta_dot = np.where(t < 10.0, 12.0, 0.0)               # spins fast for the first 10 s
    traj = Trajectory(t, np.c_[theta, theta_dot, np.zeros_like(t), np.zeros_like(t)], np.zeros((t.size, 1)))
    r = run_row("S01", "negonly", 0, traj, (0.4, 0.75), 0.2, 15.0)
    assert r["first_entry_s"] == pytest.approx(20.0) and r["longest_stay_s"] == pytest.approx(10.0)
    assert r["final_stay_s"] == pytest.approx(10.0) and r["fast_share"] == pytest.approx(1 / 3, abs=0.01)
    assert r["edge_share"] == 0.0
    early = Trajectory(t, np.c_[np.where(t < 5.0, 0.0, np.pi), np.zeros_like(t), np.zeros_like(t),
                                np.zeros_like(t)], np.zeros((t.size, 1)))
    assert run_row("S01", "posonly", 0, early, (0.4, 0.75), 0.2, 15.0)["final_stay_s"] == 0.0
    # the uniform density is 1 x uniform everywhere; the true task (a delta at the upright) peaks on it
    from ergimit.definitions import TaskDefinition, cartpole_features, upright

    space = cartpole_features()
    flat = density_row("S01", "uniform", TaskDefinition(space, space.basis.uniform_phi_k()), (0.4, 0.75))
    assert flat["success_x_uniform"] == pytest.approx(1.0) and flat["fast_x_uniform"] == pytest.approx(1.0)
    peak = density_row("S01", "true", upright(space), (0.4, 0.75))
    assert peak["success_x_uniform"] > 20 and abs(peak["peak_theta"]) < 0.1 and abs(peak["peak_theta_dot"]) < 0.2


# ------------------------------------------------------------------------------ the arm's cleaning claims

def test_cleaning_claims_tested_run_against_run():
    from ergimit.arm.summary import low_coverage_verdict, outperforms_verdict, paired_one_sided

    a, b = np.array([1.0, 0.9, 1.0, 0.95, 1.0, 0.9, 1.0, 1.0, 0.85, 1.0]), np.full(10, 0.8)
    r = paired_one_sided(a, b)
    assert r["p"] == pytest.approx(stats.wilcoxon(a - b, alternative="greater").pvalue) and r["min_p"] == 0.5**10
    assert (r["a_higher"], r["ties"], r["b_higher"]) == (10, 0, 0)
    win = {**r, "median_a": 1.0, "median_b": 0.8, "mean_a": 0.96, "mean_b": 0.8}
    lose = {**paired_one_sided(b, a), "median_a": 0.8, "median_b": 1.0, "mean_a": 0.8, "mean_b": 0.96}
    weak = {**win, "p": 0.2}
    assert outperforms_verdict([win, win]) == "met"
    assert outperforms_verdict([win, weak]) == "partly met"
    assert outperforms_verdict([win, lose]) == "not met"
    two = paired_one_sided(a[:2], b[:2])
    assert two["min_p"] == 0.25 and "smallest attainable p is 0.25" in two["note"]
    assert outperforms_verdict([win, {**two, "median_a": 1.0, "median_b": 0.8, "mean_a": 1, "mean_b": 0.8}]) == \
        "not testable"
    few = {"contact_b": 1, "runs_b": 10}
    assert low_coverage_verdict({**win, **few}) == "met"                           # negonly's coverage lower
    assert low_coverage_verdict({**weak, **few}) == "partly met"
    assert low_coverage_verdict({**lose, "contact_b": 4, "runs_b": 10}) == "not met"
    assert low_coverage_verdict({**two, **few, "median_a": 1.0, "median_b": 0.8, "mean_a": 1, "mean_b": 0.8}) == \
        "not testable"
    assert paired_one_sided(b, b)["note"] == "every pair is tied: no test"
