"""Benchmark: the cost of one control cycle against the feature dimension, spectral and kernel representations.

    python benchmarks/kernel_cost.py [--duration 10] [--repeats 3] [--frequencies 64] [--skip-spectral-4d]

One process, one core (pin it with `taskset -c 0`); every configuration is compiled and run once untimed,
then the configurations are run `--repeats` times each, alternately (the order rotates every round), and the
median wall of each is divided by its control cycles (duration / dt). Ratios are against the study's default,
the cart-pole's (theta, theta_dot) with the spectral basis K = 10.

Features 2, 3, 4: the study's cart-pole (theta, theta_dot, x, x_dot), definitions posneg from the expert's three
optimal demos and two track-end runs (benchmarks/track_features.py). Features 6: the 3-D double integrator
(x, y, z and their velocities; the cart-pole has 4 states), posonly from a Lissajous demo; its 2-feature
spectral K = 10 run is printed as the plant's own reference. The spectral 4-D K = 10 (14 641 terms) is run
beside the kernel; the spectral 6-D (1.8e6 terms) is not. The controller is the study's (sac+ilqr, 2 s
horizon, 30 Hz), the bandwidth Scott's rule over the demos' samples.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from ergimit.control.sac import SACConfig, reconstruct  # noqa: E402
from ergimit.definitions import FeatureSpace, cartpole_features, learn, state_features  # noqa: E402
from ergimit.systems import DoubleIntegrator  # noqa: E402
from ergimit.trajectories import Trajectory  # noqa: E402

CARTPOLE_FEATURES = {2: ("theta", "theta_dot"), 3: ("theta", "theta_dot", "x"), 4: ("theta", "theta_dot", "x", "x_dot")}


def lissajous(T: float = 30.0, rate: float = 60.0) -> Trajectory:
    t = np.arange(int(T * rate)) / rate
    pos = np.column_stack([0.5 + 0.3 * np.sin(0.5 * t), 0.5 + 0.3 * np.sin(0.7 * t + 1), 0.5 + 0.3 * np.sin(0.3 * t)])
    vel = np.column_stack([0.15 * np.cos(0.5 * t), 0.21 * np.cos(0.7 * t + 1), 0.09 * np.cos(0.3 * t)])
    return Trajectory(t, np.hstack([pos, vel]), np.full((len(t), 3), np.nan),
                      ("x", "y", "z", "x_dot", "y_dot", "z_dot"), ("a_x", "a_y", "a_z"), "lissajous")


def configurations(m: int, spectral_4d: bool):
    """(label, definition, plant, x0 or None) in the order of the table."""
    from track_features import demos

    plant, pos, neg = demos()
    out = [("spectral 2-D K=10 (reference)", learn(cartpole_features(), pos, neg), plant, None)]
    for n, names in CARTPOLE_FEATURES.items():
        space = cartpole_features() if n == 2 else state_features(plant, names, 10)
        if n == 3:
            out.append(("spectral 3-D K=10", learn(space, pos, neg), plant, None))
        if n == 4 and spectral_4d:
            out.append(("spectral 4-D K=10", learn(space, pos, neg), plant, None))
        out.append((f"kernel {n}-D m={m}", learn(space, pos, neg, representation="kernel", frequencies=m), plant, None))
    di = DoubleIntegrator(dims=3, accel_limit=0.5, speed_limit=0.3)
    demo = lissajous()
    box6 = FeatureSpace(demo.state_names, (0, 0, 0, -0.3, -0.3, -0.3), (1, 1, 1, 0.3, 0.3, 0.3), (False,) * 6, 10)
    box2 = FeatureSpace(("x", "y"), (0, 0), (1, 1), (False, False), 10)
    x0 = np.array([0.5, 0.5, 0.5, 0.0, 0.0, 0.0])
    out.append(("double integrator: spectral 2-D K=10", learn(box2, [demo]), di, x0))
    out.append((f"double integrator: kernel 6-D m={m}",
                learn(box6, [demo], representation="kernel", frequencies=m), di, x0))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--frequencies", type=int, default=64)
    ap.add_argument("--skip-spectral-4d", action="store_true", help="leave out the spectral 4-D run (~20 s a run)")
    args = ap.parse_args(argv)
    cfg = SACConfig()
    cycles = int(round(args.duration / cfg.dt))
    confs = configurations(args.frequencies, not args.skip_spectral_4d)
    cpus = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else "?"
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cpus, affinity {sorted(cpus)}, "
          f"python {platform.python_version()}; load {os.getloadavg()[0]:.2f}")
    print(f"{len(confs)} configurations, {args.duration:g} s runs ({cycles} control cycles), {args.repeats} rounds, "
          f"alternated; controller {cfg.controller}, horizon {cfg.horizon:g} s")
    for label, d, plant, x0 in confs:   # compile, untimed
        reconstruct(d, plant, 0.2, seed=0, config=cfg, x0=x0)
    walls = {label: [] for label, *_ in confs}
    for r in range(args.repeats):
        order = confs[r % len(confs):] + confs[:r % len(confs)]
        for label, d, plant, x0 in order:
            t0 = time.perf_counter()
            reconstruct(d, plant, args.duration, seed=r, config=cfg, x0=x0)
            walls[label].append(time.perf_counter() - t0)
    ref = statistics.median(walls[confs[0][0]]) / cycles
    print(f"\n{'configuration':40s} {'terms':>7s} {'ms/cycle':>9s} {'x ref':>7s} {'real time':>10s}")
    for label, d, *_ in confs:
        per = statistics.median(walls[label]) / cycles
        terms = d.basis.Lambda_k.shape[0]
        print(f"{label:40s} {terms:7d} {1e3 * per:9.3f} {per / ref:7.2f} {'x%.1f' % (cfg.dt / per):>10s}")
    print("\nwalls (s) per round: " + "; ".join(f"{k}: {', '.join(f'{w:.2f}' for w in v)}" for k, v in walls.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
