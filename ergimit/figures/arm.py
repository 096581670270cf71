"""The arm tasks' figures: analogues of the paper's Fig. 5 (reaching) and Fig. 6 (cleaning).

- `reaching_figure` (Fig. 5): the posonly and posneg definitions as heat maps over the workspace, on
  one colour scale centred at zero, each with the measured end-effector path of one run, the
  obstacle (red) and the target (blue);
- `cleaning_figure` (Fig. 6): (a) a positive demonstration in black and a negative one in red,
  (b) the posneg definition with the measured path of one run, (c) the scores of every run by
  definition as a box plot with the median (solid) and the mean (dotted).
Paths are the arm's measured grasp point (runs/<definition>_<run>.csv), with the samples in
contact with the obstacle marked by red crosses.
"""

from __future__ import annotations

import numpy as np

from ..arm.plan import DEFINITIONS, SAFE, avoidance_margin
from ..arm.scores import score
from ..arm.tasks import CleaningTask, ReachingTask, TaskLayout
from ..definitions import TaskDefinition
from .style import COLORS as _STYLE_COLORS
from .style import use_style

COLORS = {**_STYLE_COLORS, SAFE: "#1F7A7A"}

OBSTACLE = "#C0392B"
TARGET = "#2A6FBB"


def draw_definition(ax, task: TaskLayout, definition: TaskDefinition, halfrange: float, points: int = 160):
    """Heat map of the definition's density over the workspace on a zero-centred scale; returns the image."""
    from matplotlib.colors import CenteredNorm

    axes, values = definition.density_grid(points)
    b = task.bounds
    image = ax.imshow(values.T, origin="lower", extent=(b[0, 0], b[0, 1], b[1, 0], b[1, 1]),
                      norm=CenteredNorm(0.0, halfrange), interpolation="bilinear")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return image


def draw_layout(ax, task: TaskLayout) -> None:
    """The obstacle (hatched), its avoidance margin (dashed), the target (reaching) and the coverage grid (cleaning)."""
    import matplotlib.patches as mp

    ob = task.obstacle
    ax.add_patch(mp.Circle((ob.x, ob.y), ob.radius, facecolor="0.85", edgecolor=OBSTACLE, hatch="////",
                           linewidth=1.2, zorder=3, label="obstacle" if isinstance(task, ReachingTask) else "object"))
    margin = avoidance_margin(task)
    ax.add_patch(mp.Circle((ob.x, ob.y), ob.radius + margin, fill=False, edgecolor=OBSTACLE, linestyle="--",
                           linewidth=0.9, zorder=3, label=(f"contact reach ({1e3 * margin:.0f} mm)"
                                                           if isinstance(task, ReachingTask)
                                                           else f"keep-out ({1e3 * margin:.0f} mm)")))
    if isinstance(task, ReachingTask):
        ax.add_patch(mp.Circle(task.target, task.tolerance, facecolor="none", edgecolor=TARGET, linewidth=1.8,
                               zorder=3, label="target"))
    if isinstance(task, CleaningTask):
        ex, ey = task.cell_edges()
        for x in ex[1:-1]:
            ax.axvline(x, color="0.6", linewidth=0.4, zorder=2)
        for y in ey[1:-1]:
            ax.axhline(y, color="0.6", linewidth=0.4, zorder=2)
        for i, j in zip(*np.nonzero(~task.reachable_cells())):  # wholly inside the keep-out: not counted
            ax.add_patch(mp.Rectangle((ex[i], ey[j]), ex[i + 1] - ex[i], ey[j + 1] - ey[j], facecolor="none",
                                      edgecolor="0.35", hatch="xx", linewidth=0.8, zorder=4))
    b = task.bounds
    ax.set_xlim(*b[0])
    ax.set_ylim(*b[1])


def draw_path(ax, ee, contact, color="black") -> None:
    """A run's measured grasp point (N, 2+), its start, and its samples in contact (N,) as red crosses."""
    ax.plot(ee[:, 0], ee[:, 1], color=color, linewidth=0.9, zorder=4, label="measured end effector")
    ax.plot(ee[0, 0], ee[0, 1], "o", markerfacecolor="white", markeredgecolor=color, markersize=5, zorder=5,
            label="start")
    if contact.any():
        ax.plot(ee[contact, 0], ee[contact, 1], "x", color=OBSTACLE, markersize=3.5, zorder=5, label="in contact")


def _run_arrays(frame) -> tuple[np.ndarray, np.ndarray]:
    return frame[["ee_x", "ee_y"]].to_numpy(float), frame["contact"].to_numpy(float) > 0


def _outcome(task: TaskLayout, frame) -> str:
    """What the run scored, from its measured end effector and contacts (ergimit/arm/scores.py)."""
    ee, contact = _run_arrays(frame)
    s = score(task, ee, contact)
    if isinstance(task, ReachingTask):
        text = "reached the target" if s.reached else "missed the target"
    else:
        text = f"score {s.score:.2f}" + (", within the keep-out" if s.too_near else "")
    return text + (", touched the obstacle" if s.collided else ", no contact")


