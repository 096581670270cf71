"""HTML pages of the study: one a subject (its demos, definitions, reconstructions and their numbers, notes)
and an index (which study, whose participants, the summary, every figure, the statistics tables, the
calibration, the subjects). Pages are self-contained (figures embedded as PNG data), script-free and
deterministic, so they open anywhere a results folder is copied to; they read at laptop width (1280 px)
without horizontal scrolling."""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import registry
from ..study.select import EXPERT, Selection

if TYPE_CHECKING:
    import pandas as pd

STYLE = """
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 1.2em auto; max-width: 1180px; color: #222;
       padding: 0 1em; line-height: 1.4; font-size: 15px; }
h1 { font-size: 1.55em; margin-bottom: 0.3em; } h2 { font-size: 1.25em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1.08em; margin-top: 1.2em; } h4, h5, h6 { font-size: 1em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.86em; max-width: 100%; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.45em; text-align: right; vertical-align: top;
         overflow-wrap: break-word; }
th { background: #f2f2f2; } td.text, th.text { text-align: left; }
.md table td, .md table th { text-align: left; }
table.wide { font-size: 0.78em; width: 100%; }
img { max-width: 100%; height: auto; display: block; margin: 0.6em 0; border: 1px solid #eee; }
figure { margin: 0.8em 0 1.4em 0; } figcaption { font-size: 0.9em; color: #444; max-width: 60em; }
.banner { background: #eef4fb; border-left: 5px solid #2A6FBB; padding: 0.6em 1em; margin: 0.8em 0; }
.banner.simulated { background: #fff4e5; border-left-color: #E07B00; }
.note { background: #fff4d6; border-left: 4px solid #e0a800; padding: 0.5em 0.9em; margin: 0.6em 0; }
nav { margin: 0.4em 0; } nav a { margin-right: 1.2em; }
.muted { color: #777; } code { font-size: 0.92em; }
"""

OUTCOMES = {name: o.label for name, o in registry.OUTCOMES.items()}
DEFINITION_ORDER = registry.ALL_DEFINITIONS
GROUPS = registry.SHOWN


def esc(value) -> str:
    return html.escape(str(value))


def _missing(value) -> bool:
    return value is None or (isinstance(value, (float, np.floating)) and not np.isfinite(value))


def number(value, digits: int = 3, scientific: bool | None = None) -> str:
    """A number for a table cell: 3 significant digits, '–' for a missing value; in scientific notation if
    `scientific`, or (None) if its size asks for it (below 1e-3 or from 1e3 on). A column of numbers takes
    one notation for all its cells (`format_column`)."""
    if _missing(value):
        return "–"
    if isinstance(value, (int, np.integer)):
        return str(value)
    v = float(value)
    if scientific is None:
        scientific = v != 0 and not 1e-3 <= abs(v) < 1e3
    return f"{v:.{digits - 1}e}" if scientific else f"{v:.{digits}g}"


def format_column(values) -> list[str]:
    """The cells of one column: text escaped, numbers in one notation (scientific for the whole column if any
    of its non-zero floats is below 1e-3 or from 1e3 on, so that 0.00161 never stands beside 5.32e-04)."""
    floats = [abs(float(v)) for v in values if isinstance(v, (float, np.floating)) and not _missing(v) and v != 0]
    scientific = any(not 1e-3 <= v < 1e3 for v in floats)
    return [esc(v) if isinstance(v, str) else number(v, scientific=scientific) for v in values]


def format_rows(rows: list[list]) -> list[list[str]]:
    """Rows of raw cells (text, numbers, None) formatted column by column (`format_column`)."""
    if not rows:
        return []
    columns = [format_column([r[i] for r in rows]) for i in range(len(rows[0]))]
    return [list(r) for r in zip(*columns)]


