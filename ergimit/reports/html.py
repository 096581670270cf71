"""HTML pages of the study: one a subject (its demos, definitions, reconstructions, numbers, notes) and an
index. Pages are self-contained (figures embedded as PNG data), script-free and deterministic, so they
open anywhere a results folder is copied to."""

from __future__ import annotations

import base64
import html
from pathlib import Path

import numpy as np
import pandas as pd

from ..stats import COMPARISONS
from ..study.select import EXPERT, Selection

STYLE = """
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222;
       padding: 0 1em; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f2f2f2; } td.text, th.text { text-align: left; }
img { max-width: 100%; height: auto; display: block; margin: 0.6em 0; border: 1px solid #eee; }
.note { background: #fff4d6; border-left: 4px solid #e0a800; padding: 0.5em 0.9em; margin: 0.6em 0; }
.wide table { font-size: 0.8em; } .wide td { white-space: nowrap; } .wide td:last-child { white-space: normal; min-width: 16em; }
.muted { color: #777; } pre { background: #f7f7f7; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
"""

OUTCOMES = {"success_time_s": "success time (s)", "ergodic_metric": "ergodic metric"}
DEFINITION_ORDER = ("posonly", "negonly", "posneg", "expert")


def esc(value) -> str:
    return html.escape(str(value))


def number(value, digits: int = 3) -> str:
    """A float for a table cell: 3 significant digits, '–' for a missing value."""
    if value is None or (isinstance(value, (float, np.floating)) and not np.isfinite(value)):
        return "–"
    if isinstance(value, (int, np.integer)):
        return str(value)
    v = float(value)
    return f"{v:.{digits}g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.2e}"


def image(path: str | Path, alt: str) -> str:
    """An <img> with the PNG embedded as a data URI."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{esc(alt)}" src="data:image/png;base64,{data}">'


def table(header: list[str], rows: list[list[str]], text_columns: int = 1) -> str:
    """A table of already formatted cells; the first `text_columns` are left-aligned."""
    def cells(tag, row):
        return "".join(f'<{tag}{" class=text" if i < text_columns else ""}>{c}</{tag}>' for i, c in enumerate(row))
    body = "".join(f"<tr>{cells('td', r)}</tr>" for r in rows)
    return f"<table><thead><tr>{cells('th', header)}</tr></thead><tbody>{body}</tbody></table>"


def page(title: str, body: str) -> str:
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<title>{esc(title)}</title>\n'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">\n<style>{STYLE}</style>\n'
            f"</head>\n<body>\n{body}\n</body>\n</html>\n")


def notes_html(selection: Selection) -> str:
    """The subject's shortfalls and the definitions skipped because of them, as highlighted notes."""
    out = []
    for name, reason in selection.definitions().items():
        if reason is not None:
            out.append(f'<div class="note"><b>{esc(name)} skipped</b>: {esc(reason)}. This subject is left out '
                       f"of the comparisons that need {esc(name)} (counted as excluded in the statistics).</div>")
    return "\n".join(out)


def subject_page(selection: Selection, metrics: pd.DataFrame, figures: list[str | Path]) -> str:
    """One subject's page: notes, demonstrations, definitions and reconstructions with their numbers."""
    s = selection.subject
    m = metrics[metrics["subject"] == s]
    demo_rows = []
    for role, source in (("positive", "demo_pos"), ("negative", "demo_neg")):
        for a in selection.demos(role):
            r = m[(m["source"] == source) & (m["item"] == a.item)]
            demo_rows.append([esc(role), esc(a.item), esc(selection.rules[role]), str(a.set), str(a.attempt),
                              number(a.success_time_s), number(r["ergodic_metric"].iloc[0]) if len(r) else "–"])
    demos_mean = m[m["source"] == "demo_pos"][list(OUTCOMES)].mean()
    rec_rows = []
    for name in DEFINITION_ORDER:
        r = m[m["source"] == name]
        if not len(r):
            continue
        seeds = ", ".join(f"{esc(i)}: {number(v)}" for i, v in zip(r["item"], r["success_time_s"]))
        mean = r[list(OUTCOMES)].mean()
        rec_rows.append([esc(name), seeds, number(mean["success_time_s"]), number(mean["ergodic_metric"]),
                         number(mean["success_time_s"] - demos_mean["success_time_s"]),
                         number(mean["ergodic_metric"] - demos_mean["ergodic_metric"])])
    body = ['<p><a href="index.html">&larr; all subjects</a></p>', f"<h1>Subject {esc(s)}</h1>",
            notes_html(selection), "<h2>Demonstrations</h2>",
            "<p>The selected attempts (positives: the best of their set by success time; negatives: unsuccessful "
            "attempts), each scored against the true task (the upright).</p>" if demo_rows else
            '<p class="muted">No demonstrations were selected.</p>']
    if demo_rows:
        body.append(table(["role", "attempt", "rule", "set", "no.", "success time (s)", "ergodic metric"],
                          demo_rows, text_columns=3))
    body.append(image(figures[0], f"{s}: selected demonstrations"))
    body.append("<h2>Task definitions and reconstructions</h2>")
    body.append(image(figures[1], f"{s}: task definitions and reconstructions"))
    if rec_rows:
        body.append("<p>Each definition is reconstructed by ergodic SAC from the hanging start once a seed; its "
                    "value is the mean over seeds, compared with the mean of the subject's positive demos "
                    "(difference: reconstruction minus demos; success time higher is better, ergodic metric lower "
                    "is better).</p>")
        body.append(table(["definition", "success time by seed (s)", "mean success time (s)", "mean ergodic metric",
                           "success time vs demos (s)", "ergodic metric vs demos"], rec_rows, text_columns=2))
    else:
        body.append('<p class="muted">No task definition could be learned, so nothing was reconstructed.</p>')
    return page(f"{s}: ergimit study", "\n".join(body))


