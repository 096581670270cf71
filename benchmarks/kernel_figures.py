"""Fig. 2-style pictures of one task definition in both representations, with their reconstructions.

    python benchmarks/kernel_figures.py [--duration 30] [--out docs/img]

The definition: posneg (gamma = 0.5) over (theta, theta_dot) from the cart-pole expert's three optimal demos
and two track-end runs (benchmarks/track_features.py); spectral K = 10 and kernel (64 frequencies, bandwidth by
Scott's rule over the demos' samples). Writes fig2-spectral.png and fig2-kernel.png (the study's expert figure:
the density heat map with the reconstruction as dots, and its time series) and prints each run's outcome.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from ergimit.control.sac import reconstruct  # noqa: E402
from ergimit.definitions import cartpole_features, learn  # noqa: E402
from ergimit.evaluation import success_time  # noqa: E402
from ergimit.figures.cartpole import expert_figure  # noqa: E402


def main(argv=None) -> int:
    from track_features import demos

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--out", default="docs/img")
    args = ap.parse_args(argv)
    plant, pos, neg = demos()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for rep in ("spectral", "kernel"):
        d = learn(cartpole_features(), pos, neg, representation=rep)
        traj = reconstruct(d, plant, args.duration, seed=0).trajectory
        label = "spectral K = 10" if rep == "spectral" else f"kernel, m = {d.basis.m}, sigma = " \
            f"({d.basis.sigma[0]:.3g} rad, {d.basis.sigma[1]:.3g} rad/s)"
        fig = expert_figure(d, traj, title=f"posneg, {label}")
        fig.savefig(out / f"fig2-{rep}.png", dpi=110)
        print(f"{rep}: success {success_time(traj):.1f} s of {args.duration:g} s -> {out / f'fig2-{rep}.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
