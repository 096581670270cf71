"""Benchmark: wall time of a 30 s cart-pole reconstruction (`upright`, study plant) on one core.

Prints the real-time factor, the time per MPC (SAC) cycle and the outcome of each run. The first
call compiles the numba kernels (cached on disk afterwards) and is reported separately.
Usage: python benchmarks/bench_engine.py [--seeds 5]
"""

import argparse
import os
import platform
import time

import numpy as np

from ergimit.control.sac import SACConfig, reconstruct
from ergimit.definitions import upright
from ergimit.evaluation import success_time
from ergimit.systems import load_plant


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--duration", type=float, default=30.0)
    args = ap.parse_args()
    plant, definition, cfg = load_plant(), upright(), SACConfig()
    t0 = time.perf_counter()
    reconstruct(definition, plant, 0.5, seed=0, config=cfg)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"first call (compile or load cache): {time.perf_counter() - t0:.2f} s")
    cycles = int(round(args.duration / cfg.dt / cfg.replan_every))
    walls = []
    for seed in range(args.seeds):
        t0 = time.perf_counter()
        run = reconstruct(definition, plant, args.duration, seed=seed, config=cfg)
        wall = time.perf_counter() - t0
        walls.append(wall)
        print(f"seed {seed}: {wall * 1e3:7.1f} ms  real-time x{args.duration / wall:6.0f}  "
              f"{wall / cycles * 1e6:6.1f} us/SAC cycle  success {success_time(run.trajectory):5.1f} s  "
              f"max|x| {np.abs(run.trajectory.column('x')).max():.2f} m")
    med = float(np.median(walls))
    print(f"median: {med * 1e3:.1f} ms for {args.duration:g} s -> real-time factor x{args.duration / med:.0f} "
          f"({cycles} SAC cycles of {cfg.horizon:g} s horizon, dt {cfg.dt:.4f} s, K = {definition.space.K})")


if __name__ == "__main__":
    main()
