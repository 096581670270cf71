"""results/summary.md: the study's numbers beside the paper's, which of its claims reproduce, and why not.

The claims are those of the paper's results (§V.A-B, the captions of Figs. 2-4 and 6): its six t tests, each a
claim of direction (posonly "higher", posneg "higher" and "more ergodic"); its "comparable or better" and
"comparable to expert task executions", decided by non-inferiority tests; the expert definition's and negonly's
held inversions; the robot arm's claims (from the arm summary). The verdict rules (`rules`, printed in the
summary beside the verdicts) are fixed before any result; each verdict is computed on the study and again on
its replicate (other perturbed starts), and a claim whose verdict changes is borderline, with both numbers.
Every number a verdict cites is in a table of results/stats/. The paper's printed "F" values do not read as
any single statistic, so only its p-values and directions are compared.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..stats import OUTCOMES
from ..stats.paired import LEAD_RULE
from ..stats.runs import FAST

ALPHA = 0.05
SUSTAINED = 0.5       # fraction of the run: the expert's "sustained inversion" stays this long in the success set
HELD = 1 / 3          # fraction of the run: negonly's held inversion (the paper's example holds the last third)
POWER = 0.8
WORDS = ("reproduces", "partly", "does not reproduce", "borderline", "not testable")


@dataclass(frozen=True)
class Claim:
    comparison: str
    outcome: str
    kind: str       # "direction" (a better than b) or "noninferiority" (a at least as good as / comparable to b)
    words: str      # the paper's words
    F: float | None = None   # the paper's printed statistic
    p: float | None = None   # and its p-value

    @property
    def paper(self) -> str:
        return f"{self.words} (F = {self.F:g}, p = {self.p:g})" if self.p is not None else f"{self.words} (Fig. 4)"

    @property
    def groups(self) -> tuple[str, str]:
        a, b = self.comparison.split("_vs_")
        return a, "expert demos" if b == "expert" else b


PAPER_CLAIMS = (
    Claim("posonly_vs_demos", "success_time_s", "noninferiority", "comparable or better", 0.24, 0.06),
    Claim("posonly_vs_demos", "success_time_s", "direction", "higher success times", 0.24, 0.06),
    Claim("posonly_vs_demos", "ergodic_metric", "noninferiority", "comparable or better", 0.68, 0.002),
    Claim("posonly_vs_demos", "ergodic_metric", "direction", "more ergodic", 0.68, 0.002),
    Claim("posneg_vs_demos", "success_time_s", "direction", "higher success times", 9.07, 5.7e-10),
    Claim("posneg_vs_demos", "ergodic_metric", "direction", "more ergodic", 1.2, 3.8e-5),
    Claim("posneg_vs_posonly", "success_time_s", "direction", "higher success times", 1.4, 4.9e-7),
    Claim("posneg_vs_posonly", "ergodic_metric", "direction", "more ergodic", 0.79, 0.003),
    Claim("posneg_vs_expert", "success_time_s", "noninferiority", "comparable to expert task executions"),
    Claim("posneg_vs_expert", "ergodic_metric", "noninferiority", "comparable to expert task executions"),
)
OUTCOME_NAMES = {"success_time_s": "success time", "ergodic_metric": "ergodic metric"}


@dataclass(frozen=True)
class Verdict:
    word: str       # one of WORDS
    why: str = ""   # in words, after the word
    numbers: str = ""   # the numbers it rests on (cited when the verdict is borderline)

    def text(self) -> str:
        return self.word + (f" ({self.why})" if self.why else "")


def rules(duration: float, gap: float, margin_share: float | None = None) -> list[str]:
    """The verdict rules, as printed in the summary."""
    share = f"{margin_share:.0%}" if margin_share is not None else "a fixed share"
    return [
        f"- Which test decides: {LEAD_RULE}; its p is Holm-adjusted over the paper's six tests (negonly vs demos "
        "is not a claim of the paper and is shown outside the family). BF10: the JZS Bayes factor of the paired t "
        "(Cauchy prior, r = 0.707), beside the p (BF10 > 3: evidence of a difference, < 1/3: evidence of none).",
        f"- \"a higher / more ergodic than b\" (a direction): **reproduces** if the difference favours a with Holm "
        f"p < {ALPHA:g}, or favours a where the paper's own p was not below {ALPHA:g}; **partly** if it favours a "
        "without significance where the paper found significance (the direction, not its size); **does not "
        "reproduce** if it favours b.",
        f"- \"a comparable to / at least as good as b\" (non-inferiority): a one-sided t test that a is worse than b "
        f"by less than the margin, {share} of what b achieves over the failed attempts (the subjects' negatives), "
        f"Holm over the four such tests: **reproduces** if Holm p < {ALPHA:g}; **partly** if the estimate lies within "
        "the margin but the test does not show it; **does not reproduce** if a is worse than b by more than the "
        "margin.",
        f"- Stays in the success set: stretches inside it separated by less than {gap:g} s outside are merged "
        "into one stay (a blip of a few samples does not end a balance); time inside is the success time, "
        "unmerged.",
        f"- The expert definition reconstructs a sustained inversion: **reproduces** if the median seed's longest "
        f"stay lasts at least {SUSTAINED:.0%} of the run ({SUSTAINED * duration:g} s); **partly** if some seed's "
        "does; else **does not reproduce**.",
        f"- negonly alone can succeed (the paper's example holds the inversion for the last third of its run): "
        f"**reproduces** if some subject's negonly reconstruction holds a stay of a third of the run "
        f"({HELD * duration:.3g} s); **partly** if some enter the success set but none holds it that long; else "
        "**does not reproduce**.",
        "- Every verdict is computed again on the replicate (the same definitions reconstructed from other perturbed "
        "starts): a claim whose verdict differs is **borderline**, with both verdicts and their numbers.",
        "- Robot-arm claims: met or not met by the thresholds stated with each of them below; a claim of two parts "
        "(keeps clear of the object, and scores enough) is **partly** met when only the first holds; a test that "
        "cannot reach the level with the runs there are is **not testable** (one batch of runs: no replicate).",
    ]


def _fmt(v, digits=3) -> str:
    if v is None or not np.isfinite(v):
        return "n/a"
    return f"{v:.{digits}g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.2e}"


def detectable_dz(n: int) -> float:
    """The smallest d_z a two-sided paired t test over n subjects detects with POWER at ALPHA
    (`stats.power.min_effect`, the power table's own)."""
    from ..stats.power import min_effect

    return min_effect(n, ALPHA, POWER)


def causes(claim: Claim, row, values: pd.DataFrame, subjects: list[str]) -> list[str]:
    """What the per-subject values show about a claim that does not fully reproduce, ending in the likely cause
    picked by fixed rules from those numbers."""
    a, b = claim.comparison.split("_vs_")
    v = values[values["subject"].isin(subjects)]
    outcome = v[v["outcome"] == claim.outcome].set_index("subject")
    success = v[v["outcome"] == "success_time_s"].set_index("subject")
    unit = " s" if claim.outcome == "success_time_s" else ""
    pairs = outcome[[a, b]].dropna()
    gain = OUTCOMES[claim.outcome] * (pairs[a] - pairs[b])          # > 0: a better, per subject
    n = len(pairs)
    out = [f"mean {OUTCOME_NAMES[claim.outcome]}: {a} {_fmt(pairs[a].mean())}{unit}, {b} {_fmt(pairs[b].mean())}"
           f"{unit}; {a} is better in {int((gain > 0).sum())} of {n} subjects (d_z = {_fmt(row.cohen_dz)})."]
    never = int((success.loc[pairs.index, a] == 0).sum()) if a in success else 0
    if never:
        out.append(f"{never} of {n} subjects' {a} reconstructions never enter the success set.")
    rho = p_rho = np.nan
    if n >= 5 and b in success:
        from scipy.stats import spearmanr

        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")     # a constant column gives NaN, which the rules below skip
            res = spearmanr(success.loc[pairs.index, b], gain)
        rho, p_rho = float(res.statistic), float(res.pvalue)
        if np.isfinite(rho):
            out.append(f"the per-subject gain of {a} over {b} against the success time of {b} (mean "
                       f"{_fmt(success.loc[pairs.index, b].mean())} s): Spearman rho = {rho:.2f}, p = {_fmt(p_rho, 2)}.")
    mean_gain = float(gain.mean()) if n else np.nan
    dz_min = detectable_dz(n)
    if n < 10:
        cause = f"only {n} subjects: too few for the test to detect an effect (the paper had 24)"
    elif never >= n / 3:
        cause = f"the controller does not invert the pole from {never} of {n} subjects' {a} definitions"
    elif mean_gain > 0:
        cause = (f"the difference favours {a} but is small against its spread over subjects: |d_z| = "
                 f"{_fmt(abs(row.cohen_dz))}, while {n} subjects detect |d_z| >= {dz_min:.2f} with "
                 f"{POWER:.0%} power")
    elif np.isfinite(rho) and rho < 0 and p_rho < ALPHA:
        cause = (f"{a} loses most where {b} is best (rho = {rho:.2f}): the subjects' {b} are already about as good "
                 f"as a reconstruction of them gets, so the {b} are the ceiling rather than a baseline to beat")
    elif claim.outcome == "ergodic_metric" and b in success and \
            success.loc[pairs.index, a].mean() >= success.loc[pairs.index, b].mean():
        cause = (f"{a} spends as long in the success set as {b} ({_fmt(success.loc[pairs.index, a].mean())} s vs "
                 f"{_fmt(success.loc[pairs.index, b].mean())} s) yet scores worse on the metric: outside the set it "
                 "ranges farther from the upright than the demonstrations do")
    else:
        cause = (f"the {a} reconstructions are worse than the {b} in {int((gain < 0).sum())} of {n} subjects "
                 f"(mean success time {a} {_fmt(success.loc[pairs.index, a].mean())} s, {b} "
                 f"{_fmt(success.loc[pairs.index, b].mean())} s)")
    out.append(f"likely cause: {cause}.")
    return out


def _p(row, column: str) -> float:
    v = getattr(row, column, np.nan)
    return float(v) if v is not None and v != "" and np.isfinite(float(v)) else np.nan


def direction_verdict(claim: Claim, row) -> Verdict:
    """A direction claim ("a higher / more ergodic than b") from its comparisons.csv row (rules())."""
    a, b = claim.groups
    p_holm = _p(row, "p_holm")
    test = "Wilcoxon" if getattr(row, "lead", "") == "wilcoxon" else "t"
    numbers = f"mean {a} − {b} {_fmt(row.mean_diff)}, {test} Holm p = {_fmt(p_holm, 2)}"
    if not np.isfinite(p_holm):
        return Verdict("not testable", row.note or f"{row.n_pairs} pairs", numbers)
    gain = OUTCOMES[claim.outcome] * row.mean_diff        # > 0: a is better
    significant = p_holm < ALPHA
    if gain > 0 and significant:
        return Verdict("reproduces", f"{a} significantly better", numbers)
    if gain > 0 and claim.p is not None and claim.p >= ALPHA:
        return Verdict("reproduces", f"{a} better, not significantly, like the paper's p = {claim.p:g}", numbers)
    if gain > 0:
        return Verdict("partly", "direction as in the paper, not significant", numbers)
    if gain < 0:
        return Verdict("does not reproduce", f"{b} better" + (", significantly" if significant else
                                                               ", not significantly"), numbers)
    return Verdict("does not reproduce", "no difference", numbers)


def noninferiority_verdict(claim: Claim, row) -> Verdict:
    """A non-inferiority claim ("a comparable to / at least as good as b") from its noninferiority.csv row."""
    a, b = claim.groups
    p_holm = _p(row, "p_holm")
    numbers = (f"mean {a} − {b} {_fmt(row.mean_diff)}, margin {_fmt(row.bound)}, Holm p = {_fmt(p_holm, 2)}")
    if not np.isfinite(p_holm):
        return Verdict("not testable", row.note or f"{row.n_pairs} pairs", numbers)
    if p_holm < ALPHA:
        return Verdict("reproduces", f"{a} non-inferior to {b}", numbers)
    gain = OUTCOMES[claim.outcome] * row.mean_diff
    if gain > -row.margin:
        return Verdict("partly", "the estimate is within the margin, but the test does not show non-inferiority",
                       numbers)
    return Verdict("does not reproduce", f"{a} worse than {b} by more than the margin", numbers)


def _runs(runs: pd.DataFrame | None, definition: str, subjects=None) -> pd.DataFrame:
    if runs is None or not len(runs):
        return pd.DataFrame(columns=["subject", "definition", "seed", "longest_stay_s"])
    r = runs[runs["definition"] == definition]
    return r[r["subject"].isin(subjects)] if subjects is not None else r


def expert_verdict(runs: pd.DataFrame | None, duration: float) -> Verdict:
    """The expert definition's sustained inversion from the expert rows of runs.csv (rules())."""
    r = _runs(runs, "expert")
    if not len(r):
        return Verdict("not testable", "no reconstruction of it")
    stays = r["longest_stay_s"].to_numpy(float)
    need = SUSTAINED * duration
    numbers = f"median longest stay {np.median(stays):.1f} s, longest {stays.max():.1f} s of {need:g} s asked"
    if np.median(stays) >= need:
        return Verdict("reproduces", "", numbers)
    if stays.max() >= need:
        return Verdict("partly", "some seeds hold it, the median seed does not", numbers)
    return Verdict("does not reproduce", "no seed holds it", numbers)


def negonly_verdict(runs: pd.DataFrame | None, subjects: list[str], duration: float) -> Verdict:
    """negonly's held inversion from the negonly rows of runs.csv (rules())."""
    r = _runs(runs, "negonly", subjects)
    if not len(r):
        return Verdict("not testable", "no negonly reconstruction")
    need = HELD * duration
    best = r.loc[r["longest_stay_s"].idxmax()]
    entering = r.groupby("subject")["time_inside_s"].max() > 0
    numbers = (f"longest stay of any seed {best['longest_stay_s']:.1f} s ({best['subject']} seed {int(best['seed'])}) "
               f"of {need:.3g} s asked; {int(entering.sum())} of {len(entering)} subjects enter the success set")
    if best["longest_stay_s"] >= need:
        return Verdict("reproduces", "", numbers)
    if entering.any():
        return Verdict("partly", "the pole reaches the upright but no reconstruction holds it", numbers)
    return Verdict("does not reproduce", "no reconstruction enters the success set", numbers)


def robust(main: Verdict, replicate: Verdict | None) -> Verdict:
    """The reported verdict: the study's, or borderline (both verdicts, both numbers) if the replicate differs."""
    if replicate is None or replicate.word == main.word:
        return main
    return Verdict("borderline", f"{main.text()} in the study, {main.numbers}; {replicate.text()} in the replicate, "
                                 f"{replicate.numbers}", main.numbers)


def expert_cause(ex_runs: pd.DataFrame, duration: float) -> str:
    """The likely cause of the expert's shortfall, from its rows of runs.csv."""
    totals, stays = ex_runs["time_inside_s"].to_numpy(float), ex_runs["longest_stay_s"].to_numpy(float)
    if not len(totals):
        return "there is no expert reconstruction"
    if totals.max() == 0:
        return "the reconstruction never reaches the upright"
    if np.median(totals) > 2 * np.median(stays):
        return (f"the reconstructions reach the upright again and again (median time inside {np.median(totals):.1f} "
                f"s) but the median longest stay is {np.median(stays):.1f} s: they swing through rather than balance")
    return (f"the reconstructions reach the upright late (median first entry "
            f"{np.nanmedian(ex_runs['first_entry_s']):.1f} s) or stay briefly (median longest stay "
            f"{np.median(stays):.1f} s of the {SUSTAINED * duration:g} s asked)")


def negonly_cause(runs: pd.DataFrame | None, densities: pd.DataFrame | None, subjects: list[str],
                  negative_weight: float | None) -> str:
    """The likely cause of negonly's shortfall, from its definitions' densities (densities.csv) and what its
    reconstructions did (runs.csv): each clause is printed only where its numbers hold it."""
    r = _runs(runs, "negonly", subjects)
    d = densities[(densities["definition"] == "negonly") & densities["subject"].isin(subjects)] \
        if densities is not None and len(densities) else pd.DataFrame()
    if not len(r) or not len(d):
        return "no negonly reconstruction or definition to examine"
    top = float(d["theta_dot_max"].iloc[0])
    success, fast, rest = (float(d[c].median()) for c in ("success_x_uniform", "fast_x_uniform", "rest_x_uniform"))
    clauses = []
    level = 1 / (1 - negative_weight) if negative_weight is not None else None
    if level is not None and success < 1.5 * level:
        clauses.append(f"on the success set the negonly density is {success:.2f} x uniform (median over subjects), "
                       f"close to the uniform term alone ({level:g} x, i.e. 1 / (1 - gamma)): the failures never went "
                       "there, so the definition marks the upright no more than any other state they missed")
    if fast >= 0.5 * success:
        clauses.append(f"the outer third of the theta_dot box (|theta_dot| >= {FAST * top:g} rad/s) keeps "
                       f"{fast:.2f} x uniform, against {rest:.2f} x over the rest: {(1 - FAST) * fast:.0%} of the "
                       "density's mass lies where the pole spins fast")
    outside = d[(d["peak_theta"].abs() >= 0.4) | (d["peak_theta_dot"].abs() >= 0.75)]
    if len(outside) > len(d) / 2:
        clauses.append(f"its peak lies outside the success set for {len(outside)} of {len(d)} subjects (median at "
                       f"theta = {outside['peak_theta'].median():.2f} rad, theta_dot = "
                       f"{outside['peak_theta_dot'].median():.2f} rad/s, {outside['peak_x_uniform'].median():.2f} x "
                       "uniform)")
    spin, edge = float(r["fast_share"].median()), float(r["edge_share"].median())
    if spin >= 0.25:
        clauses.append(f"the reconstructions spend a median {spin:.0%} of the run at |theta_dot| >= "
                       f"{FAST * top:g} rad/s ({edge:.0%} at the box's edge, |theta_dot| >= {0.9 * top:g}): the "
                       "controller covers that mass by spinning the pole")
    if not clauses:
        return (f"the reconstructions do not stay in the success set (longest stay {r['longest_stay_s'].max():.1f} s), "
                "and none of the density checks explains it")
    return "; ".join(clauses)


def _bold_verdict(v: str) -> str:
    """The verdict's leading words in bold: "**partly** (...)"."""
    head, sep, rest = v.partition(" (")
    return f"**{head}**{sep}{rest}"


ARM_CHECKS = re.compile(r"^###\s.*what came out", re.IGNORECASE)


def arm_failures(arm_text: str) -> list[tuple[str, str, list[str]]]:
    """(title, verdict, causes) of each robot-arm claim marked **not met** in the arm summary: its own numbers,
    and the notes on the likely cause printed with them."""
    lines = arm_text.splitlines()
    start = next((i for i, s in enumerate(lines) if ARM_CHECKS.match(s)), None)
    if start is None:
        return []
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("#")), len(lines))
    section = lines[start + 1:end]
    notes = [s.strip() for s in section if s.strip() and not s.startswith("-")]
    failed, quoted = [], {}
    for s in section:
        for mark, verdict in (("not met", "does not reproduce"), ("partly met", "partly"),
                              ("not testable", "not testable")):
            if s.startswith("- ") and f"**{mark}**" in s:
                title, _, rest = s[2:].partition(f": **{mark}**")
                why = [f"the numbers: {rest.strip(' .()')}."]
                for n in notes:
                    if _mentions(n, title):   # a note shared by two claims is printed once, then referred to
                        why.append(f"likely cause: as for {quoted[n]} above." if n in quoted else
                                   "likely cause: " + re.sub(r"^Why [^.]*\.\s*", "", n))
                        quoted.setdefault(n, title)
                failed.append((f"robot arm: {title}", verdict, why))
    return failed


