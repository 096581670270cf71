"""The cart-pole study's figures: analogues of the paper's Figs. 2-4 and the per-subject figures.

- `expert_figure` (Fig. 2): the expert task definition as a heat map over (theta, theta_dot) with its
  reconstruction overlaid as black dots, and the reconstruction's time series, success intervals shaded;
- `definitions_figure` (Fig. 3, and one per subject): posonly, negonly and posneg heat maps with their
  reconstructions, and each reconstruction's theta(t);
- `demos_figure` (per subject): the selected positive and negative demonstrations;
- `comparison_figure` (Fig. 4): demos vs posonly vs posneg for every subject, both outcomes, paired lines
  and the paired tests printed on the figure.
Every figure uses `style.use_style()`; heat maps are the density sum_k phi_k F_k on the definition's box,
coloured on a scale centred at zero (a posneg definition is negative where the negatives went).
"""

from __future__ import annotations

import numpy as np

from ..definitions import TaskDefinition
from ..registry import OUTCOMES, SHOWN
from ..evaluation import SUCCESS_THETA, SUCCESS_THETA_DOT
from ..evaluation import success_intervals as evaluation_intervals
from ..trajectories import Trajectory, wrap_angle
from .style import COLORS, use_style

SUCCESS = (SUCCESS_THETA, SUCCESS_THETA_DOT)
LABELS = {g: g for g in SHOWN}                                         # the groups' names, as the registry's
OUTCOME_LABELS = {name: o.axis for name, o in OUTCOMES.items()}


def success_intervals(traj: Trajectory, success=SUCCESS, gap: float = 0.0) -> list[tuple[float, float]]:
    """Contiguous [t_start, t_end) stretches inside the success set (sample i holds until t[i+1])."""
    return evaluation_intervals(traj, *success, gap=gap)


DENSITY_LABEL = r"density $\sum_k \phi_k F_k$ (s/rad$^2$)"
_RASTERS: dict = {}


def density_raster(definition: TaskDefinition, points: int = 120):
    """The definition's density on a points x points grid of its box, evaluated once per definition object."""
    key = (id(definition), points)
    if key not in _RASTERS or _RASTERS[key][0] is not definition:
        _RASTERS[key] = (definition, definition.density_grid(points))
    return _RASTERS[key][1]


def colorbar(fig, image, ax, **kwargs):
    """A colour bar of a density heat map, labelled with its unit (per rad of theta and rad/s of theta_dot)."""
    return fig.colorbar(image, ax=ax, label=DENSITY_LABEL, format="%.2g", ticks=_ticks(image), **kwargs)


def draw_definition(ax, definition: TaskDefinition, points: int = 120):
    """Heat map of the definition's density over its 2-D box; returns the image (for a colour bar)."""
    from matplotlib.colors import CenteredNorm

    axes, values = density_raster(definition, points)
    lo, hi = definition.space.lo, definition.space.hi
    image = ax.imshow(values.T, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), aspect="auto",
                      norm=CenteredNorm(0.0, float(np.max(np.abs(values))) or 1.0))
    ax.set_xlabel(r"$\theta$ (rad, 0 = upright)")
    ax.set_ylabel(r"$\dot\theta$ (rad/s)")
    return image


def draw_overlay(ax, traj: Trajectory, definition: TaskDefinition, color="black", every: int = 2) -> None:
    """The trajectory's feature samples as dots on the definition's heat map (clipped to the box)."""
    x = definition.space.features(traj)[::every]
    lo, hi = np.asarray(definition.space.lo), np.asarray(definition.space.hi)
    x = np.clip(x, lo, hi)
    ax.plot(x[:, 0], x[:, 1], ".", color=color, markersize=1.2, alpha=0.6)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])


def shade_success(ax, traj: Trajectory, success=SUCCESS) -> None:
    for a, b in success_intervals(traj, success):
        ax.axvspan(a, b, color=COLORS["success"], alpha=0.25, linewidth=0)


