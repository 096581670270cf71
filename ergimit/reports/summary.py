"""results/summary.md: the study's numbers beside the paper's, and which of its claims reproduce.

The paper's claims and printed figures are those of §V.A-B (Kalinowska et al., ICRA 2021), as listed in
method.md §5; its printed "F" values read as Welch t statistics. Verdict rules, fixed before any result:
- "better" (posneg vs demos, posneg vs posonly): reproduces if the mean difference favours a and the
  Holm-adjusted paired p < ALPHA; "direction only" if it favours a without significance; else not.
- "at least as good" (posonly vs demos): reproduces unless b is significantly better (Holm p < ALPHA);
  "partly" where the paper also found a significant improvement and we do not.
- the expert definition reconstructs a sustained inversion: in the median seed the longest uninterrupted
  stay in the success set lasts at least SUSTAINED of the run.
- negonly can succeed: at least one subject's negonly reconstructions enter the success set (a success
  time above zero, the measure by which the negatives were unsuccessful); noted as brief when no subject's
  reaches SUSTAINED of the run.
For a claim that does not reproduce, the summary prints what the data show about why (likely causes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..stats import OUTCOMES

ALPHA = 0.05
SUSTAINED = 0.5   # fraction of the run


@dataclass(frozen=True)
class Claim:
    comparison: str
    outcome: str
    kind: str       # "better" or "at_least"
    F: float        # the paper's printed statistic
    p: float        # and its p-value

    @property
    def paper(self) -> str:
        return f"F = {self.F:g}, p = {self.p:g}"


PAPER_CLAIMS = (
    Claim("posonly_vs_demos", "success_time_s", "at_least", 0.24, 0.06),
    Claim("posonly_vs_demos", "ergodic_metric", "at_least", 0.68, 0.002),
    Claim("posneg_vs_demos", "success_time_s", "better", 9.07, 5.7e-10),
    Claim("posneg_vs_demos", "ergodic_metric", "better", 1.2, 3.8e-5),
    Claim("posneg_vs_posonly", "success_time_s", "better", 1.4, 4.9e-7),
    Claim("posneg_vs_posonly", "ergodic_metric", "better", 0.79, 0.003),
)
OUTCOME_NAMES = {"success_time_s": "success time", "ergodic_metric": "ergodic metric"}


def verdict(claim: Claim, row) -> str:
    """The claim's verdict under the module's rules, from one comparisons.csv row."""
    if not np.isfinite(row.p_holm):
        return "not testable (" + (row.note or f"{row.n_pairs} pairs") + ")"
    gain = OUTCOMES[claim.outcome] * row.mean_diff        # > 0: a is better
    significant = row.p_holm < ALPHA
    if claim.kind == "at_least":
        if gain < 0 and significant:
            return f"does not reproduce ({row.b} significantly better)"
        if gain > 0 and significant:
            return f"reproduces ({row.a} significantly better)"
        if claim.p < ALPHA:
            return f"partly ({row.a} not worse, but not significantly better as in the paper)"
        return "reproduces (no significant difference)"
    if gain > 0 and significant:
        return "reproduces"
    return "direction only (not significant)" if gain > 0 else f"does not reproduce ({row.a} not better)"


def longest_stay(intervals: list[tuple[float, float]]) -> float:
    return max((b - a for a, b in intervals), default=0.0)


def _fmt(v, digits=3) -> str:
    if v is None or not np.isfinite(v):
        return "n/a"
    return f"{v:.{digits}g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.2e}"


def _test(row) -> str:
    if not np.isfinite(row.t):
        return f"n = {row.n_pairs}; {row.note}"
    return f"t({row.df:.0f}) = {row.t:.2f}, p = {_fmt(row.p, 2)}, Holm p = {_fmt(row.p_holm, 2)}"


def causes(claim: Claim, row, values: pd.DataFrame, subjects: list[str]) -> list[str]:
    """What the per-subject values show about a comparison that does not reproduce, ending in the likely
    cause picked by fixed rules: too few pairs; reconstructions that never invert; demos (or b) already
    as good; or a difference too variable across subjects."""
    a, b = claim.comparison.split("_vs_")
    v = values[values["subject"].isin(subjects)]
    outcome = v[v["outcome"] == claim.outcome]
    success = v[v["outcome"] == "success_time_s"]
    unit = " s" if claim.outcome == "success_time_s" else ""
    out = [f"mean {OUTCOME_NAMES[claim.outcome]}: {a} {_fmt(outcome[a].mean())}{unit}, {b} "
           f"{_fmt(outcome[b].mean())}{unit} over {row.n_pairs} subjects (d_z = {_fmt(row.cohen_dz)})."]
    never = int((success[a].dropna() == 0).sum())
    n = int(success[a].notna().sum())
    if never:
        out.append(f"{never} of {n} subjects' {a} reconstructions never enter the success set.")
    gain = OUTCOMES[claim.outcome] * row.mean_diff if np.isfinite(row.mean_diff) else np.nan
    if row.n_pairs < 10:
        cause = f"only {row.n_pairs} subjects: too few for the test to detect an effect (the paper had 24)"
    elif n and never >= n / 3:
        cause = f"the controller does not invert the pole from many {a} definitions"
    elif np.isfinite(gain) and gain <= 0 and (a, b) == ("posonly", "demos"):
        cause = ("the posonly reconstructions reproduce the demos' own distribution over (theta, theta_dot), which "
                 "is what a posonly definition asks for, so they score like the demos (here "
                 f"{_fmt(success['demos'].mean())} s of success on average; the paper's Subject 6 averaged 5.6 s)")
    elif np.isfinite(gain) and gain <= 0:
        cause = f"the {b} are as good as the {a} reconstructions"
    else:
        cause = f"the difference favours {a} but varies too much across subjects to be significant"
    out.append(f"likely cause: {cause}.")
    return out


def expert_causes(stays: list[float], totals: list[float]) -> list[str]:
    """Why the expert's reconstruction is not a sustained inversion, from its stays in the success set."""
    if max(totals, default=0.0) == 0:
        return ["likely cause: the reconstruction never reaches the upright."]
    if np.median(totals) > 2 * np.median(stays):
        return ["likely cause: the reconstruction reaches the upright again and again but does not stay there "
                "(it swings through instead of balancing)."]
    return ["likely cause: the reconstruction reaches the upright late or briefly."]


