"""results/summary.md: the study's numbers beside the paper's, which of its claims reproduce, and why not.

The paper's claims and printed figures are those of §V.A-B of Kalinowska et al. (ICRA 2021); its printed
"F" values read as Welch t statistics. The verdict rules (RULES, printed in the summary beside the verdicts)
are fixed before any result; every likely cause is argued from the study's own numbers.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..stats import OUTCOMES

ALPHA = 0.05
SUSTAINED = 0.5       # fraction of the run: a "sustained inversion" stays this long in the success set
NEGONLY_HOLD = 0.25   # fraction of the run: negonly "succeeds" if a reconstruction stays this long (paper: ~1/3)
POWER = 0.8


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


def rules(duration: float, gap: float) -> list[str]:
    """The verdict rules, as printed in the summary."""
    return [
        f"- \"a better than b\": **reproduces** if the mean difference favours a and the Holm-adjusted paired p "
        f"< {ALPHA:g}; **partly** if it favours a without significance (the direction of the paper, not its "
        "size); else **does not reproduce**.",
        f"- \"a at least as good as b\": **does not reproduce** if b is significantly better (Holm p < {ALPHA:g}); "
        "**partly** where the paper found a significant improvement and we find none; else **reproduces**.",
        f"- Stays in the success set: stretches inside it separated by less than {gap:g} s outside are merged "
        "into one stay (a blip of a few samples does not end a balance); time inside is the success time, "
        "unmerged.",
        f"- The expert definition reconstructs a sustained inversion: **reproduces** if the median seed's longest "
        f"stay lasts at least {SUSTAINED:.0%} of the run ({SUSTAINED * duration:g} s); **partly** if some seed's "
        "does; else **does not reproduce**.",
        f"- negonly alone can succeed: **reproduces** if at least one subject's negonly reconstruction stays "
        f"{NEGONLY_HOLD:.0%} of the run ({NEGONLY_HOLD * duration:g} s; the paper's example is inverted for the "
        "last third of its run); **partly** if some enter the success set but none stays that long; else "
        "**does not reproduce**.",
        "- Robot-arm claims: met or not met by the thresholds stated with each of them below; a claim of two parts "
        "(keeps clear of the object, and scores enough) is **partly** met when only the first holds.",
    ]


def _fmt(v, digits=3) -> str:
    if v is None or not np.isfinite(v):
        return "n/a"
    return f"{v:.{digits}g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.2e}"


def verdict(claim: Claim, row) -> str:
    """The claim's verdict under RULES, from one comparisons.csv row."""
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
    return "partly (direction as in the paper, not significant)" if gain > 0 else f"does not reproduce ({row.a} not better)"


def _test(row) -> str:
    if not np.isfinite(row.t):
        return f"n = {row.n_pairs}; {row.note}"
    return f"t({row.df:.0f}) = {row.t:.2f}, p = {_fmt(row.p, 2)}, Holm p = {_fmt(row.p_holm, 2)}"


def detectable_dz(n: int) -> float:
    """The smallest d_z a two-sided paired t test over n subjects detects with POWER at ALPHA."""
    from statsmodels.stats.power import TTestPower

    if n < 3:
        return float("nan")
    return float(TTestPower().solve_power(nobs=n, alpha=ALPHA, power=POWER, alternative="two-sided"))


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


def _bold_verdict(v: str) -> str:
    """The verdict's leading words in bold: "**partly** (...)"."""
    head, sep, rest = v.partition(" (")
    return f"**{head}**{sep}{rest}"


def claims_table(comparisons: pd.DataFrame, values: pd.DataFrame, subjects: list[str]):
    """The table of the paper's six test claims, and (title, verdict, causes) of those that do not reproduce."""
    rows = {(r.comparison, r.outcome): r for r in comparisons.itertuples(index=False)}
    lines = ["| claim | outcome | paper | ours: paired | mean a − b [95% CI] | d_z | Wilcoxon p (r) "
             "| Welch t (df), p | pairs (excl.) | verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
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
                     f"{r.n_pairs} ({r.n_excluded}) | {_bold_verdict(v)} |")
    return lines, failed


def expert_claim(expert: dict[int, dict], duration: float, gap: float):
    """The expert line, and (title, verdict, causes) if the claim does not reproduce; expert: seed -> stays()."""
    title = "the expert definition reconstructs a sustained inversion"
    if not expert:
        return f"- {title}: not testable (no reconstruction of it).", (title, "not testable", [])
    seeds = sorted(expert)
    stays = [expert[s]["longest_stay_s"] for s in seeds]
    totals = [expert[s]["time_inside_s"] for s in seeds]
    firsts = [expert[s]["first_entry_s"] for s in seeds]
    need = SUSTAINED * duration
    verdict_ = ("reproduces" if np.median(stays) >= need else "partly" if max(stays) >= need
                else "does not reproduce")
    line = (f"- The expert definition (3 expert demos) reconstructs a sustained inversion: **{verdict_}**. By seed "
            + "; ".join(f"{s}: first entry {_fmt(f)} s, longest stay {x:.1f} s, time inside {t:.1f} s"
                        for s, f, x, t in zip(seeds, firsts, stays, totals))
            + f" (of {duration:g} s; gaps < {gap:g} s merged).")
    if verdict_ == "reproduces":
        return line, None
    if max(totals) == 0:
        why = "the reconstruction never reaches the upright"
    elif np.median(totals) > 2 * np.median(stays):
        why = (f"the reconstructions reach the upright again and again (median time inside {np.median(totals):.1f} s) "
               f"but the median longest stay is {np.median(stays):.1f} s: they swing through rather than balance")
    else:
        why = (f"the reconstructions reach the upright late (median first entry {np.nanmedian(firsts):.1f} s) or "
               f"stay briefly (median longest stay {np.median(stays):.1f} s of the {need:g} s asked)")
    return line, (title, verdict_, [f"likely cause: {why}."])


