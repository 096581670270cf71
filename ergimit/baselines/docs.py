"""What results/stats/baselines.csv holds (its title, caption and columns), for the reports and
docs/method.md §7 (ergimit.stats_docs.table_docs includes it)."""

from __future__ import annotations


def baselines_table_docs() -> dict[str, tuple[str, str, dict[str, str]]]:
    return {"baselines": (
        "The task definitions against the standard learners",
        "Per subject and outcome a method's value is its mean over seeds (the baselines bc, bc-knn and bc-neg, "
        "trained on the demonstrations of posonly, posonly and posneg, run from the reconstructions' hanging "
        "starts). Each comparison pairs the subjects that have both values: paired t with the 95 % CI of the "
        "mean difference and Cohen's d_z, Wilcoxon signed-rank with the matched-pairs rank-biserial r, Holm over "
        "this table's own rows (a family apart from the paper's), and the Welch t.",
        {"comparison": "the comparison, a_vs_b: posneg_vs_<baseline>, posonly_vs_<baseline> (baseline bc, bc-knn "
                       "or bc-neg), and bc-neg_vs_bc",
         "outcome": "success_time_s (s inside the success set, higher is better) or ergodic_metric (against the "
                    "true task definition, lower is better)",
         "better": "which direction is better for the outcome (higher or lower)",
         "a": "the first method of the comparison", "b": "the second method (differences are a - b)",
         "n_subjects": "subjects in the study", "n_excluded": "subjects without both values",
         "excluded": "who was excluded and why", "n_pairs": "subjects compared", "mean_a": "mean of a over the pairs",
         "mean_b": "mean of b", "mean_diff": "mean of a - b",
         "ci_low": "lower end of the 95 % CI of mean_diff (paired t)", "ci_high": "upper end of that CI",
         "t": "paired t statistic", "df": "its degrees of freedom", "p": "two-sided p of the paired t",
         "cohen_dz": "mean(a - b) / sd(a - b)",
         "wilcoxon_W": "Wilcoxon signed-rank statistic (min of the rank sums, zero differences dropped)",
         "wilcoxon_p": "its two-sided p", "rank_biserial_r": "(R+ - R-) / (R+ + R-), from -1 to 1",
         "p_holm": "p adjusted by Holm over this table's rows",
         "welch_t": "Welch t of the two unpaired samples", "welch_df": "its degrees of freedom",
         "welch_p": "its two-sided p",
         "note": "why a number is missing, or what the fitting routine warned about; empty if nothing"})}