def draw_theta(ax, traj: Trajectory, color="black", success=SUCCESS) -> None:
    """theta(t) wrapped to [-pi, pi) with the success intervals shaded."""
    shade_success(ax, traj, success)
    theta = wrap_angle(traj.column("theta"))
    jumps = np.flatnonzero(np.abs(np.diff(theta)) > np.pi)   # no vertical lines across the seam
    theta = np.insert(theta, jumps + 1, np.nan)
    t = np.insert(traj.t, jumps + 1, np.nan)
    ax.plot(t, theta, color=color, linewidth=0.9)
    ax.set_ylim(-np.pi, np.pi)
    ax.set_yticks([-np.pi, 0, np.pi], [r"$-\pi$", "0", r"$\pi$"])
    ax.set_ylabel(r"$\theta$ (rad)")
    ax.set_xlim(traj.t[0], traj.t[-1])


def draw_theta_dot(ax, traj: Trajectory, color="black", success=SUCCESS, limit: float | None = None) -> None:
    """theta_dot(t) with the success intervals shaded and the success band's edges dotted."""
    shade_success(ax, traj, success)
    ax.plot(traj.t, traj.column("theta_dot"), color=color, linewidth=0.8)
    for edge in (-success[1], success[1]):
        ax.axhline(edge, color="0.5", linewidth=0.5, linestyle=":")
    if limit is not None:
        ax.set_ylim(-limit, limit)
    ax.set_ylabel(r"$\dot\theta$ (rad/s)")
    ax.set_xlim(traj.t[0], traj.t[-1])


def _success_line(traj: Trajectory, success=SUCCESS) -> str:
    total = sum(b - a for a, b in success_intervals(traj, success))
    return f"inside the success set {total:.1f} s"


def expert_figure(definition: TaskDefinition, traj: Trajectory, success=SUCCESS, title: str = ""):
    """Fig. 2: expert definition with the reconstruction overlaid (left), its time series (right)."""
    plt = use_style()
    fig = plt.figure(figsize=(9.0, 3.8))
    grid = fig.add_gridspec(3, 2, width_ratios=(1.0, 1.25))
    ax = fig.add_subplot(grid[:, 0])
    image = draw_definition(ax, definition)
    draw_overlay(ax, traj, definition)
    colorbar(fig, image, ax, shrink=0.85)
    ax.set_title("task definition from 3 expert demos\nwith its reconstruction (dots)")
    rows = [fig.add_subplot(grid[i, 1]) for i in range(3)]
    draw_theta(rows[0], traj, success=success)
    for ax_, name, label in ((rows[1], "theta_dot", r"$\dot\theta$ (rad/s)"), (rows[2], "x", "cart x (m)")):
        shade_success(ax_, traj, success)
        ax_.plot(traj.t, traj.column(name), color="black", linewidth=0.9)
        ax_.set_ylabel(label)
        ax_.set_xlim(traj.t[0], traj.t[-1])
    for ax_ in rows[:2]:
        ax_.tick_params(labelbottom=False)
    rows[0].set_title(f"reconstruction: {_success_line(traj, success)} (green)")
    rows[2].set_xlabel("t (s)")
    if title:
        fig.suptitle(title)
    return fig


def definitions_figure(subject: str, panels: dict, success=SUCCESS, annotation: str = ""):
    """Fig. 3 / per subject: panels = {name: (definition | None, reconstruction | None, note)}.

    Each column shows a definition's heat map with its reconstruction, and theta(t) and theta_dot(t) below;
    a definition that was skipped shows its note instead. `annotation` (why this subject) goes under the title.
    """
    plt = use_style()
    n = len(panels)
    fig, axes = plt.subplots(3, n, figsize=(3.9 * n, 6.6), height_ratios=(1.6, 0.8, 0.8), squeeze=False)
    for col, (name, (definition, traj, note)) in enumerate(panels.items()):
        top, middle, bottom = axes[:, col]
        if definition is None:
            for ax in (top, middle, bottom):
                ax.set_axis_off()
            top.set_title(LABELS.get(name, name), color=COLORS.get(name, "black"))
            top.text(0.5, 0.5, f"skipped:\n{_wrap(note)}", ha="center", va="center", transform=top.transAxes)
            continue
        image = draw_definition(top, definition)
        top.set_title(LABELS.get(name, name), color=COLORS.get(name, "black"), fontweight="bold")
        colorbar(fig, image, top, shrink=0.8)
        if traj is None:
            middle.set_axis_off()
            bottom.set_axis_off()
            continue
        draw_overlay(top, traj, definition)
        draw_theta(middle, traj, color=COLORS.get(name, "black"), success=success)
        middle.tick_params(labelbottom=False)
        middle.set_title(f"{_success_line(traj, success)}" + (f" ({note})" if note else ""), fontsize=8)
        draw_theta_dot(bottom, traj, color=COLORS.get(name, "black"), success=success,
                       limit=float(definition.space.hi[1]))
        bottom.set_xlabel("t (s)")
    title = (f"{subject}: task definitions and their reconstructions" if n > 1 else
             f"{subject}: task definition and its reconstruction")
    if annotation:
        title += "\n" + _wrap(annotation, width=int(48 * n))
    fig.suptitle(title, fontsize=9 if annotation else None)
    return fig


