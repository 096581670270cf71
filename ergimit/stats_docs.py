"""What each table of results/stats/ holds (the replicate's, under stats/replicate/, like the study's): a title, a caption and every column's meaning, for the reports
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
            "paired t with the 95 % CI of the mean difference, Cohen's d_z and the JZS Bayes factor; Shapiro-Wilk "
            "of the differences, which decides the lead test (the Wilcoxon signed-rank test where it rejects "
            "normality at 0.05, else the t); the lead test's p Holm-adjusted over the paper's six tests "
            "(family paper); negonly vs demos is descriptive, outside the family. The Welch t of the two samples "
            "as if unpaired is for reference only.",
            {"comparison": _PAIR["comparison"], "outcome": _PAIR["outcome"],
             "better": "which direction is better for the outcome (higher or lower)",
             "a": _PAIR["a"], "b": _PAIR["b"],
             "family": "paper (one of the paper's six tests, in the Holm family) or descriptive (not a claim of "
                       "the paper)",
             "n_subjects": "subjects in the study", "n_excluded": "subjects without both values",
             "excluded": "who was excluded and why",
             "n_pairs": "subjects compared", "mean_a": "mean of a over the pairs", "mean_b": "mean of b",
             "mean_diff": "mean of a - b", "ci_low": "lower end of the 95 % CI of mean_diff (paired t)",
             "ci_high": "upper end of that CI", "t": "paired t statistic", "df": "its degrees of freedom",
             "p": "two-sided p of the paired t", "cohen_dz": "mean(a - b) / sd(a - b)",
             "bf10": "JZS Bayes factor of the paired t (Cauchy prior on d_z, scale 0.707; Rouder et al. 2009): "
                     "> 1 favours a difference, < 1 none",
             "shapiro_W": "Shapiro-Wilk W of the differences a - b (3 pairs or more)", "shapiro_p": "its p",
             "wilcoxon_W": "Wilcoxon signed-rank statistic (min of the rank sums, zero differences dropped)",
             "wilcoxon_p": "its two-sided p", "rank_biserial_r": "(R+ - R-) / (R+ + R-), from -1 to 1",
             "lead": "the test that decides: wilcoxon where shapiro_p < 0.05, else t",
             "p_lead": "the lead test's two-sided p",
             "p_holm": "p_lead adjusted by Holm over the family paper rows; empty for descriptive rows",
             "welch_t": "Welch t of the two unpaired samples (reference only)", "welch_df": "its degrees of freedom",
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
        "noninferiority": (
            "Non-inferiority of the at-least-as-good and comparable claims",
            "One-sided tests that a is worse than b by less than the margin (H0: a - b at or beyond the bound in "
            "the worse direction). The margin is a fixed share (config stats.noninferiority_margin) of what b "
            "achieves over the failed attempts (the subjects' negatives) in the same subjects. posonly vs demos "
            "pairs subjects; posneg vs expert_demos tests the subjects' posneg values against the mean of the "
            "expert's demos, a fixed reference. The t test and the Wilcoxon signed-rank test of the gains plus "
            "the margin; Shapiro-Wilk of the gains decides which leads, as in the paired comparisons; Holm over "
            "the table's rows.",
            {"comparison": "posonly_vs_demos or posneg_vs_expert", "outcome": _PAIR["outcome"],
             "better": "which direction is better for the outcome (higher or lower)",
             "a": _PAIR["a"], "b": "the reference: demos, or expert_demos (the mean of the expert's demos)",
             "design": "paired, or one-sample against the mean of b",
             "n_pairs": "subjects compared", "mean_a": "mean of a", "mean_b": "mean of b",
             "mean_diff": "mean of a - b", "failures": "mean of the failed attempts (demo_neg) of the same subjects",
             "effect": "what b achieves over failure, in the better direction: +-(mean_b - failures)",
             "margin_share": "the margin as a share of effect (config)", "margin": "margin_share * effect",
             "bound": "the non-inferiority bound on a - b: -margin (higher is better) or +margin (lower is better)",
             "ci_low": "lower end of the (1 - 2 alpha) CI of mean_diff (90 % at alpha = 0.05)",
             "ci_high": "upper end of that CI", "t": "t of H0: the mean gain is -margin or worse",
             "df": "its degrees of freedom", "p_t": "its one-sided p",
             "shapiro_p": "Shapiro-Wilk p of the gains (a over b in the better direction)",
             "wilcoxon_p": "one-sided p of the Wilcoxon signed-rank test of gain + margin",
             "lead": "the test that decides: wilcoxon where shapiro_p < 0.05, else t", "p": "the lead test's p",
             "p_holm": "p adjusted by Holm over the table's rows", "alpha": "the level (config stats.alpha)",
             "noninferior": "yes if p_holm < alpha, no otherwise, empty if not tested",
             "share_needed": "the smallest margin share at which the t test would show non-inferiority at alpha "
                             "(unadjusted): the one-sided (1 - alpha) bound of the mean gain over effect",
             **_NOTE}),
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
            "A check of the paired tests on per-subject means, where the design allows one. posneg vs posonly: "
            "every seed of both, y = outcome ~ group with a random intercept and a random group effect (slope) "
            "per subject and seeds as the residual (statsmodels mixedlm, REML). negonly vs demos: every demo "
            "attempt as well, each demo attempt a level of its own, so that demo attempts and seeds have separate "
            "variances. posonly and posneg vs demos: not applicable, because the reconstruction is learned from "
            "the very attempts it is compared with (the note says why). A fit that does not converge, or whose "
            "Hessian is not positive definite, shows its estimate but no inference. Rows of one subject and source "
            "with the same success time and ergodic metric are identical copies: collapsed to one row and counted "
            "in n_collapsed, never counted as replicates.",
            {**_PAIR, "term": "the fixed effect reported, a - b",
             "family": "paper or descriptive, as in the paired comparisons",
             "model": "the model fitted; empty where not applicable",
             "n_subjects": "subjects in the model (those with both groups)",
             "n_obs": "rows in the model after collapsing copies",
             "n_collapsed": "rows dropped as identical copies",
             "collapsed": "which subject and source had copies, and how many",
             "estimate": "the model's a - b (outcome units)", "se": "its standard error",
             "z": "estimate / se", "p": "two-sided Wald p",
             "p_holm": "p adjusted by Holm over the fitted rows of the family paper",
             "ci_low": "lower end of the 95 % Wald CI", "ci_high": "upper end",
             "subject_var": "variance of the subjects' random intercepts",
             "slope_var": "variance of the subjects' random a - b effects",
             "attempt_var": "variance of the demo attempts beyond the seeds' (negonly vs demos only)",
             "seed_var": "residual variance: between seeds of one subject and definition",
             "converged": "yes if the optimiser converged with a positive definite Hessian, no otherwise",
             "note": "why there is no model or no inference, in words (never the optimiser's raw messages)"}),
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
        "runs": (
            "What each reconstruction did",
            "One row per reconstruction (subject, definition, seed): when it first entered the success set, its "
            "longest stay there (stretches separated by less than report.gap_tolerance_s merged), its time inside "
            "(the success time), the stay that lasts to the end of the run, and how much of the run the pole spent "
            "spinning fast (|theta_dot| in the outer third of the theta_dot box) and at the box's edge. The "
            "replicate's table (stats/replicate/runs.csv) has the same columns.",
            {"subject": "subject id (expert: the expert definition)", "definition": "posonly, negonly, posneg or expert",
             "seed": "reconstruction seed (its perturbed start)", "duration_s": "length of the run (s)",
             "first_entry_s": "first entry into the success set (s from the start; empty if never)",
             "longest_stay_s": "longest stay, short gaps merged (s)", "time_inside_s": "time inside (s, unmerged)",
             "final_stay_s": "length of the stay that lasts to the end of the run (s; 0 if it ends outside)",
             "fast_share": "share of the run with |theta_dot| >= 2/3 of the box's theta_dot_max",
             "edge_share": "share of the run with |theta_dot| >= 0.9 of theta_dot_max (the box's edge)",
             "median_abs_theta_dot": "median |theta_dot| over the run (rad/s)"}),
        "densities": (
            "Where each task definition puts its density",
            "Per subject and definition: the density sum_k phi_k F_k on a 241 x 241 grid over the (theta, "
            "theta_dot) box, averaged over the success set, over the fast band (|theta_dot| >= 2/3 of the box) and "
            "over the rest, each relative to the uniform density (1 = as likely as anywhere); where it peaks; and "
            "how much of the box it is negative on.",
            {"subject": "subject id", "definition": "posonly, negonly, posneg or expert",
             "success_x_uniform": "mean density over the success set / uniform",
             "fast_x_uniform": "mean density over |theta_dot| >= 2/3 theta_dot_max / uniform",
             "rest_x_uniform": "mean density elsewhere / uniform",
             "peak_theta": "theta of the density's maximum (rad)", "peak_theta_dot": "theta_dot of it (rad/s)",
             "peak_x_uniform": "the maximum / uniform", "negative_share": "share of the box where the density < 0",
             "theta_dot_max": "the box's theta_dot bound (rad/s)"}),
        "arm_tests": (
            "The cleaning claims, run against run",
            "One-sided Wilcoxon signed-rank tests (scipy, zero differences dropped) over the runs of the cleaning "
            "task, paired by start (run r starts alike for every definition): posneg's score above posonly's and "
            "above negonly's, and negonly's coverage below posneg's; with the contacts of both definitions. A test "
            "whose smallest attainable p (1 / 2^n_nonzero) is not below alpha cannot decide.",
            {"task": "cleaning", "a": "posneg", "b": "posonly or negonly", "measure": "score or coverage",
             "alternative": "the one-sided alternative, a > b", "n_pairs": "runs paired by start",
             "n_nonzero": "pairs with a difference", "median_a": "median of a's measure", "median_b": "of b's",
             "mean_a": "mean of a's measure", "mean_b": "of b's", "a_higher": "pairs where a is higher",
             "ties": "pairs with no difference", "b_higher": "pairs where b is higher",
             "contact_a": "runs of a that touched the object", "contact_b": "runs of b that touched it",
             "runs_a": "runs of a", "runs_b": "runs of b", "wilcoxon_W": "the signed-rank statistic",
             "p": "its one-sided p", "min_p": "the smallest p n_nonzero pairs can give, 1 / 2^n_nonzero",
             "alpha": "the level", **_NOTE}),
        "attempts": (
            "Every attempt of the study",
            "The input of the learning analysis: one row per attempt with its success time in the study's "
            "success set.",
            {"subject": "subject id", "set": "set number", "attempt": "attempt number within the set",
             "label": "positive or negative for a deliberate demonstration, else empty",
             "success_time_s": "time inside the success set (s)", "duration_s": "the attempt's duration (s)"}),
        **baselines_table_docs(),
    }