def negonly_claim(negonly: dict[str, list[float]], values: pd.DataFrame, subjects: list[str], duration: float):
    """The negonly line, and (title, verdict, causes) if it does not reproduce; negonly: subject -> longest stay
    of each seed (gaps merged)."""
    title = "negonly alone can succeed"
    neg = values[(values["outcome"] == "success_time_s") & values["subject"].isin(subjects)].set_index("subject")
    neg = neg["negonly"].dropna() if "negonly" in neg else pd.Series(dtype=float)
    if not len(neg):
        return f"- {title}: not testable (no negonly reconstruction).", (title, "not testable", [])
    inverting = int((neg > 0).sum())
    best = {s: max(v, default=0.0) for s, v in negonly.items() if s in neg.index}
    top = max(best, key=lambda s: (best[s], s)) if best else None
    need = NEGONLY_HOLD * duration
    verdict_ = ("reproduces" if top is not None and best[top] >= need else "partly" if inverting
                else "does not reproduce")
    line = (f"- negonly alone can succeed: **{verdict_}**. {inverting} of {len(neg)} subjects' negonly reconstructions "
            f"enter the success set; mean success time {_fmt(neg.mean())} s, largest {_fmt(neg.max())} s of "
            f"{duration:g} s" + (f"; longest stay of any seed {best[top]:.1f} s ({top})." if top else "."))
    if verdict_ == "reproduces":
        return line, None
    demos = values[(values["outcome"] == "success_time_s") & values["subject"].isin(neg.index)]
    if inverting:
        why = (f"the negonly definitions (uniform minus the failures) push the state away from where the failures "
               f"went but give no pull to the upright: the reconstructions pass through the success set "
               f"(longest stay {best[top]:.1f} s) without staying; the subjects' own demos spend "
               f"{_fmt(demos['demos'].mean())} s inside on average")
    else:
        why = "the negonly definitions give the controller no pull to the upright: no reconstruction enters the set"
    return line, (title, verdict_, [f"likely cause: {why}."])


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
    failed = []
    for s in section:
        for mark, verdict in (("not met", "does not reproduce"), ("partly met", "partly")):
            if s.startswith("- ") and f"**{mark}**" in s:
                title, _, rest = s[2:].partition(f": **{mark}**")
                why = [f"the numbers: {rest.strip(' .()')}."] + [
                    "likely cause: " + re.sub(r"^Why [^.]*\.\s*", "", n) for n in notes if _mentions(n, title)]
                failed.append((f"robot arm: {title}", verdict, why))
    return failed


def _mentions(note: str, title: str) -> bool:
    """Whether a cause note is about the claim (they share the task's name)."""
    words = {w for w in ("cleaning", "reaching", "tracking") if w in title.lower()}
    return any(w in note.lower() for w in words)


def summary_markdown(name: str, subjects: list[str], comparisons: pd.DataFrame, values: pd.DataFrame,
                     expert: dict[int, dict], negonly: dict[str, list[float]], duration: float, gap: float,
                     arm_text: str = "", about: str = "") -> str:
    """The text of results/summary.md; expert: seed -> stays() of the expert's reconstructions; negonly:
    subject -> longest stays of its negonly reconstructions; arm_text: the arm section, appended; about: what
    the study is (design, selection rule, participants, expert), printed under the title. A claim the study
    cannot test (too few pairs) gets no verdict and no cause: it is listed as untested, with why."""
    table, failed = claims_table(comparisons, values, subjects)
    untested = [(title, v) for title, v, _ in failed if v.startswith("not testable")]
    failed = [f for f in failed if not f[1].startswith("not testable")]
    expert_line, expert_failed = expert_claim(expert, duration, gap)
    negonly_line, negonly_failed = negonly_claim(negonly, values, subjects, duration)
    failed += [f for f in (expert_failed, negonly_failed) if f is not None]
    failed += arm_failures(arm_text)
    lines = [f"# Study summary: {name}", "", *([about, ""] if about else []),
             f"{len(subjects)} subjects; reconstructions of {duration:g} s from the hanging start. Our paired t "
             "(same subjects), Holm-adjusted over the 8 tests of the comparisons table, with the Welch t beside it "
             "(how the paper's printed \"F\" values read). Differences are a − b; success time: higher is better, "
             "ergodic metric: lower is better.", "",
             "## Verdict rules", "", *rules(duration, gap), "",
             "## The paper's tests", "", *table, "", "## The expert and negonly", "", expert_line, negonly_line, "",
             "## Claims that do not (fully) reproduce, and likely causes", ""]
    if not failed:
        lines.append("Every claim tested reproduces under the rules above." if untested else
                     "Every claim reproduces under the rules above.")
    for title, verdict_, why in failed:
        lines.append(f"- **{title}**: {verdict_}.")
        lines += [f"    - {c}" for c in why]
    if untested:
        lines += ["", "## Claims this study cannot test", ""]
        lines += [f"- {title}: {v.replace('not testable (', 'not tested (', 1)}." for title, v in untested]
    excluded = comparisons[comparisons["n_excluded"] > 0]
    if len(excluded):
        lines += ["", "## Excluded subjects", ""]
        for r in excluded.drop_duplicates("comparison").itertuples(index=False):
            lines.append(f"- {r.comparison}: {r.n_excluded} of {r.n_subjects} excluded ({r.excluded}).")
    text = "\n".join(lines) + "\n"
    if arm_text:
        text += "\n" + arm_text.strip("\n") + "\n"
    return text
