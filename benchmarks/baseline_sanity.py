"""Sanity check of the baselines: trained on many runs of the upright controller (the expert's energy-shaping
swing-up and LQR balance, ergimit.study.expert), not on the study's demonstrations, do they balance the pole?

A baseline that fails in the study should fail for its data (a few noisy human demos), not for a bug in the
learner or the closed loop. Trains bc and bc-knn on N runs of the controller from starts drawn as the expert
study draws its positives (theta = pi + U(-0.05, 0.05), x = U(-1, 1)), and, for comparison, on the three
demonstrations the expert definition is learned from; runs each policy from the reconstructions' hanging
starts (seeds 0..S-1) with ergimit.baselines.rollout, and prints the success times.

    python benchmarks/baseline_sanity.py [--runs 40] [--seeds 5] [--duration 30]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ergimit.baselines.learn import train_baseline
from ergimit.baselines.rollout import run_policy
from ergimit.evaluation import success_time
from ergimit.study.expert import expert_attempts, optimal_demonstration
from ergimit.study.simulate import seeded_rng
from ergimit.systems import load_plant
from ergimit.trajectories import Trajectory


def controller_runs(plant, n_runs: int, duration: float, seed: int = 7) -> list[Trajectory]:
    """n runs of the upright controller from near-hanging starts (its own seeded draws)."""
    n = int(round(duration * plant.sample_rate))
    t = np.arange(n) / plant.sample_rate
    runs = []
    for i in range(n_runs):
        rng = seeded_rng(seed, 9, i)
        x0 = plant.hanging + np.array([rng.uniform(-0.05, 0.05), 0.0, rng.uniform(-1.0, 1.0), 0.0])
        states, u = optimal_demonstration(plant, n, x0)
        runs.append(Trajectory(t=t, states=states, u=u[:, None], source=f"controller run {i}"))
    return runs


def success_times(learner, demos, seeds, duration, plant):
    out = []
    for seed in seeds:
        policy = train_baseline(learner, demos, [], seed)
        out.append(success_time(run_policy(policy, plant, duration, seed)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=40, help="runs of the upright controller to train on")
    ap.add_argument("--seeds", type=int, default=5, help="training and start seeds")
    ap.add_argument("--duration", type=float, default=30.0, help="s per run and per evaluation")
    args = ap.parse_args()
    plant = load_plant()
    seeds = list(range(args.seeds))
    n = int(round(args.duration * plant.sample_rate))
    t = np.arange(n) / plant.sample_rate
    expert = [Trajectory(t=t, states=s, u=u[:, None], source=f"expert positive {a}")
              for _, a, s, u in expert_attempts(plant, 2021, {"sets": 1, "attempts_per_set": 6,
                                                                  "attempt_length": args.duration}) if a <= 3]
    sets = {f"{args.runs} runs of the upright controller": controller_runs(plant, args.runs, args.duration),
            "the expert definition's 3 demonstrations": expert}
    for learner in ("bc", "bc-knn"):
        for name, demos in sets.items():
            start = time.perf_counter()
            times = success_times(learner, demos, seeds, args.duration, plant)
            print(f"{learner:7s} on {name}: success time {np.mean(times):.2f} s of {args.duration:g} s "
                  f"(seeds {', '.join(f'{v:.2f}' for v in times)}; {time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main()