def arm_section(arm_text: str) -> str:
    """The arm summary to append below the claims: each cause note that the claims quote replaced by a pointer
    to them, so that a paragraph is printed once."""
    notes = {n for _, _, why in arm_failures(arm_text) for n in why if n.startswith("likely cause: ")
             and not n.startswith("likely cause: as for ")}
    out = []
    for line in arm_text.splitlines():
        m = re.match(r"^(Why [^.]*)\.\s*(.*)$", line)
        if m and "likely cause: " + m.group(2) in notes:
            line = f"{m.group(1)}: the likely cause under the claims that do not (fully) reproduce, above."
        out.append(line)
    return "\n".join(out)


def _mentions(note: str, title: str) -> bool:
    """Whether a cause note is about the claim: they share the task's name, and a note that opens "Why <name> ..."
    is about the claims that open with that name (posneg's own score, not the comparisons between definitions)."""
    words = {w for w in ("cleaning", "reaching", "tracking") if w in title.lower()}
    lead = re.match(r"Why (\S+)", note)
    return any(w in note.lower() for w in words) and (lead is None or title.startswith(lead.group(1)))




def _cell_test(claim: Claim, row) -> str:
    if claim.kind == "noninferiority":
        if not np.isfinite(_p(row, "t")):
            return f"non-inferiority: {row.note}"
        lead = "one-sided Wilcoxon" if row.lead == "wilcoxon" else f"one-sided t({row.df:.0f})"
        return (f"{lead} (Shapiro p = {_fmt(row.shapiro_p, 2)}), margin {_fmt(row.bound)} ({row.margin_share:.0%} "
                f"of the reference's {_fmt(row.effect)} over failure)")
    if not np.isfinite(_p(row, "t")):
        return f"{row.note or 'no test'}"
    lead = "Wilcoxon" if row.lead == "wilcoxon" else "paired t"
    return f"{lead} (Shapiro p = {_fmt(row.shapiro_p, 2)}); t({row.df:.0f}) = {row.t:.2f}"


