"""Benchmark: accuracy of the kernel metric (random Fourier features on a lattice) against a brute-force
evaluation, the exact double sum of the kernel the frequencies are drawn from.

    python benchmarks/kernel_accuracy.py [--seeds 5] [--samples 120]

Target: posneg (gamma = 0.5) of the cart-pole expert's three optimal demos against two track-end runs
(benchmarks/track_features.py), each demo subsampled to --samples rows; the trajectory: one 30 s
reconstruction of the study's upright definition. Bandwidth by Scott's rule over the demos' samples.
For m = 16 .. 512 frequencies and seeds 0 .. --seeds - 1, prints the relative error
(eps_rff - eps_exact) / eps_exact in 2-D (theta, theta_dot) and 4-D (+ x, x_dot): median and worst |error|.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from ergimit.definitions import cartpole_features, learn, state_features, upright  # noqa: E402
from ergimit.kernel_ergodic import brute_force_metric  # noqa: E402
from ergimit.trajectories import Trajectory  # noqa: E402


def subsample(d: Trajectory, rows: int) -> Trajectory:
    idx = np.unique(np.linspace(0, len(d.t) - 1, rows).round().astype(int))
    return Trajectory(d.t[idx], d.states[idx], d.u[idx], d.state_names, d.input_names, d.source)


def trapezoid(t):
    w = np.zeros_like(t)
    w[:-1] += np.diff(t) / 2
    w[1:] += np.diff(t) / 2
    return w / (t[-1] - t[0])


def main(argv=None) -> int:
    from track_features import demos

    from ergimit.control.sac import reconstruct

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--samples", type=int, default=120)
    args = ap.parse_args(argv)
    plant, pos, neg = demos()
    pos = [subsample(d, args.samples) for d in pos]
    neg = [subsample(d, args.samples) for d in neg]
    run = subsample(reconstruct(upright(), plant, 30.0, seed=0).trajectory, 4 * args.samples)
    gamma = 0.5
    Tp, Tn = sum(d.duration for d in pos), sum(d.duration for d in neg)
    wy = np.concatenate([trapezoid(d.t) * d.duration / Tp / (1 - gamma) for d in pos]
                        + [-gamma * trapezoid(d.t) * d.duration / Tn / (1 - gamma) for d in neg])
    spaces = {"2-D": cartpole_features(),
              "4-D": state_features(plant, ("theta", "theta_dot", "x", "x_dot"), 4)}
    print(f"{'space':5s} {'m':>5s} {'median |rel err|':>17s} {'worst':>8s}   per seed")
    for label, space in spaces.items():
        y = np.vstack([space.features(d) for d in pos + neg])
        x = space.features(run)
        exact = None
        for m in (16, 32, 64, 128, 256, 512):
            errs = []
            for seed in range(args.seeds):
                d = learn(space, pos, neg, negative_weight=gamma, representation="kernel", frequencies=m,
                          frequency_seed=seed)
                b = d.basis
                eps = float(np.sum((b.c_k(run.t, x) - d.phi_k) ** 2))
                if exact is None:   # the same kernel for every m and seed (Scott's rule on the same samples)
                    exact = brute_force_metric(b, b.exact_kernel, x, trapezoid(run.t), y, wy)
                    print(f"{label}: bandwidth {np.round(b.sigma, 4).tolist()}, exact eps {exact:.6g}")
                errs.append((eps - exact) / exact)
            a = np.abs(errs)
            print(f"{label:5s} {m:5d} {np.median(a):17.4f} {a.max():8.4f}   {' '.join(f'{e:+.3f}' for e in errs)}",
                  flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
