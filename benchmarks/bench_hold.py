"""Catch and hold on the study cart-pole: time inside, longest unbroken stay, cart within 4 m, exits.

For `upright` (seeds 0-4 by default) and any task definitions given, 30 s from the hanging start. An exit
is a step from inside the success set to outside it, counted as a theta_dot exit when |theta| < 0.4 still
holds (a spike of the balance), else a theta exit (the pole leaves).
Usage: python benchmarks/bench_hold.py [DEF.json ...] [--seeds 5] [--controller sac|sac+ilqr] [--SET NAME=VALUE ...]
"""

import argparse
import time

import numpy as np

from ergimit.commands.helpers import sac_config
from ergimit.control.sac import reconstruct
from ergimit.definitions import TaskDefinition, upright
from ergimit.evaluation import SUCCESS_THETA, inside_success, success_time
from ergimit.systems import load_plant
from ergimit.trajectories import wrap_angle


def hold(traj) -> dict:
    """Outcomes of one run: seconds inside, longest stay, share of time |x| <= 4 m, exits by kind, bangs."""
    th, thd, x = wrap_angle(traj.column("theta")), traj.column("theta_dot"), traj.column("x")
    inside = inside_success(th, thd)
    dt = np.diff(traj.t)
    best = run = 0.0
    for d, ok in zip(dt, inside[:-1]):
        run = run + d if ok else 0.0
        best = max(best, run)
    exits = np.flatnonzero(inside[:-1] & ~inside[1:]) + 1
    by_theta_dot = int(np.sum(np.abs(th[exits]) < SUCCESS_THETA))
    u = traj.u[:-1, 0]
    return {"inside": success_time(traj), "stay": best, "x4": float(np.mean(np.abs(x) <= 4.0)),
            "max_x": float(np.abs(x).max()), "exits_theta_dot": by_theta_dot, "exits_theta": len(exits) - by_theta_dot,
            "saturated_while_inside": float(np.mean(np.abs(u[inside[:-1]]) >= 19.99)) if inside[:-1].any() else 0.0}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("definitions", nargs="*", metavar="DEF.json")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--SET", nargs="*", default=[], metavar="NAME=VALUE", help="SACConfig overrides")
    args = ap.parse_args()
    plant, cfg = load_plant(), sac_config(args.SET)
    print(f"controller {cfg.controller}, dt {cfg.dt:.4f} s, horizon {cfg.horizon:g} s; overrides {args.SET or 'none'}")
    tasks = [("upright", upright())] + [(p, TaskDefinition.load(p)) for p in args.definitions]
    for name, definition in tasks:
        rows = []
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            r = hold(reconstruct(definition, plant, args.duration, seed=seed, config=cfg).trajectory)
            rows.append(r)
            print(f"{name} seed {seed}: inside {r['inside']:5.1f} s  longest stay {r['stay']:5.1f} s  "
                  f"|x| <= 4 m {100 * r['x4']:5.1f} %  max|x| {r['max_x']:.2f} m  exits theta_dot/theta "
                  f"{r['exits_theta_dot']}/{r['exits_theta']}  |u| saturated while inside "
                  f"{100 * r['saturated_while_inside']:4.1f} %  ({time.perf_counter() - t0:.1f} s wall)")
        print(f"{name}: median inside {np.median([r['inside'] for r in rows]):.1f} s, median longest stay "
              f"{np.median([r['stay'] for r in rows]):.1f} s, worst |x| <= 4 m share "
              f"{100 * min(r['x4'] for r in rows):.1f} %")


if __name__ == "__main__":
    main()
