"""The baselines figure: every method side by side, subject by subject (results/figures/baselines.png).

One panel an outcome; along x the subjects, and at each subject one column a method (the demos, the three
task definitions, the three baselines): the mean over the seeds as a marker, every seed as a small dot.
"""

from __future__ import annotations

import numpy as np

from ..baselines import BASELINE_SOURCES
from .style import COLORS, use_style

METHOD_COLORS = {**{k: COLORS[k] for k in ("demos", "posonly", "negonly", "posneg")},
                 "bc": "#17A2B8", "bc-knn": "#8C564B", "bc-neg": "#E377C2"}
METHOD_MARKERS = {"demos": "s", "posonly": "o", "negonly": "o", "posneg": "o", "bc": "^", "bc-knn": "v",
                  "bc-neg": "D"}
OUTCOME_LABELS = {"success_time_s": "success time (s)\nhigher is better",
                  "ergodic_metric": "ergodic metric vs the upright\nlower is better"}
METHODS = ("demos", "posonly", "negonly", "posneg") + BASELINE_SOURCES


def baselines_figure(metrics, subjects: list[str], title: str = ""):
    """The figure (module docstring) from metrics.csv's rows (a frame) of `subjects`."""
    plt = use_style()
    source = {"demos": "demo_pos"}
    fig, axes = plt.subplots(len(OUTCOME_LABELS), 1, figsize=(max(7.0, 0.55 * len(subjects) + 2.5), 6.2),
                             sharex=True)
    width = 0.8 / len(METHODS)
    for ax, (outcome, label) in zip(axes, OUTCOME_LABELS.items()):
        for j, method in enumerate(METHODS):
            rows = metrics[metrics["source"] == source.get(method, method)]
            xs, means = [], []
            for i, s in enumerate(subjects):
                v = rows.loc[rows["subject"] == s, outcome].to_numpy(float)
                if v.size == 0:
                    continue
                x = i + (j - (len(METHODS) - 1) / 2) * width
                ax.plot(np.full(v.size, x), v, ".", color=METHOD_COLORS[method], markersize=2.5, alpha=0.6,
                        zorder=1)
                xs.append(x)
                means.append(v.mean())
            ax.plot(xs, means, METHOD_MARKERS[method], color=METHOD_COLORS[method], markersize=4.5,
                    linestyle="none", label=method, zorder=2)
        for i in range(1, len(subjects)):
            ax.axvline(i - 0.5, color="0.9", linewidth=0.6, zorder=0)
        ax.set_ylabel(label)
    axes[-1].set_xticks(np.arange(len(subjects)), subjects, rotation=90 if len(subjects) > 12 else 0)
    axes[-1].set_xlim(-0.6, len(subjects) - 0.4)
    axes[0].legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=len(METHODS), fontsize=7)
    fig.suptitle(title or f"{len(subjects)} subjects: demonstrations, task definitions and baselines\n"
                          "(marker: mean over seeds; dots: each seed)")
    return fig
