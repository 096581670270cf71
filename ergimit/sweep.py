"""Parameter sweeps of the study: how the outcomes move with K, the horizon, q and the negative weight.

A sweep is a table (TSV, one row per setting, columns from PARAMETERS); the pipeline runs the study's
definitions and reconstructions once per row (Snakemake Paramspace, workflow/rules/sweep.smk) and this
module summarises them. The first row is the baseline: each figure panel varies one parameter and holds
the others at the baseline's values. The ergodic metric is always measured under the study's basis
(config `features`), so that rows with another K stay comparable.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .errors import InputError
from .registry import COMPARED as GROUPS
from .stats import OUTCOMES, subject_values
from .study.results import read_metrics
from .trajectories import atomic_write_text

PARAMETERS = {"K": int, "horizon": float, "q": float, "negative_weight": float}
LABELS = {"K": "basis order K", "horizon": "horizon T (s)", "q": "ergodic weight q",
          "negative_weight": "negative weight gamma"}


def read_sweep_table(path: str | Path) -> pd.DataFrame:
    """The sweep's settings, checked: known columns, one value per cell, in range, no repeated row."""
    path = Path(path)
    try:
        table = pd.read_csv(path, sep="\t", dtype=str, keep_default_na=False)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise InputError(f"{path}: cannot read the sweep table ({exc}).") from None
    unknown = [c for c in table.columns if c not in PARAMETERS]
    if unknown or table.empty:
        raise InputError(f"{path}: {'unknown column ' + repr(unknown[0]) if unknown else 'no rows'}; a sweep "
                         f"table is tab-separated with columns among {', '.join(PARAMETERS)} and one row a setting.")
    out = {}
    for col in table.columns:
        kind = PARAMETERS[col]
        values = []
        for i, text in enumerate(table[col], start=2):
            try:
                v = kind(text) if kind is float else int(text)
            except ValueError:
                raise InputError(f"{path}: row {i}, column {col!r}: {text!r} is not {'an integer' if kind is int else 'a number'}.") from None
            if not (0 <= v < 1 if col == "negative_weight" else v > 0):
                raise InputError(f"{path}: row {i}, column {col!r}: {text} is out of range "
                                 f"({'0 <= gamma < 1' if col == 'negative_weight' else 'must be positive'}).")
            values.append(v)
        out[col] = values
    frame = pd.DataFrame(out)
    dup = frame.duplicated()
    if dup.any():
        raise InputError(f"{path}: row {int(np.flatnonzero(dup)[0]) + 2} repeats an earlier setting.")
    return frame


def complete_table(table: pd.DataFrame, defaults: dict) -> pd.DataFrame:
    """Every parameter as a column, in PARAMETERS order; a column left out of the table takes its default."""
    return pd.DataFrame({p: table[p] if p in table.columns else [PARAMETERS[p](defaults[p])] * len(table)
                         for p in PARAMETERS})


def summarize_sweep(table: pd.DataFrame, metrics_paths, subjects=None) -> pd.DataFrame:
    """One row per setting and outcome: the mean over subjects of each group and of posneg - demos."""
    if len(metrics_paths) != len(table):
        raise InputError(f"{len(metrics_paths)} metrics tables for {len(table)} sweep settings.")
    rows = []
    for (_, setting), path in zip(table.iterrows(), metrics_paths):
        metrics = read_metrics(path)
        names = subjects or sorted(set(metrics["subject"]) - {"expert"})
        values = subject_values(metrics, names)
        for outcome in OUTCOMES:
            v = values[values["outcome"] == outcome]
            row = {**setting.to_dict(), "outcome": outcome, "n_subjects": len(names)}
            for g in GROUPS:
                row[g] = float(v[g].mean()) if v[g].notna().any() else np.nan
            row["posneg_minus_demos"] = float((v["posneg"] - v["demos"]).mean())
            rows.append(row)
    return pd.DataFrame(rows)


def write_summary(summary: pd.DataFrame, path: str | Path) -> None:
    atomic_write_text(path, summary.to_csv(index=False, float_format="%.6g", lineterminator="\n"))


def sweep_figure(summary: pd.DataFrame, path: str | Path) -> None:
    """One column per swept parameter (others at the baseline), success time and metric in rows."""
    from .figures.style import COLORS, savefig, use_style

    plt = use_style()
    params = [c for c in PARAMETERS if c in summary.columns]
    base = summary.iloc[0][params]
    varied = [p for p in params if summary[p].nunique() > 1] or params[:1]
    fig, axes = plt.subplots(2, len(varied), figsize=(3.2 * len(varied), 5.6), squeeze=False)
    for j, p in enumerate(varied):
        others = [q for q in params if q != p]
        keep = (summary[others] == base[others]).all(axis=1) if others else np.ones(len(summary), bool)
        for i, outcome in enumerate(OUTCOMES):
            ax = axes[i, j]
            part = summary[keep & (summary["outcome"] == outcome)].sort_values(p)
            for g in GROUPS:
                style = dict(color=COLORS[g], marker="o", label=g)
                if g == "demos":
                    ax.axhline(part[g].mean(), color=COLORS[g], ls="--", label="demos (positive)")
                else:
                    ax.plot(part[p], part[g], **style)
            ax.axvline(base[p], color="0.7", lw=0.8, zorder=0)
            if p == "q":
                ax.set_xscale("log")
            ax.set_xlabel(LABELS[p])
            if j == 0:
                ax.set_ylabel("success time (s)" if outcome == "success_time_s" else "ergodic metric")
    axes[0, 0].legend(fontsize="small")
    n = int(summary["n_subjects"].iloc[0])
    fig.suptitle(f"Parameter sweep ({n} subjects; grey line: the baseline, others held at it)")
    savefig(fig, path)
