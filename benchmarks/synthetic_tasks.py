"""The synthetic tasks of the shipped example systems (ergimit.synthetic): keep-outs, coverage, the track.

    python benchmarks/synthetic_tasks.py [--seeds 10] [--duration 30] [--only arm,unicycle,cartpole]
                                         [--K4 4] [--figures docs/img]

- two_link_arm: a definition learned in end-effector coordinates (the `end_effector` feature map,
  posneg and posonly from the scripted raster positives and through-the-disc negatives), reconstructed in
  joint space, with and without the keep-out disc declared as a safety set: per seed the disc entries,
  the smallest clearance and the coverage of the target square (share of its 10 x 10 cells clear of
  the disc that the end effector visits).
- unicycle: the same measures for the base on its floor (features x, y), learned keep-out only: its
  inputs are speeds, so there is no braking room for a declared keep-out (control barrier) to act on.
- cartpole: the four states as features, track barrier off (track_half_length 50 m): share of the run
  with |x| <= 4 m for the 4-D posneg against the (theta, theta_dot) posneg from the same demos. The 4-D
  basis has (K + 1)^4 terms: K = --K4 (4: 625 terms) rather than the study's 10 (14641), for time.

With --figures, writes two_link_arm-keep-out.png and unicycle-keep-out.png: the demos and the seed-0
runs over the target region and the disc.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ergimit.control.cbf import SafetySet, disc
from ergimit.control.sac import SACConfig, reconstruct
from ergimit.definitions import cartpole_features, learn, state_features
from ergimit.synthetic import arm_task, cartpole_track_task, unicycle_task

# The controller for the arm and the base: SAC alone, q = 1000, 20 Hz, a 1 s horizon (the study's
# cart-pole settings, q = 1e5 at 30 Hz over 2 s, are for a pendulum's swing-up).
SMALL_ROBOT = SACConfig(controller="sac", q=1000.0, dt=0.05, horizon=1.0)


def run_task(task, seeds: int, duration: float, cfg: SACConfig = SMALL_ROBOT, declare: bool = True):
    """{label: [(entries, clearance, coverage, wall s, run), ...]} per definition and keep-out choice."""
    space = state_features(task.plant, task.features, task.K)
    defs = {"posneg": learn(space, task.positives, task.negatives), "posonly": learn(space, task.positives)}
    cx, cy, r = task.disc
    keep_out = SafetySet(keep_out=(disc((cx, cy), r, task.features[:2]),), alpha=0.5)
    out = {}
    for label, definition in defs.items():
        for declared in ((False, True) if declare else (False,)):
            key = f"{label}{' + declared keep-out' if declared else ''}"
            rows = []
            for seed in range(seeds):
                t0 = time.perf_counter()
                traj = reconstruct(definition, task.plant, duration, seed=seed, config=cfg,
                                   safety=keep_out if declared else None).trajectory
                rows.append((task.entries(traj), task.min_clearance(traj), task.coverage(traj),
                             time.perf_counter() - t0, traj))
            out[key] = rows
    return out


def report(task, results) -> None:
    print(f"\n{task.name}: features {','.join(task.features)}, target {task.target}, disc {task.disc}")
    for d in task.positives + task.negatives:
        print(f"  demo {d.source:18s} {d.duration:5.1f} s: coverage {task.coverage(d):.2f}, "
              f"disc entries {task.entries(d)}")
    for key, rows in results.items():
        entries = np.array([r[0] for r in rows])
        print(f"  {key:30s} runs entering the disc {np.sum(entries > 0)}/{len(rows)} (entries {entries.tolist()}), "
              f"min clearance {min(r[1] for r in rows):+.3f} m, coverage mean {np.mean([r[2] for r in rows]):.2f} "
              f"(min {min(r[2] for r in rows):.2f}), {np.mean([r[3] for r in rows]):.1f} s wall a run", flush=True)


def figure(task, results, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Rectangle

    from ergimit.figures.style import use_style

    use_style()
    keys = [k for k in results if k.startswith("posneg")] + ["posonly"]
    fig, axes = plt.subplots(1, len(keys) + 1, figsize=(3.0 * (len(keys) + 1), 3.6), sharex=True, sharey=True)
    (x0, x1), (y0, y1) = task.target
    cx, cy, r = task.disc
    panels = [("demos", None)] + [(k, results[k][0]) for k in keys]
    for ax, (title, row) in zip(axes, panels):
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.0, ls="--", color="0.4"))
        ax.add_patch(Circle((cx, cy), r, color="tab:red", alpha=0.3, lw=0))
        if row is None:
            for d in task.positives:
                P = task.points(d)
                ax.plot(P[:, 0], P[:, 1], lw=0.7, color="tab:blue")
            for d in task.negatives:
                P = task.points(d)
                ax.plot(P[:, 0], P[:, 1], lw=0.7, color="tab:red")
            ax.set_title("demos (blue: positive,\nred: negative)", fontsize=8)
        else:
            P = task.points(row[4])
            ax.plot(P[:, 0], P[:, 1], lw=0.7, color="k")
            ax.set_title(f"{title}\nseed 0: entries {row[0]}, coverage {row[2]:.2f}", fontsize=8)
        ax.set_aspect("equal")
        ax.set_xlabel(task.features[0])
    axes[0].set_ylabel(task.features[1])
    pad = 0.15 * (x1 - x0)
    axes[0].set_xlim(x0 - pad, x1 + pad)
    axes[0].set_ylim(y0 - pad, y1 + pad)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print(f"wrote {path}")


def cartpole(seeds: int, duration: float, K4: int) -> None:
    from ergimit.systems import shipped

    task = cartpole_track_task(K4)
    plant = task.plant
    free = shipped("cartpole")(track_half_length=50.0)
    defs = {"posneg theta,theta_dot (K=10)": learn(cartpole_features(), task.positives, task.negatives),
            f"posneg theta,theta_dot,x,x_dot (K={K4})": learn(
                state_features(plant, task.features, K4), task.positives, task.negatives)}
    print(f"\ncartpole, track barrier off (track_half_length 50 m), {duration:g} s runs")
    for label, d in defs.items():
        share, walls = [], []
        for seed in range(seeds):
            t0 = time.perf_counter()
            x = reconstruct(d, free, duration, seed=seed).trajectory.column("x")
            walls.append(time.perf_counter() - t0)
            share.append(np.mean(np.abs(x) <= 4.0))
        print(f"  {label:36s} |x| <= 4 m for {', '.join(f'{s:.1%}' for s in share)} of the run "
              f"(seeds 0..{seeds - 1}), {np.mean(walls):.1f} s wall a run", flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--only", default="arm,unicycle,cartpole")
    ap.add_argument("--K4", type=int, default=4)
    ap.add_argument("--cartpole-seeds", type=int, default=3)
    ap.add_argument("--figures", type=Path, default=None)
    args = ap.parse_args(argv)
    only = args.only.split(",")
    # the unicycle's inputs are speeds: no position with braking room for a declared keep-out to act on
    for name, make, declare in (("arm", arm_task, True), ("unicycle", unicycle_task, False)):
        if name in only:
            task = make()
            results = run_task(task, args.seeds, args.duration, declare=declare)
            report(task, results)
            if args.figures is not None:
                figure(task, results, args.figures / f"{task.name}-keep-out.png")
    if "cartpole" in only:
        cartpole(args.cartpole_seeds, args.duration, args.K4)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
