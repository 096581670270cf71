"""The study's vocabulary in one place: the task definitions' names, the outcomes, the groups a subject's
values are taken over, the columns of metrics.csv, every figure (its file, the function that draws it, its
caption and its place in the report) and every statistics table (its columns and what they mean).

Everything that names these things reads them from here: the selection and the learning rules
(`study/select.py`, `workflow/rules/learn.smk` through `common.smk`), the statistics (`stats/paired.py`),
the sweep, the arm's plan, the HTML report (`reports/html.py`), the captions of `snakemake --report`
(`workflow/report/*.rst`) and the table section of `docs/method.md`. The last two are files generated from
this module and checked against it by the tests:

    python -m ergimit.registry --write-report-captions   # workflow/report/*.rst
    python -m ergimit.registry --write-method-tables     # docs/method.md, section 7

Adding a figure is one `Figure` entry (`register_figure`) and its drawing function; adding a statistics
table is one `Table` entry (`register_table`) and the function that computes it.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPORT_DIR = ROOT / "workflow" / "report"
METHOD = ROOT / "docs" / "method.md"


# ---------------------------------------------------------------------------------------------- definitions
@dataclass(frozen=True)
class Definition:
    """A task definition the study learns: from which demonstrations (roles), with the uniform term or not."""

    name: str
    roles: tuple[str, ...]
    uniform: bool
    text: str


EXPERT = "expert"   # the expert study's one subject, and the name of its definition
DEFINITIONS = {d.name: d for d in (
    Definition("posonly", ("positive",), False, "learned from the subject's positive demonstrations alone"),
    Definition("negonly", ("negative",), True, "the uniform distribution minus the subject's negative demonstrations"),
    Definition("posneg", ("positive", "negative"), False, "the positive demonstrations minus the negative ones"),
)}
EXPERT_DEFINITIONS = {EXPERT: Definition(EXPERT, ("positive",), False, "learned from the expert's positive "
                                                                         "demonstrations")}
DEFINITION_NAMES = tuple(DEFINITIONS)                      # posonly, negonly, posneg: a subject's definitions
ALL_DEFINITIONS = DEFINITION_NAMES + tuple(EXPERT_DEFINITIONS)


def definition_roles(subject: str) -> dict[str, tuple[str, ...]]:
    """{definition: the roles of the demonstrations it is learned from} of a subject (the expert's own)."""
    plan = EXPERT_DEFINITIONS if subject == EXPERT else DEFINITIONS
    return {name: d.roles for name, d in plan.items()}


# ------------------------------------------------------------------------------------------------- outcomes
@dataclass(frozen=True)
class Outcome:
    """An outcome of a trajectory: its column in metrics.csv, its words, and which direction is better."""

    name: str
    label: str
    axis: str
    sign: int          # +1: higher is better, -1: lower is better

    @property
    def better(self) -> str:
        return "higher" if self.sign > 0 else "lower"


OUTCOMES = {o.name: o for o in (
    Outcome("success_time_s", "success time (s)", "success time (s), higher is better", +1),
    Outcome("ergodic_metric", "ergodic metric", "ergodic metric vs the true task, lower is better", -1),
)}

# the sources of metrics.csv's rows that are demonstrations, by role
DEMO_SOURCES = {"positive": "demo_pos", "negative": "demo_neg"}
# the per-subject values (columns of stats/subjects.csv) -> the metrics.csv source each is a mean over
GROUPS = {"demos": DEMO_SOURCES["positive"], "demo_neg": DEMO_SOURCES["negative"],
          **{name: name for name in ALL_DEFINITIONS}}
COMPARED = ("demos",) + DEFINITION_NAMES                   # what a subject's reconstructions are compared with
SHOWN = COMPARED + (EXPERT,)                               # the groups of the report's subject table

# metrics.csv: one row per evaluated trajectory (ergimit/study/results.py writes it)
METRICS = {
    "subject": "subject id (expert: the expert study's subject)",
    "source": "demo_pos or demo_neg (a selected demonstration), a definition's reconstruction (posonly, negonly, "
              "posneg, expert) or a baseline's run (bc, bc-knn, bc-neg)",
    "item": "the demonstration's attempt (s<set>a<attempt>) or the run's seed",
    "success_time_s": "time inside the study's success set (s)",
    "ergodic_metric": "ergodic metric against the true task (a delta at the upright) under the pipeline's basis",
    "first_entry_s": "first entry into the success set (s from the start; empty if never)",
    "longest_stay_s": "longest stay in the success set, gaps shorter than report.gap_tolerance_s merged (s)",
}


# -------------------------------------------------------------------------------------------------- figures
TRUNCATION = ("Blue (negative) patches beside the demonstrations, also on posonly, which has no negative "
              "demonstration, are ripples of the density's cosine series cut off at K terms per dimension, not "
              "states the definition avoids; states to avoid are marked only by negonly and posneg, where the "
              "negative demonstrations went.")


@dataclass(frozen=True)
class Figure:
    """A figure of the study: its file (under the results folder, written as .png and .pdf), the function that
    draws it ("module:function", returning a matplotlib figure), its title and caption (plain text; `{subject}`
    stands for the subject of a per-subject figure), and where the report shows it: `section` (figures,
    calibration, subject) and `order` within it."""

    key: str
    file: str
    builder: str
    title: str
    caption: str
    section: str = "figures"
    order: int = 0
    part: str = "cartpole"          # cartpole, arm (the simulated arm study) or calibration (simulated participants)
    category: str = "Paper figures"

    def function(self):
        """The drawing function."""
        module, name = self.builder.split(":")
        return getattr(importlib.import_module(module), name)

    def caption_for(self, subject: str | None = None) -> str:
        return self.caption.replace("{subject}", subject) if subject else self.caption.replace("{subject} ", "")


FIGURES: dict[str, Figure] = {f.key: f for f in (
    Figure("fig4", "figures/fig4", "ergimit.figures.cartpole:comparison_figure",
           "Fig. 4: reconstructions vs demonstrations over all subjects",
           "Analogue of the paper's Fig. 4: for every subject, the mean over its positive demonstrations (demos) and "
           "the mean over seeds of its posonly and posneg reconstructions, for both outcomes (success time, higher "
           "is better; ergodic metric against the true task, lower is better). Grey lines join one subject's "
           "values; black diamonds are the means with 95 % confidence intervals. Green lines: dotted, the mean of "
           "the expert's own demonstrations; dashed, the reconstruction of the expert's task definition (their "
           "values in the legend). Brackets give the lead test (the paired t, or the Wilcoxon signed-rank test "
           "where Shapiro-Wilk rejects normal differences), its p Holm-adjusted over the paper's six tests, and "
           "Cohen's d_z; the table of the paired comparisons has every number.", order=1),
    Figure("fig2", "figures/fig2", "ergimit.figures.cartpole:expert_figure",
           "Fig. 2: the expert's task definition",
           "Analogue of the paper's Fig. 2: the task definition learned from the expert's positive demonstrations "
           "as its density over (θ, θ̇) (θ = 0 upright; colours centred at zero density), with its ergodic SAC "
           "reconstruction from the hanging start as black dots (left), and the reconstruction's θ, θ̇ and cart "
           "position over time with its intervals inside the success set shaded green (right); the first "
           "reconstruction seed. " + TRUNCATION, order=2),
    Figure("fig3", "figures/fig3", "ergimit.figures.cartpole:definitions_figure",
           "Fig. 3: one subject's task definitions",
           "Analogue of the paper's Fig. 3: one subject's three task definitions, posonly (its positive "
           "demonstrations), negonly (its negative demonstrations against the uniform distribution) and posneg "
           "(both), as densities over (θ, θ̇) with their reconstructions (first seed) as dots (top; colour bar: "
           "density in s/rad², centred at zero), and each reconstruction's θ(t) and θ̇(t) with the success "
           "intervals shaded green. " + TRUNCATION + " The subject is chosen by a rule fixed in advance (by "
           "default the subject whose positive demos' mean success time is nearest the paper's Subject 6's, "
           "5.6 s); the figure's title names the subject, the rule and its numbers.", order=3),
    Figure("baselines", "figures/baselines", "ergimit.figures.baselines:baselines_figure",
           "The standard learners beside the task definitions, subject by subject",
           "Every method of every subject side by side: the mean over its positive demos, the posonly, negonly "
           "and posneg reconstructions, and the baselines bc and bc-knn (trained on posonly's demonstrations) and "
           "bc-neg (on posneg's), run closed loop from the same hanging starts; marker: mean over seeds, dots: "
           "each seed.", order=4, category="3. Baselines"),
    Figure("fig5", "arm/figures/fig5", "ergimit.figures.arm:reaching_figure",
           "Fig. 5: robot arm, reaching around an obstacle",
           "Analogue of the paper's Fig. 5, three panels: (left) the posonly and (middle) the posneg task "
           "definition over the workspace, each with the arm's measured end-effector path of one run, and (right) "
           "posneg+safe, the same posneg definition run behind the barrier of its learned avoid set (the paper's "
           "comparisons, posonly and posneg, are pure ergodic control). Colours centred at zero density: red "
           "positive, blue negative, on posneg where the negatives went, on posonly only the ripples of the "
           "cut-off cosine series. Obstacle hatched, the reach at which the fingers touch it dashed, target in blue, contacts as "
           "crosses. Scores come from the measured end effector and pybullet contacts, never from the plan.",
           order=5, part="arm", category="Arm tasks"),
    Figure("fig6", "arm/figures/fig6", "ergimit.figures.arm:cleaning_figure",
           "Fig. 6: robot arm, cleaning around an object",
           "Analogue of the paper's Fig. 6: (a) a positive (black) and a negative (red) demonstration; (b) the "
           "posneg definition with one run's measured end-effector path over the 5 x 5 coverage grid; (c) the "
           "scores of every run per definition (0 if the end effector came within the safety distance of the "
           "object, else the fraction of visited cells among those with some area outside the keep-out: the "
           "centre cell, crossed, lies wholly inside it, so a perfect run scores 1), median solid, mean dotted. "
           "posneg+safe is posneg run behind the barrier of its learned avoid set; the other columns are pure "
           "ergodic control.", order=6, part="arm", category="Arm tasks"),
    Figure("calibration_population", "calibration/calibration_population",
           "ergimit.figures.calibration:population_figure", "Success by set over the simulated participants",
           "Per set, the share of attempts with any success (bar: the population, dots: participants) and the "
           "success time per attempt (box: quartiles, whiskers: 5-95 %).",
           section="calibration", order=1, part="calibration", category="3. Calibration"),
    Figure("calibration_learning", "calibration/calibration_learning",
           "ergimit.figures.calibration:learning_figure", "Learning across the attempts of the three sets",
           "The share of successful attempts and the mean success time over all simulated participants against "
           "the attempt number across the sets (grey lines: set boundaries).",
           section="calibration", order=2, part="calibration", category="3. Calibration"),
    Figure("calibration_skilled", "calibration/calibration_skilled",
           "ergimit.figures.calibration:skilled_figure",
           "The skilled end of the simulated population against the real operator",
           "The skilled participants' last set, first 10 s of each attempt, against the real operator's trials: "
           "distributions, the real operator's interquartile range (the target) and both medians; each panel's "
           "title says whether its target is met.",
           section="calibration", order=3, part="calibration", category="3. Calibration"),
    Figure("subject_demos", "figures/subjects/{subject}_demos", "ergimit.figures.cartpole:demos_figure",
           "Selected demonstrations",
           "The demonstrations selected for subject {subject}: positive (blue) and negative (red) attempts in the "
           "(θ, θ̇) plane (left), and each attempt's θ(t) and θ̇(t) with its time in the success set shaded "
           "green.", section="subject", order=1, category="Subjects"),
    Figure("subject_definitions", "figures/subjects/{subject}_definitions",
           "ergimit.figures.cartpole:definitions_figure", "Task definitions and reconstructions",
           "The task definitions of subject {subject} (posonly, negonly, posneg; the expert's for the expert) as "
           "densities Σ φ_k F_k over (θ, θ̇) (colour bar in s/rad², centred at zero: posneg and negonly are "
           "negative where the negatives went) with the first seed's reconstruction as dots (top), and that "
           "reconstruction's θ(t) and θ̇(t) with the success intervals shaded green. " + TRUNCATION
           + " A definition without enough demonstrations is marked as skipped.",
           section="subject", order=2, category="Subjects"),
    Figure("sweep", "sweep/sweep", "ergimit.sweep:sweep_figure", "Parameter sweep",
           "Parameter sweep: mean success time (top) and ergodic metric against the true task (bottom) over the "
           "sweep's subjects, for posonly, negonly and posneg reconstructions and the subjects' positive demos "
           "(dashed), as one parameter at a time moves from the baseline (grey line; the table's first row).",
           section="sweep", category="4. Sweep"),
)}

# the report's pages that are not figures or tables (their captions in snakemake --report)
PAGES = {
    "index": "The study's report as one self-contained page: which study and whose participants (simulated "
             "participants are said so, with their calibration against a real operator), the summary with the "
             "verdict rules and every claim that does not reproduce with its likely cause, every figure, every "
             "statistics table, the calibration targets and figures, and every subject's numbers with a link "
             "to the subject's page.",
    "summary": "The study's numbers beside the paper's (Markdown): what the study is (design, selection rule, "
               "participants, expert), the verdict rules, every claim of the paper's results (its six tests as "
               "claims of direction, its \"comparable\" claims as non-inferiority tests, the expert's and "
               "negonly's held inversions) with the test that decides, Holm-adjusted p and BF10, each verdict "
               "computed again on the replicate (borderline where it changes), every claim that does not reproduce "
               "(cart-pole and robot arm) with its likely cause argued from the numbers, the claims the study "
               "cannot test (no verdict), and the robot-arm tables.",
}


def register_figure(figure: Figure) -> Figure:
    """Add (or replace) a figure: the report, its captions and the index pick it up from here."""
    FIGURES[figure.key] = figure
    return figure


def figures_of(section: str, parts=None) -> list[Figure]:
    """The figures of a report section in their order (of the given parts only, if given)."""
    return sorted((f for f in FIGURES.values() if f.section == section and (parts is None or f.part in parts)),
                  key=lambda f: (f.order, f.key))


def figure_by_file(stem: str) -> Figure | None:
    """The figure whose file is named `stem` (e.g. fig4, calibration_learning), or None."""
    for f in FIGURES.values():
        if Path(f.file).name == stem:
            return f
    return None


# --------------------------------------------------------------------------------------- statistics tables
@dataclass(frozen=True)
class Table:
    """A table of results/stats/: its title, which rule writes it, a one-paragraph caption and every column's
    meaning (the report captions the table from these; docs/method.md §7 is generated from them)."""

    name: str
    title: str
    written_by: str
    caption: str
    columns: dict = field(default_factory=dict)
    category: str = "2. Statistics"

    @property
    def file(self) -> str:
        return f"stats/{self.name}.csv"


_PAIR = {"comparison": "the comparison, a_vs_b (posonly_vs_demos, posneg_vs_demos, posneg_vs_posonly, "
                       "negonly_vs_demos)",
         "outcome": "success_time_s (s inside the success set, higher is better) or ergodic_metric "
                    "(against the true task definition, lower is better)",
         "a": "the first group of the comparison", "b": "the second group (differences are a - b)"}

TABLES: dict[str, Table] = {t.name: t for t in (
    Table('comparisons', "Paired comparisons (the paper's tests)",
          written_by="the rule `stats` (and `stats_replicate`, `run_stats_replicate` for the replicate's)",
          caption="Per subject, demos is the mean over its selected positive demonstrations and a definition's value "
          'the mean over its reconstruction seeds. Each comparison pairs the subjects that have both values: '
          "paired t with the 95 % CI of the mean difference, Cohen's d_z and the JZS Bayes factor; Shapiro-Wilk"
          ' of the differences, which decides the lead test (the Wilcoxon signed-rank test where it rejects '
          "normality at 0.05, else the t); the lead test's p Holm-adjusted over the paper's six tests (family "
          'paper); negonly vs demos is descriptive, outside the family. The Welch t of the two samples as if '
          'unpaired is for reference only.',
          columns={
              'comparison': 'the comparison, a_vs_b (posonly_vs_demos, posneg_vs_demos, posneg_vs_posonly, '
                            'negonly_vs_demos)',
              'outcome': 'success_time_s (s inside the success set, higher is better) or ergodic_metric '
                         '(against the true task definition, lower is better)',
              'better': 'which direction is better for the outcome (higher or lower)',
              'a': 'the first group of the comparison',
              'b': 'the second group (differences are a - b)',
              'family': "paper (one of the paper's six tests, in the Holm family) or descriptive (not a claim "
                        'of the paper)',
              'n_subjects': 'subjects in the study',
              'n_excluded': 'subjects without both values',
              'excluded': 'who was excluded and why',
              'n_pairs': 'subjects compared',
              'mean_a': 'mean of a over the pairs',
              'mean_b': 'mean of b',
              'mean_diff': 'mean of a - b',
              'ci_low': 'lower end of the 95 % CI of mean_diff (paired t)',
              'ci_high': 'upper end of that CI',
              't': 'paired t statistic',
              'df': 'its degrees of freedom',
              'p': 'two-sided p of the paired t',
              'cohen_dz': 'mean(a - b) / sd(a - b)',
              'bf10': 'JZS Bayes factor of the paired t (Cauchy prior on d_z, scale 0.707; Rouder et al. 2009):'
                      ' > 1 favours a difference, < 1 none',
              'shapiro_W': 'Shapiro-Wilk W of the differences a - b (3 pairs or more)',
              'shapiro_p': 'its p',
              'wilcoxon_W': 'Wilcoxon signed-rank statistic (min of the rank sums, zero differences dropped)',
              'wilcoxon_p': 'its two-sided p',
              'rank_biserial_r': '(R+ - R-) / (R+ + R-), from -1 to 1',
              'lead': 'the test that decides: wilcoxon where shapiro_p < 0.05, else t',
              'p_lead': "the lead test's two-sided p",
              'p_holm': 'p_lead adjusted by Holm over the family paper rows; empty for descriptive rows',
              'welch_t': 'Welch t of the two unpaired samples (reference only)',
              'welch_df': 'its degrees of freedom',
              'welch_p': 'its two-sided p',
              'note': 'why a number is missing, or what the fitting routine warned about; empty if nothing',
          }),
    Table('subjects', 'Per-subject values',
          written_by="the rule `stats` (and `stats_replicate`, `run_stats_replicate` for the replicate's)",
          caption='The values the comparisons pair: for each subject and outcome, the mean over its positive '
          'demonstrations, its negative demonstrations, and the seeds of each task definition (empty where the '
          'subject has none).',
          columns={
              'subject': 'subject id',
              'outcome': 'success_time_s (s inside the success set, higher is better) or ergodic_metric '
                         '(against the true task definition, lower is better)',
              'demos': 'mean over the selected positive demonstrations',
              'demo_neg': 'mean over the selected negative demonstrations',
              'posonly': 'mean over the seeds of the posonly reconstruction',
              'negonly': 'mean over the seeds of the negonly reconstruction',
              'posneg': 'mean over the seeds of the posneg reconstruction',
              'expert': "mean over the seeds of the expert definition's reconstruction (subject expert only)",
          }),
    Table('noninferiority', 'Non-inferiority of the at-least-as-good and comparable claims',
          written_by="the rule `stats` (and `stats_replicate`, `run_stats_replicate` for the replicate's)",
          caption='One-sided tests that a is worse than b by less than the margin (H0: a - b at or beyond the bound in '
          'the worse direction). The margin is a fixed share (config stats.noninferiority_margin) of what b '
          "achieves over the failed attempts (the subjects' negatives) in the same subjects. posonly vs demos "
          "pairs subjects; posneg vs expert_demos tests the subjects' posneg values against the mean of the "
          "expert's demos, a fixed reference. The t test and the Wilcoxon signed-rank test of the gains plus "
          'the margin; Shapiro-Wilk of the gains decides which leads, as in the paired comparisons; Holm over '
          "the table's rows.",
          columns={
              'comparison': 'posonly_vs_demos or posneg_vs_expert',
              'outcome': 'success_time_s (s inside the success set, higher is better) or ergodic_metric '
                         '(against the true task definition, lower is better)',
              'better': 'which direction is better for the outcome (higher or lower)',
              'a': 'the first group of the comparison',
              'b': "the reference: demos, or expert_demos (the mean of the expert's demos)",
              'design': 'paired, or one-sample against the mean of b',
              'n_pairs': 'subjects compared',
              'mean_a': 'mean of a',
              'mean_b': 'mean of b',
              'mean_diff': 'mean of a - b',
              'failures': 'mean of the failed attempts (demo_neg) of the same subjects',
              'effect': 'what b achieves over failure, in the better direction: +-(mean_b - failures)',
              'margin_share': 'the margin as a share of effect (config)',
              'margin': 'margin_share * effect',
              'bound': 'the non-inferiority bound on a - b: -margin (higher is better) or +margin (lower is '
                       'better)',
              'ci_low': 'lower end of the (1 - 2 alpha) CI of mean_diff (90 % at alpha = 0.05)',
              'ci_high': 'upper end of that CI',
              't': 't of H0: the mean gain is -margin or worse',
              'df': 'its degrees of freedom',
              'p_t': 'its one-sided p',
              'shapiro_p': 'Shapiro-Wilk p of the gains (a over b in the better direction)',
              'wilcoxon_p': 'one-sided p of the Wilcoxon signed-rank test of gain + margin',
              'lead': 'the test that decides: wilcoxon where shapiro_p < 0.05, else t',
              'p': "the lead test's p",
              'p_holm': "p adjusted by Holm over the table's rows",
              'alpha': 'the level (config stats.alpha)',
              'noninferior': 'yes if p_holm < alpha, no otherwise, empty if not tested',
              'share_needed': 'the smallest margin share at which the t test would show non-inferiority at '
                              'alpha (unadjusted): the one-sided (1 - alpha) bound of the mean gain over effect',
              'note': 'why a number is missing, or what the fitting routine warned about; empty if nothing',
          }),
    Table('bootstrap', 'Bootstrap confidence intervals of the paired mean differences',
          written_by='the rule `stats_review`',
          caption='BCa (bias-corrected and accelerated) bootstrap intervals of mean(a - b) over the paired subjects '
          '(scipy.stats.bootstrap), a check of the t intervals that does not assume normal differences. Row i '
          'resamples with the generator seeded by [seed, i], so every row is reproducible.',
          columns={
              'comparison': 'the comparison, a_vs_b (posonly_vs_demos, posneg_vs_demos, posneg_vs_posonly, '
                            'negonly_vs_demos)',
              'outcome': 'success_time_s (s inside the success set, higher is better) or ergodic_metric '
                         '(against the true task definition, lower is better)',
              'a': 'the first group of the comparison',
              'b': 'the second group (differences are a - b)',
              'n_pairs': 'subjects compared',
              'mean_diff': 'mean of a - b',
              'ci_low': 'lower end of the BCa interval',
              'ci_high': 'upper end of the BCa interval',
              'se': 'bootstrap standard error of mean_diff',
              'confidence': 'confidence level (config)',
              'method': 'BCa',
              'resamples': 'bootstrap resamples (config)',
              'seed': 'the base seed (config)',
              'note': 'why a number is missing, or what the fitting routine warned about; empty if nothing',
          }),
    Table('mixed_model', 'Linear mixed model on seeds and attempts',
          written_by='the rule `stats_review`',
          caption='A check of the paired tests on per-subject means, where the design allows one. posneg vs posonly: '
          'every seed of both, y = outcome ~ group with a random intercept and a random group effect (slope) '
          'per subject and seeds as the residual (statsmodels mixedlm, REML). negonly vs demos: every demo '
          'attempt as well, each demo attempt a level of its own, so that demo attempts and seeds have separate'
          ' variances. posonly and posneg vs demos: not applicable, because the reconstruction is learned from '
          'the very attempts it is compared with (the note says why). A fit that does not converge, or whose '
          'Hessian is not positive definite, shows its estimate but no inference. Rows of one subject and '
          'source with the same success time and ergodic metric are identical copies: collapsed to one row and '
          'counted in n_collapsed, never counted as replicates.',
          columns={
              'comparison': 'the comparison, a_vs_b (posonly_vs_demos, posneg_vs_demos, posneg_vs_posonly, '
                            'negonly_vs_demos)',
              'outcome': 'success_time_s (s inside the success set, higher is better) or ergodic_metric '
                         '(against the true task definition, lower is better)',
              'a': 'the first group of the comparison',
              'b': 'the second group (differences are a - b)',
              'term': 'the fixed effect reported, a - b',
              'family': 'paper or descriptive, as in the paired comparisons',
              'model': 'the model fitted; empty where not applicable',
              'n_subjects': 'subjects in the model (those with both groups)',
              'n_obs': 'rows in the model after collapsing copies',
              'n_collapsed': 'rows dropped as identical copies',
              'collapsed': 'which subject and source had copies, and how many',
              'estimate': "the model's a - b (outcome units)",
              'se': 'its standard error',
              'z': 'estimate / se',
              'p': 'two-sided Wald p',
              'p_holm': 'p adjusted by Holm over the fitted rows of the family paper',
              'ci_low': 'lower end of the 95 % Wald CI',
              'ci_high': 'upper end',
              'subject_var': "variance of the subjects' random intercepts",
              'slope_var': "variance of the subjects' random a - b effects",
              'attempt_var': "variance of the demo attempts beyond the seeds' (negonly vs demos only)",
              'seed_var': 'residual variance: between seeds of one subject and definition',
              'converged': 'yes if the optimiser converged with a positive definite Hessian, no otherwise',
              'note': "why there is no model or no inference, in words (never the optimiser's raw messages)",
          }),
    Table('learning', 'Learning across sets',
          written_by='the rule `stats_learning`',
          caption='Whether success grows from set to set, the premise of the selection rule (positives from the last '
          'set, negatives from the first). Per set: the share of attempts with any success time, the mean '
          'success time, and how many subjects have their highest and their lowest mean success time in that '
          'set. Contrasts: GEE with subject clusters and exchangeable working correlation (statsmodels), '
          'logistic for success (odds ratio) and Gaussian for success time (difference in s); robust standard '
          'errors; Holm over all contrasts. Labelled (deliberate) attempts are left out.',
          columns={
              'term': 'set<i> (one set) or set<j>_vs_set<i> (a contrast, later vs earlier)',
              'outcome': 'success (the attempt entered the success set) or success_time_s',
              'model': "observed (a set's raw figure) or the GEE model of the contrast",
              'unit': 'share, s, or odds ratio',
              'estimate': 'set: share of successful attempts or mean success time; contrast: odds ratio or '
                          'difference in mean success time (later - earlier)',
              'se': 'standard error of the contrast (log odds ratio for success)',
              'ci_low': 'lower end of the 95 % CI (odds ratio scale for success)',
              'ci_high': 'upper end',
              'z': 'Wald statistic of the contrast',
              'p': 'its two-sided p',
              'p_holm': 'p adjusted by Holm over the contrasts',
              'n_obs': 'attempts',
              'n_subjects': 'subjects',
              'n_best': 'subjects whose highest mean success time is in this set',
              'n_worst': 'subjects whose lowest mean success time is in this set (subjects with the same mean '
                         'in every set are in neither)',
              'note': 'why a number is missing, or what the fitting routine warned about; empty if nothing',
          }),
    Table('power', 'Power and sensitivity',
          written_by='the rule `stats_review`',
          caption="For a two-sided paired t (statsmodels TTestPower): the smallest abs(d_z) the study's number of "
          'subjects detects with the target power, at alpha / m (the strictest step of Holm over the m '
          'comparisons) and at alpha; and for each observed d_z, the subjects a study would need to detect it '
          'likewise. The design row is the study itself; an observed d_z is an estimate, so the subjects needed'
          ' are too.',
          columns={
              'comparison': "design (the study's subjects), or the comparison whose observed d_z is used",
              'outcome': 'success_time_s (s inside the success set, higher is better) or ergodic_metric '
                         '(against the true task definition, lower is better); empty for the design row',
              'n_pairs': 'subjects (design) or pairs compared',
              'cohen_dz': 'the observed d_z (comparisons)',
              'alpha': "the family's level (config stats.alpha)",
              'm': 'comparisons in the Holm family',
              'alpha_holm': 'alpha / m',
              'power': 'the target power (config stats.power)',
              'min_dz_holm': 'smallest abs(d_z) detected with n_pairs at alpha_holm',
              'min_dz_unadjusted': 'smallest abs(d_z) detected with n_pairs at alpha',
              'n_needed_holm': 'subjects needed to detect abs(cohen_dz) at alpha_holm',
              'n_needed_unadjusted': 'subjects needed to detect abs(cohen_dz) at alpha',
              'note': 'why a number is missing, or what the fitting routine warned about; empty if nothing',
          }),
    Table('runs', 'What each reconstruction did',
          written_by="the rule `run_stats` (and `stats_replicate`, `run_stats_replicate` for the replicate's)",
          caption='One row per reconstruction (subject, definition, seed): when it first entered the success set, its '
          'longest stay there (stretches separated by less than report.gap_tolerance_s merged), its time inside'
          ' (the success time), the stay that lasts to the end of the run, and how much of the run the pole '
          "spent spinning fast (|theta_dot| in the outer third of the theta_dot box) and at the box's edge. The"
          " replicate's table (stats/replicate/runs.csv) has the same columns.",
          columns={
              'subject': 'subject id (expert: the expert definition)',
              'definition': 'posonly, negonly, posneg or expert',
              'seed': 'reconstruction seed (its perturbed start)',
              'duration_s': 'length of the run (s)',
              'first_entry_s': 'first entry into the success set (s from the start; empty if never)',
              'longest_stay_s': 'longest stay, short gaps merged (s)',
              'time_inside_s': 'time inside (s, unmerged)',
              'final_stay_s': 'length of the stay that lasts to the end of the run (s; 0 if it ends outside)',
              'fast_share': "share of the run with |theta_dot| >= 2/3 of the box's theta_dot_max",
              'edge_share': "share of the run with |theta_dot| >= 0.9 of theta_dot_max (the box's edge)",
              'median_abs_theta_dot': 'median |theta_dot| over the run (rad/s)',
          }),
    Table('densities', 'Where each task definition puts its density',
          written_by='the rule `run_stats`',
          caption='Per subject and definition: the density sum_k phi_k F_k on a 241 x 241 grid over the (theta, '
          'theta_dot) box, averaged over the success set, over the fast band (|theta_dot| >= 2/3 of the box) '
          'and over the rest, each relative to the uniform density (1 = as likely as anywhere); where it peaks;'
          ' and how much of the box it is negative on.',
          columns={
              'subject': 'subject id',
              'definition': 'posonly, negonly, posneg or expert',
              'success_x_uniform': 'mean density over the success set / uniform',
              'fast_x_uniform': 'mean density over |theta_dot| >= 2/3 theta_dot_max / uniform',
              'rest_x_uniform': 'mean density elsewhere / uniform',
              'peak_theta': "theta of the density's maximum (rad)",
              'peak_theta_dot': 'theta_dot of it (rad/s)',
              'peak_x_uniform': 'the maximum / uniform',
              'negative_share': 'share of the box where the density < 0',
              'theta_dot_max': "the box's theta_dot bound (rad/s)",
          }),
    Table('arm_tests', 'The cleaning claims, run against run',
          written_by='the rule `arm_summary`',
          caption='One-sided Wilcoxon signed-rank tests (scipy, zero differences dropped) over the runs of the cleaning'
          " task, paired by start (run r starts alike for every definition): posneg's score above posonly's and"
          " above negonly's, and negonly's coverage below posneg's; with the contacts of both definitions. A "
          'test whose smallest attainable p (1 / 2^n_nonzero) is not below alpha cannot decide.',
          columns={
              'task': 'cleaning',
              'a': 'posneg',
              'b': 'posonly or negonly',
              'measure': 'score or coverage',
              'alternative': 'the one-sided alternative, a > b',
              'n_pairs': 'runs paired by start',
              'n_nonzero': 'pairs with a difference',
              'median_a': "median of a's measure",
              'median_b': "of b's",
              'mean_a': "mean of a's measure",
              'mean_b': "of b's",
              'a_higher': 'pairs where a is higher',
              'ties': 'pairs with no difference',
              'b_higher': 'pairs where b is higher',
              'contact_a': 'runs of a that touched the object',
              'contact_b': 'runs of b that touched it',
              'runs_a': 'runs of a',
              'runs_b': 'runs of b',
              'wilcoxon_W': 'the signed-rank statistic',
              'p': 'its one-sided p',
              'min_p': 'the smallest p n_nonzero pairs can give, 1 / 2^n_nonzero',
              'alpha': 'the level',
              'note': 'why a number is missing, or what the fitting routine warned about; empty if nothing',
          }),
    Table('attempts', 'Every attempt of the study',
          written_by='the rule `stats_learning`',
          caption="The input of the learning analysis: one row per attempt with its success time in the study's success"
          ' set.',
          columns={
              'subject': 'subject id',
              'set': 'set number',
              'attempt': 'attempt number within the set',
              'label': 'positive or negative for a deliberate demonstration, else empty',
              'success_time_s': 'time inside the success set (s)',
              'duration_s': "the attempt's duration (s)",
          }),
    Table('baselines', 'The task definitions against the standard learners',
          written_by='the rule `stats_baselines` (§6.9, §8)',
          caption="Per subject and outcome a method's value is its mean over seeds (the baselines bc, bc-knn and "
          "bc-neg, trained on the demonstrations of posonly, posonly and posneg, run from the reconstructions' "
          'hanging starts). Each comparison pairs the subjects that have both values: paired t with the 95 % CI'
          " of the mean difference and Cohen's d_z, Wilcoxon signed-rank with the matched-pairs rank-biserial "
          "r, Holm over this table's own rows (a family apart from the paper's), and the Welch t.",
          columns={
              'comparison': 'the comparison, a_vs_b: posneg_vs_<baseline>, posonly_vs_<baseline> (baseline bc, '
                            'bc-knn or bc-neg), and bc-neg_vs_bc',
              'outcome': 'success_time_s (s inside the success set, higher is better) or ergodic_metric '
                         '(against the true task definition, lower is better)',
              'better': 'which direction is better for the outcome (higher or lower)',
              'a': 'the first method of the comparison',
              'b': 'the second method (differences are a - b)',
              'n_subjects': 'subjects in the study',
              'n_excluded': 'subjects without both values',
              'excluded': 'who was excluded and why',
              'n_pairs': 'subjects compared',
              'mean_a': 'mean of a over the pairs',
              'mean_b': 'mean of b',
              'mean_diff': 'mean of a - b',
              'ci_low': 'lower end of the 95 % CI of mean_diff (paired t)',
              'ci_high': 'upper end of that CI',
              't': 'paired t statistic',
              'df': 'its degrees of freedom',
              'p': 'two-sided p of the paired t',
              'cohen_dz': 'mean(a - b) / sd(a - b)',
              'wilcoxon_W': 'Wilcoxon signed-rank statistic (min of the rank sums, zero differences dropped)',
              'wilcoxon_p': 'its two-sided p',
              'rank_biserial_r': '(R+ - R-) / (R+ + R-), from -1 to 1',
              'p_holm': "p adjusted by Holm over this table's rows",
              'welch_t': 'Welch t of the two unpaired samples',
              'welch_df': 'its degrees of freedom',
              'welch_p': 'its two-sided p',
              'note': 'why a number is missing, or what the fitting routine warned about; empty if nothing',
          }),
)}


def register_table(table: Table) -> Table:
    """Add (or replace) a statistics table: the report, its caption and docs/method.md §7 pick it up from here."""
    TABLES[table.name] = table
    return table


# ------------------------------------------------------------------------------------ generated documents
def _rst(text: str) -> str:
    """A caption as reStructuredText of snakemake --report (a per-subject caption names its wildcard)."""
    import re
    import textwrap

    text = re.sub(r"([|*`])", r"\\\1", text)                  # not substitutions, emphasis or literals
    text = re.sub(r"(\w)_(?=\W|$)", r"\1\\_", text)             # a trailing underscore is a link
    text = text.replace("{subject}", "{{ snakemake.wildcards.subject }}")

    return "\n".join(textwrap.wrap(text, 110, break_on_hyphens=False)) + "\n"


def report_captions() -> dict[str, str]:
    """{file name under workflow/report: its text}: a caption per figure and table, the calibration's
    figures together (one output folder), and the report's pages."""
    out = {}
    for f in FIGURES.values():
        if f.section != "calibration":
            out[f"{f.key}.rst"] = _rst(f"{f.title}. {f.caption}")
    calibration = figures_of("calibration")
    if calibration:
        out["calibration.rst"] = _rst("Calibration of the simulated participants against a real operator's "
                                      "recordings (the targets, fixed before the model was tuned, and whether "
                                      "each is met are in calibration.md beside the figures): "
                                      + " ".join(f"{f.title}: {f.caption}" for f in calibration))
    for t in TABLES.values():
        out[f"table_{t.name}.rst"] = _rst(f"{t.title} ({t.name}.csv). {t.caption} Every column is described "
                                          f"in the method's table section.")
    for name, text in PAGES.items():
        out[f"{name}.rst"] = _rst(text)
    return out


def write_report_captions(folder: Path = REPORT_DIR) -> list[Path]:
    """Write every caption of report_captions() and remove the .rst files it does not name."""
    folder.mkdir(parents=True, exist_ok=True)
    captions = report_captions()
    for stale in folder.glob("*.rst"):
        if stale.name not in captions:
            stale.unlink()
    written = []
    for name, text in captions.items():
        (folder / name).write_text(text)
        written.append(folder / name)
    return written


METHOD_HEAD = "## 7. The tables in `results/stats/`"
METHOD_INTRO = ("Each table is a CSV with a header; numbers are full-precision floats, an empty cell is a number\n"
                "that could not be computed (the `note` column says why). This section is generated from\n"
                "`ergimit/registry.py` (`python -m ergimit.registry --write-method-tables`), which the reports\n"
                "read the same titles, captions and column descriptions from. The replicate's tables\n"
                "(`stats/replicate/`) have the columns of the study's.")


def method_tables() -> str:
    """docs/method.md §7, from its heading up to the next section: every table with its columns."""
    out = [METHOD_HEAD, "", METHOD_INTRO, "",
           "### `metrics.csv` (the results folder's): every evaluated trajectory", "",
           "Written by the rule `evaluate` (and `evaluate_replicate`, `replicate/metrics.csv`). One row per selected "
           "demonstration, reconstruction and baseline run; the tables below are computed from it, and the reports "
           "show its stays without recomputing them.", "", "| column | meaning |", "| --- | --- |"]
    out += [f"| `{c}` | {d} |" for c, d in METRICS.items()]
    out.append("")
    for t in TABLES.values():
        out += [f"### `{t.name}.csv`: {t.title}", "", f"Written by {t.written_by}. {t.caption}", "",
                "| column | meaning |", "| --- | --- |"]
        out += [f"| `{c}` | {d} |" for c, d in t.columns.items()]
        out.append("")
    return "\n".join(out) + "\n"


def _method_split(text: str) -> tuple[str, str, str]:
    start = text.index(METHOD_HEAD)
    end = text.index("\n## ", start + len(METHOD_HEAD)) + 1
    return text[:start], text[start:end], text[end:]


def method_section(path: Path = METHOD) -> str:
    """The §7 now in docs/method.md."""
    return _method_split(path.read_text())[1]


def write_method_tables(path: Path = METHOD) -> None:
    before, _, after = _method_split(path.read_text())
    path.write_text(before + method_tables() + after)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m ergimit.registry", description=__doc__.split("\n\n")[0])
    p.add_argument("--write-report-captions", action="store_true", help="write workflow/report/*.rst")
    p.add_argument("--write-method-tables", action="store_true", help="write docs/method.md §7")
    args = p.parse_args(argv)
    if args.write_report_captions:
        print(f"wrote {len(write_report_captions())} captions in {REPORT_DIR}")
    if args.write_method_tables:
        write_method_tables()
        print(f"wrote {METHOD} §7")
    if not (args.write_report_captions or args.write_method_tables):
        p.print_help()
    return 0


if __name__ == "__main__":
    sys.exit(main())