def demos_figure(subject: str, demos: list, success=SUCCESS, space=None):
    """Per subject: demos = [(role, item, trajectory)]; phase plane (left), theta(t) and theta_dot(t) of each."""
    plt = use_style()
    fig = plt.figure(figsize=(11.0, 1.0 + 0.8 * max(len(demos), 2)))
    grid = fig.add_gridspec(max(len(demos), 1), 3, width_ratios=(1.0, 1.3, 1.3))
    phase = fig.add_subplot(grid[:, 0])
    for role in ("positive", "negative"):
        for i, (r, item, traj) in enumerate(d for d in demos if d[0] == role):
            theta = wrap_angle(traj.column("theta"))
            phase.plot(theta, traj.column("theta_dot"), ".", markersize=0.8, alpha=0.5,
                       color=COLORS["demo_pos" if role == "positive" else "demo_neg"],
                       label=f"{role} demos" if i == 0 else None)
    phase.axvline(0, color="0.7", linewidth=0.6)
    if space is not None:
        phase.set_xlim(space.lo[0], space.hi[0])
        phase.set_ylim(space.lo[1], space.hi[1])
    phase.set_xlabel(r"$\theta$ (rad, 0 = upright)")
    phase.set_ylabel(r"$\dot\theta$ (rad/s)")
    phase.set_title(f"{subject}: selected demonstrations")
    if demos:
        phase.legend(loc="upper right", markerscale=8)
    else:
        phase.text(0.5, 0.5, "no demonstrations selected", ha="center", va="center", transform=phase.transAxes)
    limit = float(space.hi[1]) if space is not None else None
    for i, (role, item, traj) in enumerate(demos):
        color = COLORS["demo_pos" if role == "positive" else "demo_neg"]
        ax, ax_dot = fig.add_subplot(grid[i, 1]), fig.add_subplot(grid[i, 2])
        draw_theta(ax, traj, color=color, success=success)
        draw_theta_dot(ax_dot, traj, color=color, success=success, limit=limit)
        ax.set_ylabel(f"{role[:3]} {item}", fontsize=7)
        ax_dot.set_ylabel("")
        ax_dot.text(1.01, 0.5, f"{_success_line(traj, success).split()[-2]} s\ninside", transform=ax_dot.transAxes,
                    fontsize=7, va="center")
        if i == 0:
            ax.set_title(r"$\theta$ (rad, $-\pi$ to $\pi$), success shaded", fontsize=8)
            ax_dot.set_title(r"$\dot\theta$ (rad/s), success band dotted", fontsize=8)
        if i < len(demos) - 1:
            ax.tick_params(labelbottom=False)
            ax_dot.tick_params(labelbottom=False)
        else:
            ax.set_xlabel("t (s)")
            ax_dot.set_xlabel("t (s)")
    return fig