def _cell_ci(claim: Claim, row) -> str:
    ci = (f" [{_fmt(row.ci_low)}, {_fmt(row.ci_high)}]" if np.isfinite(_p(row, "ci_low")) else "")
    level = "90 %" if claim.kind == "noninferiority" else "95 %"
    return f"{_fmt(row.mean_diff)}{ci}" + (f" ({level})" if ci else "")


def _cell_p(claim: Claim, row) -> str:
    p = row.p if claim.kind == "noninferiority" else row.p_lead
    return f"{_fmt(p, 2)} (Holm {_fmt(row.p_holm, 2)})"


def _claim_title(claim: Claim) -> str:
    a, b = claim.groups
    return f"{a} {'≥' if claim.kind == 'noninferiority' else '>'} {b}"


def _rep_cell(claim: Claim, rep: Verdict | None, row) -> str:
    if rep is None:
        return "none"
    return f"{rep.word}: {_fmt(row.mean_diff)}, Holm p = {_fmt(_p(row, 'p_holm'), 2)}"


def claim_rows(comparisons: pd.DataFrame, noninferiority: pd.DataFrame):
    """{claim: its row} of the tables (comparisons.csv for directions, noninferiority.csv for the others)."""
    rows = {}
    for table, kind in ((comparisons, "direction"), (noninferiority, "noninferiority")):
        by = {(r.comparison, r.outcome): r for r in table.itertuples(index=False)} if table is not None else {}
        for c in PAPER_CLAIMS:
            if c.kind == kind and (c.comparison, c.outcome) in by:
                rows[c] = by[(c.comparison, c.outcome)]
    return rows


