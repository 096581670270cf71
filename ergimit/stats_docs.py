"""What each table of results/stats/ holds: a title, a caption and every column's meaning, for the reports
(which caption the tables from it) and for docs/method.md §7 (which lists the same columns; a test keeps
the three in step with the tables' column constants)."""

from __future__ import annotations

from .baselines.docs import baselines_table_docs

_PAIR = {"comparison": "the comparison, a_vs_b (posonly_vs_demos, posneg_vs_demos, posneg_vs_posonly, "
                       "negonly_vs_demos)",
         "outcome": "success_time_s (s inside the success set, higher is better) or ergodic_metric "
                    "(against the true task definition, lower is better)",
         "a": "the first group of the comparison", "b": "the second group (differences are a - b)"}
_NOTE = {"note": "why a number is missing, or what the fitting routine warned about; empty if nothing"}


def table_docs() -> dict[str, tuple[str, str, dict[str, str]]]:
    """{table name (results/stats/<name>.csv): (title, one-paragraph caption, {column: description})}."""
    return {
        "comparisons": (
            "Paired comparisons (the paper's tests)",
            "Per subject, demos is the mean over its selected positive demonstrations and a definition's value "
            "the mean over its reconstruction seeds. Each comparison pairs the subjects that have both values: "
            "paired t with the 95 % CI of the mean difference and Cohen's d_z, Wilcoxon signed-rank with the "
            "matched-pairs rank-biserial r, Holm over the table's rows, and the Welch t that the paper's printed "
            "figures match.",
            {"comparison": _PAIR["comparison"], "outcome": _PAIR["outcome"],
             "better": "which direction is better for the outcome (higher or lower)",
             "a": _PAIR["a"], "b": _PAIR["b"],
             "n_subjects": "subjects in the study", "n_excluded": "subjects without both values",
             "excluded": "who was excluded and why",
             "n_pairs": "subjects compared", "mean_a": "mean of a over the pairs", "mean_b": "mean of b",
             "mean_diff": "mean of a - b", "ci_low": "lower end of the 95 % CI of mean_diff (paired t)",
             "ci_high": "upper end of that CI", "t": "paired t statistic", "df": "its degrees of freedom",
             "p": "two-sided p of the paired t", "cohen_dz": "mean(a - b) / sd(a - b)",
             "wilcoxon_W": "Wilcoxon signed-rank statistic (min of the rank sums, zero differences dropped)",
             "wilcoxon_p": "its two-sided p", "rank_biserial_r": "(R+ - R-) / (R+ + R-), from -1 to 1",
             "p_holm": "p adjusted by Holm over the table's rows",
             "welch_t": "Welch t of the two unpaired samples", "welch_df": "its degrees of freedom",
             "welch_p": "its two-sided p", **_NOTE}),
        "subjects": (
            "Per-subject values",
            "The values the comparisons pair: for each subject and outcome, the mean over its positive "
            "demonstrations, its negative demonstrations, and the seeds of each task definition (empty where "
            "the subject has none).",
            {"subject": "subject id", "outcome": _PAIR["outcome"],
             "demos": "mean over the selected positive demonstrations",
             "demo_neg": "mean over the selected negative demonstrations",
             "posonly": "mean over the seeds of the posonly reconstruction",
             "negonly": "mean over the seeds of the negonly reconstruction",
             "posneg": "mean over the seeds of the posneg reconstruction",
             "expert": "mean over the seeds of the expert definition's reconstruction (subject expert only)"}),
        "equivalence": (
            "Equivalence of the comparable claims (TOST)",
            "Two one-sided paired t tests (statsmodels ttost_paired) of whether the mean difference a - b lies "
            "inside +-margin, the margin a fixed share (config stats.equivalence_margin) of the mean of b over "
            "the same subjects. Equivalence is shown at level alpha when p_tost < alpha, i.e. when the "
            "(1 - 2 alpha) CI lies inside the margin. A non-significant paired t is not evidence of equivalence; "
            "this test is.",
            {**_PAIR, "n_pairs": "subjects compared", "mean_a": "mean of a", "mean_b": "mean of b",
             "mean_diff": "mean of a - b", "margin_share": "the margin as a share of abs(mean_b) (config)",
             "margin_low": "lower equivalence bound, -margin_share * abs(mean_b)",
             "margin_high": "upper equivalence bound, +margin_share * abs(mean_b)",
             "ci90_low": "lower end of the (1 - 2 alpha) CI of mean_diff (90 % at alpha = 0.05)",
             "ci90_high": "upper end of that CI", "df": "degrees of freedom of both one-sided tests",
             "t_lower": "t of H0: mean_diff <= margin_low", "p_lower": "its one-sided p",
             "t_upper": "t of H0: mean_diff >= margin_high", "p_upper": "its one-sided p",
             "p_tost": "max(p_lower, p_upper)", "alpha": "the level (config stats.alpha)",
             "equivalent": "yes if p_tost < alpha, no otherwise, empty if not tested", **_NOTE}),
        "bootstrap": (
            "Bootstrap confidence intervals of the paired mean differences",
            "BCa (bias-corrected and accelerated) bootstrap intervals of mean(a - b) over the paired subjects "
            "(scipy.stats.bootstrap), a check of the t intervals that does not assume normal differences. "
            "Row i resamples with the generator seeded by [seed, i], so every row is reproducible.",
            {**_PAIR, "n_pairs": "subjects compared", "mean_diff": "mean of a - b",
             "ci_low": "lower end of the BCa interval", "ci_high": "upper end of the BCa interval",
             "se": "bootstrap standard error of mean_diff", "confidence": "confidence level (config)",
             "method": "BCa", "resamples": "bootstrap resamples (config)", "seed": "the base seed (config)",
             **_NOTE}),
        "mixed_model": (
            "Linear mixed model on seeds and attempts",
            "A robustness check of the paired t on per-subject means: every demonstration attempt and every "
            "reconstruction seed is a row, y = outcome ~ group with a random intercept per subject, and again "
            "with a random intercept and a random group effect (slope) per subject (statsmodels mixedlm, REML). "
            "The intercept-only model puts the between-subject spread of the effect into the residual and so "
            "understates the standard error when seeds vary less than subjects; the model with the slope is "
            "the one comparable with the paired t. Rows of one subject and source with the same success time and ergodic metric are "
            "identical copies (e.g. seeds that gave the same run): they are collapsed to one row and counted in "
            "n_collapsed, never counted as replicates.",
            {**_PAIR, "term": "the fixed effect reported, a - b",
             "random_effects": "per subject: intercept, or intercept + slope (a random a - b effect)",
             "n_subjects": "subjects in the model (those with both groups)",
             "n_obs": "rows in the model after collapsing copies",
             "n_collapsed": "rows dropped as identical copies",
             "collapsed": "which subject and source had copies, and how many",
             "estimate": "the model's a - b (outcome units)", "se": "its standard error",
             "z": "estimate / se", "p": "two-sided Wald p",
             "p_holm": "p adjusted by Holm over the rows of the same random_effects",
             "ci_low": "lower end of the 95 % Wald CI", "ci_high": "upper end",
             "subject_var": "variance of the subjects' random intercepts",
             "slope_var": "variance of the subjects' random a - b effects (empty for the intercept model)",
             "residual_var": "residual variance (between seeds or attempts of one subject and group)",
             "converged": "yes if the optimiser converged", **_NOTE}),
        "learning": (
            "Learning across sets",
            "Whether success grows from set to set, the premise of the selection rule (positives from the last "
            "set, negatives from the first). Per set: the share of attempts with any success time, the mean "
            "success time, and how many subjects have their highest and their lowest mean success time in that "
            "set. Contrasts: GEE with subject clusters and exchangeable working correlation (statsmodels), "
            "logistic for success (odds ratio) and Gaussian for success time (difference in s); robust standard "
            "errors; Holm over all contrasts. Labelled (deliberate) attempts are left out.",
            {"term": "set<i> (one set) or set<j>_vs_set<i> (a contrast, later vs earlier)",
             "outcome": "success (the attempt entered the success set) or success_time_s",
             "model": "observed (a set's raw figure) or the GEE model of the contrast",
             "unit": "share, s, or odds ratio",
             "estimate": "set: share of successful attempts or mean success time; contrast: odds ratio or "
                         "difference in mean success time (later - earlier)",
             "se": "standard error of the contrast (log odds ratio for success)",
             "ci_low": "lower end of the 95 % CI (odds ratio scale for success)", "ci_high": "upper end",
             "z": "Wald statistic of the contrast", "p": "its two-sided p",
             "p_holm": "p adjusted by Holm over the contrasts", "n_obs": "attempts",
             "n_subjects": "subjects", "n_best": "subjects whose highest mean success time is in this set",
             "n_worst": "subjects whose lowest mean success time is in this set (subjects with the same mean "
                        "in every set are in neither)", **_NOTE}),
        "power": (
            "Power and sensitivity",
            "For a two-sided paired t (statsmodels TTestPower): the smallest abs(d_z) the study's number of "
            "subjects detects with the target power, at alpha / m (the strictest step of Holm over the m "
            "comparisons) and at alpha; and for each observed d_z, the subjects a study would need to detect it "
            "likewise. The design row is the study itself; an observed d_z is an estimate, so the subjects "
            "needed are too.",
            {"comparison": "design (the study's subjects), or the comparison whose observed d_z is used",
             "outcome": _PAIR["outcome"] + "; empty for the design row",
             "n_pairs": "subjects (design) or pairs compared", "cohen_dz": "the observed d_z (comparisons)",
             "alpha": "the family's level (config stats.alpha)", "m": "comparisons in the Holm family",
             "alpha_holm": "alpha / m", "power": "the target power (config stats.power)",
             "min_dz_holm": "smallest abs(d_z) detected with n_pairs at alpha_holm",
             "min_dz_unadjusted": "smallest abs(d_z) detected with n_pairs at alpha",
             "n_needed_holm": "subjects needed to detect abs(cohen_dz) at alpha_holm",
             "n_needed_unadjusted": "subjects needed to detect abs(cohen_dz) at alpha", **_NOTE}),
        "attempts": (
            "Every attempt of the study",
            "The input of the learning analysis: one row per attempt with its success time in the study's "
            "success set.",
            {"subject": "subject id", "set": "set number", "attempt": "attempt number within the set",
             "label": "positive or negative for a deliberate demonstration, else empty",
             "success_time_s": "time inside the success set (s)", "duration_s": "the attempt's duration (s)"}),
        **baselines_table_docs(),
    }