def comparison_figure(values, comparisons, groups=("demos", "posonly", "posneg")):
    """Fig. 4: per-subject values of `groups` (paired lines), the mean with its 95% CI, the expert's
    reconstruction as a dashed line, and the paired tests (t, df, Holm-adjusted p, d_z) above."""
    from scipy import stats

    plt = use_style()
    outcomes = list(OUTCOME_LABELS)
    fig, axes = plt.subplots(1, len(outcomes), figsize=(9.0, 4.4))
    subjects = [s for s in dict.fromkeys(values["subject"]) if s != "expert"]
    for ax, outcome in zip(axes, outcomes):
        v = values[values["outcome"] == outcome].set_index("subject")
        data = v.loc[subjects, list(groups)].to_numpy(float)
        x = np.arange(len(groups))
        offsets = np.linspace(-0.1, 0.1, len(subjects)) if len(subjects) > 1 else np.zeros(len(subjects))
        for row, off in zip(data, offsets):          # one subject: its values joined, at its own offset
            ok = np.isfinite(row)
            ax.plot(x[ok] + off, row[ok], "-", color="0.75", linewidth=0.7, zorder=1)
        for j, g in enumerate(groups):
            ok = np.isfinite(data[:, j])
            ax.plot(j + offsets[ok], data[ok, j], "o", color=COLORS[g], markersize=3.5, zorder=2)
            col = data[ok, j]
            if col.size >= 2:
                m, se = col.mean(), stats.sem(col)
                h = se * stats.t.ppf(0.975, col.size - 1)
                ax.errorbar(j + 0.22, m, yerr=h, fmt="D", color="black", markersize=4, capsize=3, zorder=3)
        if "expert" in v.index:
            for column, style, label in (("demos", ":", "expert demos"),
                                         ("expert", "--", "expert definition's reconstruction")):
                e = v.loc["expert", column] if column in v.columns else np.nan
                if np.isfinite(e):
                    ax.axhline(e, color=COLORS["expert"], linestyle=style, linewidth=1.0,
                               label=f"{label} ({e:.3g})")
            if ax.get_legend_handles_labels()[0]:
                ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), fontsize=7, frameon=False, ncol=2)
        ax.set_xticks(x, [LABELS[g] for g in groups])
        for tick, g in zip(ax.get_xticklabels(), groups):
            tick.set_color(COLORS[g])
        ax.set_xlim(-0.5, len(groups) - 0.5)
        ax.set_ylabel(OUTCOME_LABELS[outcome])
        _brackets(ax, comparisons[comparisons["outcome"] == outcome], groups, data)
    fig.suptitle(f"{len(subjects)} subjects: best demonstrations vs reconstructions "
                 "(grey lines pair a subject; black: mean and 95% CI)")
    return fig


def _brackets(ax, table, groups, data) -> None:
    """Draw a bracket per comparison between two of `groups`, labelled with the paired test."""
    finite = data[np.isfinite(data)]
    top = float(finite.max()) if finite.size else 1.0
    bottom = float(finite.min()) if finite.size else 0.0
    span = (top - bottom) or 1.0
    level = 0
    for row in table.itertuples(index=False):
        if row.a not in groups or row.b not in groups:
            continue
        i, j = sorted((groups.index(row.a), groups.index(row.b)))
        y = top + span * (0.08 + 0.17 * level)
        ax.plot([i, i, j, j], [y - span * 0.02, y, y, y - span * 0.02], color="black", linewidth=0.7)
        ax.text((i + j) / 2, y + span * 0.01, _test_label(row), ha="center", va="bottom", fontsize=7)
        level += 1
    ax.set_ylim(bottom - span * 0.05, top + span * (0.1 + 0.17 * max(level, 1)))


def _test_label(row) -> str:
    if not np.isfinite(row.t):
        return f"n = {row.n_pairs}: {row.note or 'no test'}"
    test = "Wilcoxon" if getattr(row, "lead", "t") == "wilcoxon" else f"t({row.df:.0f}) = {row.t:.2f}"
    return f"{test}, p_Holm = {_p(row.p_holm)}, $d_z$ = {row.cohen_dz:.2f}"


def _p(p: float) -> str:
    return "n/a" if not np.isfinite(p) else (f"{p:.2g}" if p >= 1e-3 else f"{p:.1e}")


def _ticks(image) -> list[float]:
    """Five colour-bar ticks, symmetric about zero density."""
    half = image.norm.halfrange
    return list(np.linspace(-half, half, 5))


def _wrap(text: str, width: int = 34) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text or "", width))