def claim_verdict(claim: Claim, row) -> Verdict:
    return (noninferiority_verdict if claim.kind == "noninferiority" else direction_verdict)(claim, row)


def noninferiority_causes(claim: Claim, row, subjects: list[str]) -> list[str]:
    """What the non-inferiority row shows about a claim that does not fully reproduce."""
    a, b = claim.groups
    unit = " s" if claim.outcome == "success_time_s" else ""
    out = [f"mean {OUTCOME_NAMES[claim.outcome]}: {a} {_fmt(row.mean_a)}{unit}, {b} {_fmt(row.mean_b)}{unit}, the "
           f"failed attempts {_fmt(row.failures)}{unit}; margin {_fmt(row.margin)}{unit}."]
    if np.isfinite(_p(row, "share_needed")):
        out.append(f"non-inferiority at {ALPHA:g} (unadjusted) would need a margin of {row.share_needed:.0%} of the "
                   f"reference's advantage over failure (the margin is {row.margin_share:.0%}; noninferiority.csv).")
    n = int(row.n_pairs)
    if not np.isfinite(_p(row, "margin")):
        cause = row.note or "no margin"
    elif OUTCOMES[claim.outcome] * row.mean_diff < -row.margin:
        cause = (f"the {a} reconstructions fall short of the {b} by more than the margin: "
                 f"{_fmt(abs(row.mean_diff))}{unit} against {_fmt(row.margin)}{unit}")
    elif n < 10:
        cause = f"only {n} subjects: too few for the test to show non-inferiority (the paper had 24)"
    else:
        cause = "the estimate is within the margin but the subjects vary too much for the test to show it"
    return out + [f"likely cause: {cause}."]