def _halfrange(definition: TaskDefinition) -> float:
    return float(np.max(np.abs(definition.density_grid(160)[1]))) or 1.0


def _colorbar(fig, image, ax, label="density (1/m$^2$)"):
    fig.colorbar(image, ax=ax, label=label, shrink=0.75, format="%.0f")


def reaching_figure(task: ReachingTask, definitions: dict, runs: dict, run: int):
    """Fig. 5: posonly and posneg definitions (each on its own zero-centred scale) with run `run` of each
    (and posneg+safe, the posneg definition behind its learned barrier, when `runs` holds it)."""
    plt = use_style()
    names = ("posonly", "posneg") + ((SAFE,) if SAFE in runs else ())
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 5.0))
    for ax, name in zip(axes, names):
        image = draw_definition(ax, task, definitions[name], _halfrange(definitions[name]))
        draw_layout(ax, task)
        draw_path(ax, *_run_arrays(runs[name]))
        n_demo = len(definitions[name].provenance.get("demos", []))
        ax.set_title(f"{name}{' (learned barrier)' if name == SAFE else ''} ({n_demo} demos)\nrun {run}: {_outcome(task, runs[name])}", color=COLORS[name],
                     fontweight="bold")
        _colorbar(fig, image, ax)
    handles, labels = axes[0].get_legend_handles_labels()
    for ax in axes[1:]:
        for h, l in zip(*ax.get_legend_handles_labels()):
            if l not in labels:
                handles.append(h)
                labels.append(l)
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=7)
    fig.suptitle("Reaching the target around an obstacle: task definitions and the arm's executed paths")
    return fig


def cleaning_figure(task: CleaningTask, definitions: dict, demos: tuple, run_frame, scores, run: int):
    """Fig. 6: demos = ((name, recording) positive, (name, recording) negative) (a); posneg with run `run` (b);
    the scores of every run by definition (c)."""
    plt = use_style()
    fig, axes = plt.subplots(1, 3, figsize=(11.5, 4.3), width_ratios=(1.0, 1.25, 1.0))
    ax = axes[0]
    for (_, rec), color, label in zip(demos, ("black", OBSTACLE), ("positive", "negative")):
        ax.plot(rec.ee[:, 0], rec.ee[:, 1], color=color, linewidth=0.8, label=f"{label} demonstration")
    draw_layout(ax, task)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2, fontsize=7)
    ax.set_title("(a) demonstrations (measured end effector)")
    ax = axes[1]
    image = draw_definition(ax, task, definitions["posneg"], _halfrange(definitions["posneg"]))
    draw_layout(ax, task)
    draw_path(ax, *_run_arrays(run_frame))
    ax.set_title(f"(b) posneg definition, run {run}\n{_outcome(task, run_frame)}")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=3, fontsize=7)
    _colorbar(fig, image, ax)
    _score_boxes(axes[2], scores)
    n_cells = int(task.reachable_cells().sum())
    fig.suptitle(f"Cleaning around an object (5 x 5 grid in grey; coverage over the {n_cells} cells with area "
                 "outside the keep-out, the crossed cell lies wholly inside it)")
    return fig


def _score_boxes(ax, scores) -> None:
    """(c) scores by definition: boxes, every run as a dot, median solid black, mean dotted black."""
    names = DEFINITIONS + ((SAFE,) if (scores["definition"] == SAFE).any() else ())
    data = [scores.loc[scores["definition"] == n, "score"].to_numpy(float) for n in names]
    ax.boxplot(data, positions=range(len(names)), widths=0.55, showmeans=True, meanline=True,
               showfliers=False, medianprops={"color": "black", "linewidth": 1.6},
               meanprops={"color": "black", "linestyle": ":", "linewidth": 1.4})
    for i, (name, values) in enumerate(zip(names, data)):
        offsets = np.linspace(-0.15, 0.15, len(values)) if len(values) > 1 else np.zeros(len(values))
        ax.plot(i + offsets, values, "o", color=COLORS[name], markersize=3.5, alpha=0.85, zorder=3)
        collided = int(scores.loc[scores["definition"] == name, "collided"].sum())
        ax.text(i, -0.06, f"{collided}/{len(values)}\ncontact\n{int((values == 0).sum())}/{len(values)}\nscore 0",
                ha="center", va="top", fontsize=6 if len(names) > 3 else 7)
    ax.set_xticks(range(len(names)), names, fontsize=7 if len(names) > 3 else None)
    for tick, name in zip(ax.get_xticklabels(), names):
        tick.set_color(COLORS[name])
    ax.set_ylim(-0.25, 1.05)
    ax.set_ylabel("score m (coverage, 0 if too near)")
    ax.set_title(f"(c) {len(data[0])} runs per definition\nmedian solid, mean dotted")
