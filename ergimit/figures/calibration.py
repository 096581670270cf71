"""The calibration figures of the simulated participants (ergimit/study/calibration.py measures them; the
registry's calibration_* figures): success by set, learning across the attempts, and the skilled end of the
population against the real operator's trials. Each function returns the figure; `savefig` writes it."""

from __future__ import annotations

import numpy as np

from .style import COLORS, use_style

def population_figure(table, sets: int):
    """Per-set success rate (participants as dots) and success-time distributions per set."""
    plt = use_style()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.4))
    labels = [f"set {s}" for s in range(1, sets + 1)]
    rates = table.assign(ok=table["success_time"] > 0).groupby(["set", "subject"])["ok"].mean()
    for s in range(1, sets + 1):
        per = rates.loc[s].to_numpy()
        jitter = np.linspace(-0.15, 0.15, len(per))
        ax1.bar(s, per.mean(), width=0.6, color=COLORS["demos"], alpha=0.35)
        ax1.plot(s + jitter, per, "o", color=COLORS["demos"], markersize=3)
    ax1.set_xticks(range(1, sets + 1), labels)
    ax1.set_ylim(0, 1)
    ax1.set_ylabel("share of attempts with success")
    ax1.set_title("success rate (bar: population, dots: participants)")
    data = [table.loc[table["set"] == s, "success_time"].to_numpy() for s in range(1, sets + 1)]
    ax2.boxplot(data, tick_labels=labels, whis=(5, 95), flierprops={"markersize": 2})
    ax2.set_ylabel("success time per attempt (s)")
    ax2.set_title("success time (box: quartiles, whiskers: 5-95%)")
    return fig


def learning_figure(table, per_set: int):
    """Share of successful attempts and mean success time against attempt number across sets."""
    plt = use_style()
    practice = (table["set"] - 1) * per_set + table["attempt"]
    by = table.assign(practice=practice, ok=table["success_time"] > 0).groupby("practice")
    fig, ax1 = plt.subplots(figsize=(9, 3.0))
    ax1.plot(by["ok"].mean(), ".-", color=COLORS["demo_pos"], label="share successful")
    ax1.set_ylim(0, 1)
    ax1.set_xlabel("attempt (across sets)")
    ax1.set_ylabel("share successful", color=COLORS["demo_pos"])
    ax2 = ax1.twinx()
    ax2.plot(by["success_time"].mean(), ".-", color=COLORS["posonly"], label="mean success time")
    ax2.set_ylabel("mean success time (s)", color=COLORS["posonly"])
    ax2.spines["right"].set_visible(True)
    for s in range(1, int(table["set"].max())):
        ax1.axvline(s * per_set + 0.5, color="0.7", linewidth=0.8)
    ax1.set_title("learning across the study (all participants)")
    return fig


def skilled_figure(skilled, reference, results: list[dict], compared: tuple[str, ...]):
    """The skilled model's first 10 s against the real operator's: distributions, real IQR, both medians."""
    plt = use_style()
    names = {"first_success": "time to first success (s)", "success_time": "success time in 10 s (s)",
             "x_range": "cart excursion max x - min x (m)", "peak_theta_dot": "peak |theta_dot| (rad/s)"}
    verdict = {r["key"]: r["met"] for r in results}
    fig, axes = plt.subplots(1, len(compared), figsize=(11, 3.2))
    for ax, m in zip(axes, compared):
        model, real = skilled[f"w10_{m}"].dropna().to_numpy(), reference[m].dropna().to_numpy()
        both = np.r_[model, real]
        q1, q3 = np.percentile(both, [25, 75])
        hi = min(both.max(), q3 + 3.0 * (q3 - q1))   # far-out values (a stylus spike) would squash the rest
        bins = np.linspace(both.min(), hi, 17)
        off = int(np.count_nonzero(both > hi))
        if off:
            ax.annotate(f"{off} beyond {hi:.3g} not drawn", (0.98, 0.98), xycoords="axes fraction",
                        ha="right", va="top", fontsize=7)
        ax.hist(model, bins=bins, density=True, color=COLORS["posonly"], alpha=0.5, label="skilled model")
        ax.hist(real, bins=bins, density=True, histtype="step", color="black", linewidth=1.3, label="real operator")
        q1, q3 = np.percentile(real, [25, 75])
        ax.axvspan(q1, q3, color="0.6", alpha=0.25, linewidth=0, label="target (real IQR)")
        ax.axvline(np.median(model), color=COLORS["posonly"], linewidth=2)
        ax.axvline(np.median(real), color="black", linestyle="--")
        met = verdict.get(f"skilled_{m}_median")
        ax.set_title(f"{'met' if met else 'NOT met'}", color="black" if met else COLORS["demo_neg"])
        ax.set_xlabel(names[m])
        ax.set_yticks([])
    axes[0].set_ylabel("density")
    axes[0].legend(loc="upper right")
    fig.suptitle("skilled end of the model (last set, first 10 s) vs the real operator; lines: medians")
    return fig