def summary_markdown(name: str, subjects: list[str], comparisons: pd.DataFrame, noninferiority: pd.DataFrame,
                     values: pd.DataFrame, runs: pd.DataFrame | None, densities: pd.DataFrame | None,
                     duration: float, gap: float, negative_weight: float | None = None,
                     replicate: dict | None = None, arm_text: str = "", about: str = "") -> str:
    """The text of results/summary.md. replicate: {"comparisons", "noninferiority", "runs"} of the replicate
    (None: no replicate); arm_text: the arm section, appended (its unmet claims listed); about: what the study
    is (design, selection rule, participants, expert), printed under the title. A claim the study cannot test
    (too few pairs) gets no verdict and no cause: it is listed apart as untested, with why."""
    main_rows = claim_rows(comparisons, noninferiority)
    rep_rows = claim_rows(replicate["comparisons"], replicate["noninferiority"]) if replicate else {}
    margin = float(noninferiority["margin_share"].iloc[0]) if len(noninferiority) else None
    lines = ["| claim | outcome | the paper | the test that decides | ours: a − b [CI] | p (Holm) | BF10 "
             "| pairs (excl.) | replicate | verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
    failed = []
    for claim in PAPER_CLAIMS:
        row = main_rows.get(claim)
        if row is None:
            continue
        main = claim_verdict(claim, row)
        rep = claim_verdict(claim, rep_rows[claim]) if claim in rep_rows else None
        v = robust(main, rep)
        excl = f" ({row.n_excluded})" if hasattr(row, "n_excluded") else ""
        bf = _fmt(row.bf10, 3) if claim.kind == "direction" else "–"
        lines.append(f"| {_claim_title(claim)} | {OUTCOME_NAMES[claim.outcome]} | {claim.paper} | "
                     f"{_cell_test(claim, row)} | {_cell_ci(claim, row)} | {_cell_p(claim, row)} | {bf} | "
                     f"{row.n_pairs}{excl} | {_rep_cell(claim, rep, rep_rows.get(claim))} | "
                     f"{_bold_verdict(v.text())} |")
        if v.word != "reproduces":
            why = (noninferiority_causes(claim, row, subjects) if claim.kind == "noninferiority"
                   else causes(claim, row, values, subjects))
            failed.append((f"{_claim_title(claim)} ({claim.words}), {OUTCOME_NAMES[claim.outcome]}", v.text(), why))
    ex = robust(expert_verdict(runs, duration), expert_verdict(replicate["runs"], duration) if replicate else None)
    ng = robust(negonly_verdict(runs, subjects, duration),
                negonly_verdict(replicate["runs"], subjects, duration) if replicate else None)
    ex_runs = _runs(runs, "expert")
    ex_line = ("- The expert definition (3 expert demos) reconstructs a sustained inversion: "
               f"{_bold_verdict(ex.text())}. By seed " + "; ".join(
                   f"{int(r.seed)}: first entry {_fmt(r.first_entry_s)} s, longest stay {r.longest_stay_s:.1f} s, "
                   f"time inside {r.time_inside_s:.1f} s" for r in ex_runs.itertuples(index=False))
               + f" (of {duration:g} s; gaps < {gap:g} s merged; runs.csv).")
    if ex.word != "reproduces":
        failed.append(("the expert definition reconstructs a sustained inversion", ex.text(),
                       [f"likely cause: {expert_cause(ex_runs, duration)} (runs.csv)."]))
    ng_runs = _runs(runs, "negonly", subjects)
    ng_line = (f"- negonly alone can succeed, a held inversion: {_bold_verdict(ng.text())}. "
               + (f"{ng_runs.groupby('subject')['time_inside_s'].max().gt(0).sum()} of {ng_runs['subject'].nunique()} "
                  f"subjects' negonly reconstructions enter the success set; longest stay of any seed "
                  f"{ng_runs['longest_stay_s'].max():.1f} s, longest held to the end "
                  f"{ng_runs['final_stay_s'].max():.1f} s"
                  f" (of {duration:g} s; runs.csv)." if len(ng_runs) else "no negonly reconstruction."))
    if ng.word != "reproduces":
        failed.append(("negonly alone can succeed (a held inversion)", ng.text(),
                       [f"likely cause: {negonly_cause(runs, densities, subjects, negative_weight)} "
                        "(densities.csv, runs.csv)."]))
    failed += arm_failures(arm_text)
    rep_seeds = replicate.get("seeds") if replicate else None
    intro = (f"{len(subjects)} subjects; reconstructions of {duration:g} s from the hanging start"
             + (f"; the replicate reconstructs every definition again from other perturbed starts (seeds "
                f"{', '.join(map(str, rep_seeds))})" if rep_seeds else "; no replicate") + ". "
             "Differences are a − b; success time: higher is better, ergodic metric: lower is better. The paper "
             "prints an \"F\" beside each t test without naming the statistic, and no one reading fits its six "
             "pairs (a t of 0.24 gives p > 0.8 for any degrees of freedom, not the printed 0.06), so only its "
             "directions and p-values are compared. The numbers are in results/stats/ (comparisons.csv, "
             "noninferiority.csv, runs.csv, densities.csv; the replicate's under stats/replicate/).")
    untested = [(title, v) for title, v, _ in failed if v.startswith("not testable")]
    failed = [f for f in failed if not f[1].startswith("not testable")]
    out = [f"# Study summary: {name}", "", *([about, ""] if about else []), intro, "", "## Verdict rules", "", *rules(duration, gap, margin), "",
           "## The paper's tests and comparisons", "", *lines, "", "## The expert and negonly", "", ex_line, ng_line,
           "", "## Claims that do not (fully) reproduce, and likely causes", ""]
    if not failed:
        out.append("Every claim tested reproduces under the rules above." if untested else
                   "Every claim reproduces under the rules above.")
    for title, verdict_, why in failed:
        out.append(f"- **{title}**: {verdict_}.")
        out += [f"    - {c}" for c in why]
    if untested:
        out += ["", "## Claims this study cannot test", ""]
        out += [f"- {title}: {v.replace('not testable (', 'not tested (', 1)}." for title, v in untested]
    excluded = comparisons[comparisons["n_excluded"] > 0]
    if len(excluded):
        out += ["", "## Excluded subjects", ""]
        for r in excluded.drop_duplicates("comparison").itertuples(index=False):
            out.append(f"- {r.comparison}: {r.n_excluded} of {r.n_subjects} excluded ({r.excluded}).")
    text = "\n".join(out) + "\n"
    if arm_text:
        text += "\n" + arm_section(arm_text).strip("\n") + "\n"
    return text
