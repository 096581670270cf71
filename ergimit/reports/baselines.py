"""The summary's paragraph on the baselines: what ergodic imitation buys over the field's standard learners.

Verdict rule (printed with the paragraph), per claim "a beats b" over both outcomes, from the rows of
stats/baselines.csv: **holds** if a is better on both outcomes with a Holm-adjusted paired p < alpha;
**partly** if a is ahead on both outcomes in direction but significant on at most one of them (the claim
holds in direction, not in size); **does not hold** otherwise (b ahead on an outcome), and the paragraph
says so in words when b is significantly better; **not tested** when fewer than 2 subjects have both values. Everything the baselines achieve is written
out, where they beat the ergodic definitions included.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:   # the report pages import this module for its caption, without the statistics stack
    import pandas as pd

NAMES = {"bc": "behaviour cloning (bc)", "bc-knn": "k-nearest neighbours (bc-knn)",
         "bc-neg": "behaviour cloning with the negatives' hinge (bc-neg)", "posneg": "posneg", "posonly": "posonly"}
OUTCOME_WORDS = {"success_time_s": "success time", "ergodic_metric": "ergodic metric"}


def _fmt(v, digits=3) -> str:
    return "n/a" if v is None or not np.isfinite(v) else f"{v:.{digits}g}"


def claim_verdict(rows: pd.DataFrame, alpha: float = 0.05) -> tuple[str, list[str]]:
    """(verdict, per-outcome judgements) of "a beats b" from its two rows (module docstring)."""
    from ..stats.baselines import judge

    judged = [judge(r, alpha) for _, r in rows.iterrows()]
    if all(j == "no test" for j in judged):
        return "not tested", judged
    if all(j == "a better" for j in judged):
        return "holds", judged
    if all(j.startswith("a ") for j in judged):
        return "partly", judged
    return "does not hold", judged


def means_lines(values: pd.DataFrame, subjects: list[str]) -> list[str]:
    """What every method achieves: its mean over `subjects` per outcome, and the expert's values (if any)."""
    from ..stats.baselines import METHODS

    lines = []
    for who, rows in (("Means over the study's subjects", values[values["subject"].isin(subjects)]),
                      ("The expert (its definition's 3 demonstrations)", values[values["subject"] == "expert"])):
        if rows.empty:
            continue
        cells = []
        for outcome in OUTCOME_WORDS:
            v = rows[rows["outcome"] == outcome]
            cells.append(f"{OUTCOME_WORDS[outcome]}: " + ", ".join(
                f"{m} {_fmt(v[m].mean())}" for m in METHODS + ("expert",) if m in v and v[m].notna().any()))
        lines.append(f"- {who}: " + "; ".join(cells) + ".")
    return lines


def baselines_paragraph(table: pd.DataFrame, alpha: float = 0.05, duration: float | None = None,
                        means: list[str] = ()) -> str:
    """Markdown section: the verdict rule, each claim's verdict with its numbers, and (means) what every
    method achieved."""
    from ..stats.baselines import BASELINE_COMPARISONS

    lines = ["## The standard learners from the same demonstrations", "",
             "Beside the task definitions, the field's standard learners were trained on exactly the "
             "demonstrations each definition is learned from (bc and bc-knn: posonly's positives; bc-neg: "
             "posneg's positives and negatives) and run closed loop from the same hanging starts, seeds, plant "
             "and limits as the reconstructions" + (f" ({duration:g} s)" if duration else "") + ". Paired over "
             "subjects (means over seeds), Holm-adjusted over the "
             f"{len(table)} tests of stats/baselines.csv (a family of its own).", "",
             f"Verdict rule: \"a beats b\" **holds** if a is better on both outcomes (success time higher, "
             f"ergodic metric lower) with Holm-adjusted paired p < {alpha:g}; **partly** if a is ahead on both "
             f"in direction but significantly so on at most one; **does not hold** otherwise; **not tested** with fewer "
             f"than 2 subjects that have both.", ""]
    for name, a, b in BASELINE_COMPARISONS:
        rows = table[table["comparison"] == name]
        if rows.empty:
            continue
        verdict, judged = claim_verdict(rows, alpha)
        title = "negatives help behaviour cloning (bc-neg beats bc)" if name == "bc-neg_vs_bc" else \
            f"{a} beats {NAMES.get(b, b)}"
        if verdict == "not tested":
            n = int(rows["n_pairs"].max())
            lines.append(f"- **{title}**: **not tested**: {n} subject{'s' if n != 1 else ''} with both values "
                         "(the tests need at least 2).")
            continue
        parts = []
        for (_, r), j in zip(rows.iterrows(), judged):
            parts.append(f"{OUTCOME_WORDS.get(r['outcome'], r['outcome'])} {_fmt(r['mean_a'])} vs {_fmt(r['mean_b'])} "
                         f"(diff {_fmt(r['mean_diff'])}, 95 % CI {_fmt(r['ci_low'])} to {_fmt(r['ci_high'])}, "
                         f"p_holm {_fmt(r['p_holm'])}, n = {int(r['n_pairs'])})")
        reversed_ = [OUTCOME_WORDS.get(r["outcome"], r["outcome"]) for (_, r), j in zip(rows.iterrows(), judged)
                     if j == "b better"]
        line = f"- **{title}**: **{verdict}**; " + "; ".join(parts) + "."
        if reversed_:
            line += f" {NAMES.get(b, b).capitalize()} is significantly better on {' and '.join(reversed_)}."
        lines.append(line)
    if means:
        lines += ["", *means]
    excluded = table[table["n_excluded"] > 0]
    if len(excluded):
        lines += [""] + [f"- {r.comparison}: {r.n_excluded} of {r.n_subjects} subjects excluded ({r.excluded})."
                         for r in excluded.drop_duplicates("comparison").itertuples(index=False)]
    return "\n".join(lines) + "\n"