def claims_table(comparisons: pd.DataFrame, values: pd.DataFrame, subjects: list[str]):
    """The table of the paper's six test claims, and (title, verdict, causes) of those that do not reproduce."""
    rows = {(r.comparison, r.outcome): r for r in comparisons.itertuples(index=False)}
    lines = ["| claim | outcome | paper | ours: paired | mean a − b [95% CI] | d_z | Wilcoxon p (r) "
             "| Welch t (df), p | pairs (excluded) | verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
    failed = []
    for claim in PAPER_CLAIMS:
        r = rows[(claim.comparison, claim.outcome)]
        v = verdict(claim, r)
        a, b = claim.comparison.split("_vs_")
        relation = "≥" if claim.kind == "at_least" else ">"
        if not v.startswith("reproduces"):
            failed.append((f"{a} {relation} {b}, {OUTCOME_NAMES[claim.outcome]}", v, causes(claim, r, values, subjects)))
        ci = f"[{_fmt(r.ci_low)}, {_fmt(r.ci_high)}]" if np.isfinite(r.ci_low) else ""
        lines.append(f"| {a} {relation} {b} | {OUTCOME_NAMES[claim.outcome]} | {claim.paper} | {_test(r)} | "
                     f"{_fmt(r.mean_diff)} {ci} | {_fmt(r.cohen_dz)} | {_fmt(r.wilcoxon_p, 2)} "
                     f"({_fmt(r.rank_biserial_r, 2)}) | {_fmt(r.welch_t)} ({_fmt(r.welch_df)}), {_fmt(r.welch_p, 2)} | "
                     f"{r.n_pairs} ({r.n_excluded}) | {v} |")
    return lines, failed


def expert_claim(expert_runs: dict[int, list[tuple[float, float]]], duration: float):
    """The expert line, and (title, verdict, causes) if the claim does not reproduce."""
    title = "the expert definition reconstructs a sustained inversion"
    if not expert_runs:
        return f"- {title}: not testable (no reconstruction of it).", (title, "not testable", [])
    stays = [longest_stay(iv) for _, iv in sorted(expert_runs.items())]
    totals = [sum(b - a for a, b in iv) for _, iv in sorted(expert_runs.items())]
    ok = float(np.median(stays)) >= SUSTAINED * duration
    verdict_ = "reproduces" if ok else "does not reproduce"
    line = (f"- The expert definition (3 expert demos) reconstructs a sustained inversion: {verdict_}. Longest stay "
            f"in the success set by seed: {', '.join(f'{x:.1f} s' for x in stays)}; total time inside: "
            f"{', '.join(f'{x:.1f} s' for x in totals)} of {duration:g} s (criterion: median longest stay "
            f"≥ {SUSTAINED:.0%} of the run).")
    return line, None if ok else (title, verdict_, expert_causes(stays, totals))


def negonly_claim(values: pd.DataFrame, subjects: list[str], duration: float):
    """The negonly line, and (title, verdict, causes) if the claim does not reproduce."""
    title = "negonly alone can succeed"
    neg = values[(values["outcome"] == "success_time_s") & values["subject"].isin(subjects)]["negonly"].dropna()
    if not len(neg):
        return f"- {title}: not testable (no negonly reconstruction).", (title, "not testable", [])
    inverting = int((neg > 0).sum())
    verdict_ = "reproduces" if inverting else "does not reproduce"
    brief = inverting and neg.max() < SUSTAINED * duration
    line = (f"- negonly alone can succeed: {verdict_}. {inverting} of {len(neg)} subjects' negonly reconstructions "
            f"enter the success set (mean over seeds > 0 s); their success times: mean {_fmt(neg.mean())} s, "
            f"largest {_fmt(neg.max())} s of {duration:g} s"
            + (" (brief passes through the success set, not a sustained inversion like the paper's example, "
               "inverted from t ≈ 20 s)." if brief else "."))
    return line, None if inverting else (title, verdict_, ["likely cause: the negonly definitions (uniform minus "
                                                          "the failures) give the controller no pull to the upright."])


def summary_markdown(name: str, subjects: list[str], comparisons: pd.DataFrame, values: pd.DataFrame,
                     expert_runs: dict[int, list[tuple[float, float]]], duration: float) -> str:
    """The text of results/summary.md; expert_runs: seed -> success intervals of the expert's reconstruction."""
    table, failed = claims_table(comparisons, values, subjects)
    expert_line, expert_failed = expert_claim(expert_runs, duration)
    negonly_line, negonly_failed = negonly_claim(values, subjects, duration)
    failed += [f for f in (expert_failed, negonly_failed) if f is not None]
    lines = [f"# Study summary: {name}", "",
             f"{len(subjects)} subjects; reconstructions of {duration:g} s from the hanging start. Our paired t "
             "(same subjects), Holm-adjusted over the 8 tests of stats/comparisons.csv, with the Welch t beside it "
             "(how the paper's printed \"F\" values read, method.md §5). Differences are a − b; success time: higher "
             "is better, ergodic metric: lower is better. Verdict rules: ergimit/reports/summary.py.", "",
             *table, "", "## The expert and negonly", "", expert_line, negonly_line, "",
             "## Claims that do not reproduce, and likely causes", ""]
    if not failed:
        lines.append("Every claim reproduces under the rules above.")
    for title, verdict_, why in failed:
        lines.append(f"- **{title}**: {verdict_}.")
        lines += [f"  - {c}" for c in why]
    excluded = comparisons[comparisons["n_excluded"] > 0]
    if len(excluded):
        lines += ["", "## Excluded subjects", ""]
        for r in excluded.drop_duplicates("comparison").itertuples(index=False):
            lines.append(f"- {r.comparison}: {r.n_excluded} of {r.n_subjects} excluded ({r.excluded}).")
    return "\n".join(lines) + "\n"