def image(path: str | Path, alt: str) -> str:
    """An <img> with the PNG embedded as a data URI."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{esc(alt)}" src="data:image/png;base64,{data}">'


def figure(path: str | Path, alt: str, caption: str, anchor: str = "") -> str:
    """An embedded figure with its caption (caption: HTML)."""
    ident = f' id="{esc(anchor)}"' if anchor else ""
    return f"<figure{ident}>{image(path, alt)}<figcaption>{caption}</figcaption></figure>"


def table(header: list[str], rows: list[list[str]], text_columns: int = 1, css: str = "") -> str:
    """A table of already formatted cells; the first `text_columns` are left-aligned."""
    def cells(tag, row):
        return "".join(f'<{tag}{" class=text" if i < text_columns else ""}>{c}</{tag}>' for i, c in enumerate(row))
    body = "".join(f"<tr>{cells('td', r)}</tr>" for r in rows)
    cls = f' class="{css}"' if css else ""
    return f"<table{cls}><thead><tr>{cells('th', header)}</tr></thead><tbody>{body}</tbody></table>"


def drop_empty_columns(header: list[str], rows: list[list[str]], keep: int = 1):
    """Header and rows without the columns (after the first `keep`) whose every cell is empty or '–'."""
    used = [i for i in range(len(header)) if i < keep or any(r[i] not in ("", "–") for r in rows)]
    return [header[i] for i in used], [[r[i] for i in used] for r in rows]


def page(title: str, body: str) -> str:
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<title>{esc(title)}</title>\n'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">\n<style>{STYLE}</style>\n'
            f"</head>\n<body>\n{body}\n</body>\n</html>\n")


def markdown_html(text: str, shift: int = 1) -> str:
    """Markdown (pipe tables, lists, emphasis) as HTML, headings moved `shift` levels down."""
    import markdown

    if shift:
        text = re.sub(r"^(#{1,5}) ", lambda m: "#" * (len(m.group(1)) + shift) + " ", text, flags=re.MULTILINE)
    body = markdown.markdown(text, extensions=["tables", "sane_lists"], output_format="html")
    return f'<div class="md">{body}</div>'


def banner(study: str, participants: str, calibration: dict | None, link: bool = True, who: str | None = None,
           expert: str | None = None, page_is_expert: bool = False) -> str:
    """Which study this is, whose participants it has (simulated: with the calibration's result; recorded: who,
    as the study's design says), and what the expert is (`expert`: simulated or recorded); on the expert's own
    page, that this page's subject is the expert."""
    expert_text = {"simulated": "The expert's demonstrations are <b>simulated</b>: an optimal controller's swing-ups, "
                                "not a person's.",
                   "recorded": "The expert's demonstrations are recordings from the expert study folder."}.get(expert, "")
    if page_is_expert and expert:
        lead = f"This page's subject is the expert, not one of the study's participants. {expert_text}"
        expert_text = ""
    else:
        lead = ""
    if participants == "simulated":
        met = sum(bool(t["met"]) for t in calibration["targets"]) if calibration else None
        calib = (f" The model was calibrated against a real operator's recordings: {met} of "
                 f"{len(calibration['targets'])} targets met"
                 + (' (<a href="index.html#calibration">calibration</a>).' if link else ".")) if calibration else ""
        people = (f"Its participants are <b>simulated</b>: ergimit's model of novice operators learning the cart-pole "
                  f"swing-up, not recordings of people.{calib}")
        return (f'<div class="banner simulated" id="banner"><b>Study {esc(study)}.</b> '
                + " ".join(x for x in (lead, people, expert_text) if x) + "</div>")
    people = ("Its participants are <b>recorded</b>: " + esc(who.rstrip(".")) + "." if who else
              "Its participants are the study's <b>own recorded participants</b> (their recordings in the study folder).")
    return (f'<div class="banner" id="banner"><b>Study {esc(study)}.</b> '
            + " ".join(x for x in (lead, people, expert_text) if x) + "</div>")


def notes_html(selection: Selection) -> str:
    """The subject's shortfalls and the definitions skipped because of them, as highlighted notes."""
    out = []
    for name, reason in selection.definitions().items():
        if reason is not None:
            out.append(f'<div class="note"><b>{esc(name)} skipped</b>: {esc(reason)}. This subject is left out '
                       f"of the comparisons that need {esc(name)} (counted as excluded in the statistics).</div>")
    return "\n".join(out)


def _stay_cells(row: dict | None) -> list:
    """First entry, longest stay and time inside (the success time) of a metrics.csv row."""
    if row is None:
        return [None, None, None]
    return [row.get("first_entry_s"), row.get("longest_stay_s"), row["success_time_s"]]


def _means(rows: list[dict]) -> dict:
    """{outcome: its mean over the rows, NaN skipped (NaN if none)}."""
    out = {}
    for o in OUTCOMES:
        v = np.array([r[o] for r in rows], dtype=float)
        n = int(np.count_nonzero(~np.isnan(v)))
        out[o] = float(np.where(np.isnan(v), 0.0, v).sum() / n) if n else float("nan")
    return out


def subject_page(selection: Selection, metrics: list[dict], figures: list[str | Path], neighbours=(None, None),
                 gap: float = 0.2, header: str = "") -> str:
    """One subject's page: notes, demonstrations, definitions and reconstructions with their numbers.

    metrics: rows of metrics.csv (`read_metric_rows`), whose stays (first entry, longest stay with gaps
    shorter than `gap` merged) the tables show; neighbours: the previous and next subjects' names (or None);
    header: the study's banner."""
    s = selection.subject
    m = [r for r in metrics if r["subject"] == s]
    stay_header = ["first entry (s)", f"longest stay (s, gaps < {gap:g} s merged)", "time inside (s)"]
    demo_rows = []
    for role, source in (("positive", "demo_pos"), ("negative", "demo_neg")):
        for a in selection.demos(role):
            r = [x for x in m if x["source"] == source and x["item"] == a.item]
            demo_rows.append([role, a.item, int(a.set), int(a.attempt), *_stay_cells(r[0] if r else None),
                              r[0]["ergodic_metric"] if r else None])
    demos_mean = _means([x for x in m if x["source"] == "demo_pos"])
    seed_rows, rec_rows = [], []
    for name in DEFINITION_ORDER:
        r = [x for x in m if x["source"] == name]
        if not r:
            continue
        for x in r:
            seed_rows.append([name, str(x["item"]), *_stay_cells(x), x["ergodic_metric"]])
        mean = _means(r)
        rec_rows.append([name, len(r), mean["success_time_s"], mean["ergodic_metric"],
                         mean["success_time_s"] - demos_mean["success_time_s"],
                         mean["ergodic_metric"] - demos_mean["ergodic_metric"]])
    prev, nxt = neighbours
    nav = ['<a href="index.html">&uarr; all subjects</a>',
           f'<a href="{esc(prev)}.html" rel="prev">&larr; {esc(prev)}</a>' if prev else "",
           f'<a href="{esc(nxt)}.html" rel="next">{esc(nxt)} &rarr;</a>' if nxt else ""]
    body = [f"<nav>{''.join(nav)}</nav>", f"<h1>Subject {esc(s)}</h1>", header, notes_html(selection),
            "<h2>Demonstrations</h2>"]
    if demo_rows:
        body.append("<p>The selected attempts (" + "; ".join(f"{esc(role)}: {esc(rule)}" for role, rule in
                                                          selection.rules.items()) + "), each scored against the "
                    "true task (the upright): when it first entered the success set, its longest stay there, its "
                    "time inside (the success time) and its ergodic metric (lower is better).</p>")
        body.append(table(["role", "attempt", "set", "no.", *stay_header, "ergodic metric"], format_rows(demo_rows),
                          text_columns=2))
    else:
        body.append('<p class="muted">No demonstrations were selected.</p>')
    body.append(registry_figure(figures[0], registry.FIGURES["subject_demos"], s))
    body.append("<h2>Task definitions and reconstructions</h2>")
    if seed_rows:
        body.append("<p>Each definition is reconstructed by ergodic SAC from the hanging start once a seed.</p>")
        body.append(table(["definition", "seed", *stay_header, "ergodic metric"], format_rows(seed_rows),
                          text_columns=2))
        body.append("<p>Means over seeds, against the mean of the subject's positive demos (reconstruction minus "
                    "demos; success time higher is better, ergodic metric lower is better).</p>")
        body.append(table(["definition", "seeds", "mean success time (s)", "mean ergodic metric",
                           "success time vs demos (s)", "ergodic metric vs demos"], format_rows(rec_rows),
                          text_columns=1))
    else:
        body.append('<p class="muted">No task definition could be learned, so nothing was reconstructed.</p>')
    body.append(registry_figure(figures[1], registry.FIGURES["subject_definitions"], s))
    return page(f"{s}: ergimit study", "\n".join(b for b in body if b))


def registry_figure(path: str | Path, entry: registry.Figure, subject: str | None = None) -> str:
    """A figure of the registry with its caption (for a per-subject figure, the subject's)."""
    alt = f"{subject}: {entry.title}" if subject else entry.title
    return figure(path, alt, esc(entry.caption_for(subject)))


MAX_INLINE_ROWS = 60   # longer tables (e.g. every attempt) are linked, not inlined
COLUMNS_PER_TABLE = 7  # a wider table is shown in groups of this many columns beside its keys

def csv_table(path: str | Path, out_dir: str | Path | None = None) -> str:
    """A CSV of results/stats/ as HTML tables with its title, caption and column descriptions (from the
    registry): a wide table in groups of columns (keys repeated), a very long one linked, so that each fits a
    laptop screen; every column in one number format."""
    import pandas as pd

    path = Path(path)
    frame = pd.read_csv(path, keep_default_na=False, na_values=[""])
    entry = registry.TABLES.get(path.stem)
    title, caption, columns = (entry.title, entry.caption, dict(entry.columns)) if entry else (path.stem, "", {})
    replicate = path.parent.name == "replicate"   # stats/replicate/: the same table of the replicate
    if replicate:
        title = f"Replicate (other perturbed starts): {title[0].lower()}{title[1:]}"
        caption = "The same table computed on the replicate: the same definitions reconstructed from other starts."
        columns = {}   # described with the study's table

    name = f"replicate/{path.name}" if replicate else path.name
    out = [f'<h3 id="stats-{"replicate-" if replicate else ""}{esc(path.stem)}">{esc(title)} '
           f'<span class="muted">({esc(name)})</span></h3>']
    if caption:
        out.append(f"<p>{esc(caption)}</p>")
    if frame.shape[0] > MAX_INLINE_ROWS:
        where = f"stats/{name}" if path.parent.name in ("stats", "replicate") else name
        out.append(f"<p>{frame.shape[0]} rows of {frame.shape[1]} columns: too long to read here; in {esc(where)} of "
                   "the results folder.</p>")
    else:
        # a wide table is split into column groups, each repeating the key columns, so each fits a laptop screen
        keys = [c for c in frame.columns[:2] if not pd.api.types.is_numeric_dtype(frame[c])] or [frame.columns[0]]
        rest = [c for c in frame.columns if c not in keys]
        cells = {c: format_column([None if v is None or (isinstance(v, float) and np.isnan(v)) else
                                   (int(v) if isinstance(v, (int, np.integer)) else v) for v in frame[c].tolist()])
                 for c in frame.columns}
        for i in range(0, len(rest), COLUMNS_PER_TABLE):
            part = keys + rest[i:i + COLUMNS_PER_TABLE]
            rows = [[cells[c][j] for c in part] for j in range(frame.shape[0])]
            out.append(table([esc(c) for c in part], rows, text_columns=len(keys),
                             css="wide" if len(part) > 6 else ""))
    if columns:
        out.append("<details><summary>Columns</summary><ul>" + "".join(
            f"<li><code>{esc(c)}</code>: {esc(d)}</li>" for c, d in columns.items()) + "</ul></details>")
    return "\n".join(out)


def calibration_html(calibration: dict, folder: Path) -> str:
    """The calibration of the simulated participants: the targets fixed in advance, and its figures."""
    values = format_column([t["value"] for t in calibration["targets"]])
    rows = [[esc(t["text"]), esc(t["bound"]), v, "yes" if t["met"] else "<b>no</b>", esc(t["source"])]
            for t, v in zip(calibration["targets"], values)]
    met = sum(bool(t["met"]) for t in calibration["targets"])
    stats = calibration.get("stats", {})
    out = ['<h2 id="calibration">Calibration of the simulated participants</h2>',
           f"<p>The participant model's targets were fixed from the real operator's recordings "
           f"({esc(stats.get('real_trials', '?'))} trials, measured over their first 10 s) and from the paper's "
           f"protocol before the model was tuned. <b>{met} of {len(rows)} targets met.</b></p>",
           table(["target", "bound", "value", "met", "source of the bound"], rows, text_columns=5)]
    names = set(calibration.get("figures", {}).values())
    for entry in registry.figures_of("calibration"):
        png = folder / f"{Path(entry.file).name}.png"
        if png.name in names and png.exists():
            out.append(f'<h3 id="{esc(entry.key)}">{esc(entry.title)}</h3>' + registry_figure(png, entry))
    return "\n".join(out)


def index_page(title: str, selections: list[Selection], values: pd.DataFrame, figures: dict[str, str | Path],
               summary: str, stats_tables: list[str | Path], header: str, example: dict | None = None,
               calibration: tuple[dict, Path] | None = None, out_dir: str | Path | None = None) -> str:
    """The study's front page: banner, summary, every figure, the statistics tables, the calibration, the
    subjects with links. figures: {figure file's stem (fig4, fig2, ...): PNG} of the registry's figures of the
    section "figures" (those present), shown in the registry's order with its captions."""
    subjects = [sel.subject for sel in selections if sel.subject != EXPERT]
    by = {o: values[values["outcome"] == o].set_index("subject") for o in OUTCOMES}
    header_cells = ["subject"] + [f"{g}<br>success (s)" for g in GROUPS] + [f"{g}<br>metric" for g in GROUPS] + ["notes"]
    rows = []
    for sel in selections:
        s = sel.subject
        cells = [float(by[o].loc[s, g]) if s in by[o].index and g in by[o] else None for o in OUTCOMES for g in GROUPS]
        skipped = [f"{n} skipped: {r}" for n, r in sel.definitions().items() if r]
        rows.append([s] + cells + ["; ".join(skipped)])
    rows = [[f'<a href="{c[0]}.html">{c[0]}</a>'] + c[1:] for c in format_rows(rows)]
    header_cells, rows = drop_empty_columns(header_cells, rows)
    excluded = [sel.subject for sel in selections if sel.subject != EXPERT and any(sel.definitions().values())]
    sections = [("summary", "Summary"), ("figures", "Figures"), ("statistics", "Statistics tables")]
    if calibration:
        sections.append(("calibration", "Calibration"))
    sections.append(("subjects", "Subjects"))
    body = [f"<h1>{esc(title)}</h1>", header,
            "<nav>" + "".join(f'<a href="#{a}">{esc(t)}</a>' for a, t in sections) + "</nav>",
            f"<p>{len(subjects)} subjects and the expert. Success time: seconds inside the success set of the upright "
            "(higher is better); ergodic metric: against the true task, a delta at the upright (lower is better).</p>"]
    if excluded:
        body.append(f'<div class="note">{len(excluded)} subject(s) lack demonstrations for some definitions and are '
                    f"left out of the comparisons that need them: {esc(', '.join(excluded))} (see their pages).</div>")
    body += ['<h2 id="summary">Summary: our numbers beside the paper\'s</h2>', markdown_html(summary, shift=2),
             '<h2 id="figures">Figures</h2>']
    for entry in registry.figures_of("figures"):
        stem = Path(entry.file).name
        if stem in figures:
            caption = entry.caption
            if entry.key == "fig3" and example:
                caption += f" Here: {example['why']}."
            body += [f'<h3 id="{esc(entry.key)}">{esc(entry.title)}</h3>', figure(figures[stem], entry.title,
                                                                                 esc(caption))]
    body.append('<h2 id="statistics">Statistics tables</h2>')
    body += [csv_table(p, out_dir) for p in stats_tables]
    if calibration:
        body.append(calibration_html(*calibration))
    body += ['<h2 id="subjects">Subjects</h2><p>Mean success time and ergodic metric of each group; follow a '
             "subject for its page.</p>", table(header_cells, rows, text_columns=1, css="wide")]
    return page(title, "\n".join(body))