def comparisons_html(comparisons: pd.DataFrame) -> str:
    rows = []
    for r in comparisons.itertuples(index=False):
        ci = f" [{number(r.ci_low)}, {number(r.ci_high)}]" if np.isfinite(r.ci_low) else ""
        t = f"{number(r.t)} ({number(r.df)})" if np.isfinite(r.t) else "–"
        welch = f"{number(r.welch_t)} ({number(r.welch_df)})" if np.isfinite(r.welch_t) else "–"
        rows.append([esc(r.comparison), esc(OUTCOMES.get(r.outcome, r.outcome)), esc(r.better),
                     f"{r.n_pairs} ({r.n_excluded})", number(r.mean_diff) + ci, t, number(r.p), number(r.p_holm),
                     number(r.cohen_dz), number(r.wilcoxon_W), number(r.wilcoxon_p), number(r.rank_biserial_r),
                     welch, number(r.welch_p),
                     esc("; ".join(x for x in (r.excluded, r.note) if isinstance(x, str) and x))])
    header = ["comparison (a vs b)", "outcome", "better", "pairs (excluded)", "mean a − b [95% CI]", "paired t (df)",
              "p", "p Holm", "d_z", "Wilcoxon W", "p", "rank-biserial r", "Welch t (df)", "p", "notes"]
    return f'<div class="wide" style="overflow-x: auto">{table(header, rows, text_columns=2)}</div>'


def index_page(title: str, selections: list[Selection], values: pd.DataFrame, comparisons: pd.DataFrame,
               figures: list[str | Path], summary: str) -> str:
    """The study's front page: Fig. 4 and the tests, Figs. 2-3, every subject with a link and its notes."""
    subjects = [sel.subject for sel in selections]
    st = values[values["outcome"] == "success_time_s"].set_index("subject")
    groups = ["demos", "posonly", "negonly", "posneg", "expert"]
    rows = []
    for sel in selections:
        s = sel.subject
        cells = [number(st.loc[s, g]) if s in st.index else "–" for g in groups]
        skipped = [f"{n} skipped: {r}" for n, r in sel.definitions().items() if r]
        rows.append([f'<a href="{esc(s)}.html">{esc(s)}</a>'] + cells + [esc("; ".join(skipped))])
    excluded = [sel.subject for sel in selections if sel.subject != EXPERT and any(sel.definitions().values())]
    names = ", ".join(name for name, _, _ in COMPARISONS)
    body = [f"<h1>{esc(title)}</h1>",
            f"<p>{len([s for s in subjects if s != EXPERT])} subjects and the expert. Comparisons: {esc(names)}; "
            "paired t over subjects, Holm-adjusted over the table, with the Wilcoxon signed-rank test and the "
            "Welch t (for comparison with the paper's printed figures).</p>"]
    if excluded:
        body.append(f'<div class="note">{len(excluded)} subject(s) lack demonstrations for some definitions and are '
                    f"left out of the comparisons that need them: {esc(', '.join(excluded))} (see their pages).</div>")
    body += ["<h2>Reconstructions vs demonstrations (Fig. 4)</h2>", image(figures[0], "Fig. 4: all subjects"),
             comparisons_html(comparisons),
             "<h2>Expert task definition (Fig. 2)</h2>", image(figures[1], "Fig. 2: expert definition"),
             "<h2>One subject's definitions (Fig. 3)</h2>", image(figures[2], "Fig. 3: one subject"),
             "<h2>Subjects</h2><p>Mean success time (s) of each group; follow a subject for its page.</p>",
             table(["subject", "demos", "posonly", "negonly", "posneg", "expert", "notes"], rows, text_columns=1),
             "<h2>Summary: our numbers beside the paper's</h2>", f"<pre>{esc(summary)}</pre>"]
    return page(title, "\n".join(body))
