"""Cart-pole with four features (theta, theta_dot, x, x_dot) against the paper's two, track barrier off.

    python benchmarks/track_features.py [--seeds 3] [--duration 30] [--K4 4] [--representation spectral|kernel|both]

Positives: the expert's three optimal demonstrations (energy-shaping swing-up, LQR balance; seed 0).
Negatives: two scripted runs that push the hanging cart into each end of the track and hold it there
(3 m/s^2 towards the end; the braking limit stops it 5 cm short). Both definitions are posneg
(gamma = 0.5) from the same demos: (theta, theta_dot) with K = 10, and the four states with K = --K4
(the 4-D basis has (K+1)^4 terms); a posonly definition over the four states tells what the negatives add. The reconstructions run on the study's cart-pole with its track
barrier switched off (track_half_length 50 m: the braking limit and the soft wall on x are then far
away; the speed limit and the other walls stay), so only the definition can keep the cart near the
centre. Prints, per definition and seed, the share of the run with |x| <= 4 m, the time in the
success set and the wall time.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ergimit.control.sac import reconstruct
from ergimit.definitions import cartpole_features, learn, state_features
from ergimit.evaluation import success_time
from ergimit.synthetic import cartpole_track_task
from ergimit.systems import CartPole


def demos():
    """(plant, positives, negatives): the expert's three optimal demos and the two track-end runs
    (`ergimit.synthetic.cartpole_track_task`)."""
    task = cartpole_track_task()
    return task.plant, task.positives, task.negatives


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--K4", type=int, default=4)
    ap.add_argument("--representation", choices=("spectral", "kernel", "both"), default="spectral",
                    help="kernel: the 4-feature definitions also (or, with kernel, only) in the kernel representation "
                         "(--frequencies, bandwidth by Scott's rule over the demos' samples)")
    ap.add_argument("--frequencies", type=int, default=64)
    ap.add_argument("--negative-weight", type=float, default=0.5)
    ap.add_argument("--bandwidth-factor", type=float, default=1.0,
                    help="kernel: the bandwidth as this multiple of Scott's rule (an investigation, not a default)")
    args = ap.parse_args(argv)
    plant, pos, neg = demos()
    for d in neg:
        print(f"negative {d.source}: |x| > 4 m for {np.mean(np.abs(d.column('x')) > 4):.0%} of its {d.duration:.0f} s")
    four = state_features(plant, ("theta", "theta_dot", "x", "x_dot"), args.K4)
    g = args.negative_weight
    defs = {}
    if args.representation != "kernel":
        defs.update({"theta,theta_dot (K=10)": learn(cartpole_features(), pos, neg, negative_weight=g),
                     f"theta,theta_dot,x,x_dot (K={args.K4})": learn(four, pos, neg, negative_weight=g),
                     f"posonly, 4 features (K={args.K4})": learn(four, pos)})
    if args.representation != "spectral":
        kw = dict(representation="kernel", frequencies=args.frequencies)
        if args.bandwidth_factor != 1.0:
            from ergimit.kernel_ergodic import scott_bandwidth

            samples = np.vstack([four.features(d) for d in pos + neg])
            kw["bandwidth"] = args.bandwidth_factor * scott_bandwidth(samples, four.lo, four.hi)
        defs.update({f"kernel posneg, 4 features (m={args.frequencies})": learn(four, pos, neg, negative_weight=g,
                                                                                 **kw),
                     f"kernel posonly, 4 features (m={args.frequencies})": learn(four, pos, **kw)})
        kd = defs[f"kernel posneg, 4 features (m={args.frequencies})"]
        print(f"kernel bandwidth ({args.bandwidth_factor:g} x Scott):", ", ".join(f"{n} {v:.3g}" for n, v in zip(four.names, kd.basis.sigma)))
    free = CartPole(track_half_length=50.0)
    for label, d in defs.items():
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            traj = reconstruct(d, free, args.duration, seed=seed).trajectory
            wall = time.perf_counter() - t0
            x = traj.column("x")
            print(f"{label:30s} seed {seed}: |x| <= 4 m for {np.mean(np.abs(x) <= 4.0):6.1%}, max|x| "
                  f"{np.abs(x).max():6.2f} m, success {success_time(traj):5.1f} s, {wall:6.1f} s wall", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
