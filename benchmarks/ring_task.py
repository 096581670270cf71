"""Synthetic first-move task: a 2-D double integrator (the arm's limits and SAC settings, K = 8) on a 1 m box,
target uniform on the ring 0.25 < r < 0.45 around the centre, a hole r < 0.2 of density -1x uniform.

    python benchmarks/ring_task.py [--runs 20] [--duration 30] [--horizon 1.0] [--keep-out] [--representation kernel]

Prints, per run, whether and when the run entered the hole and the fraction of time inside it.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from ergimit.arm.plan import ARM_SAC
from ergimit.control.sac import reconstruct
from ergimit.definitions import FeatureSpace, TaskDefinition
from ergimit.systems import DoubleIntegrator

CENTRE = np.array([0.5, 0.5])
RING = (0.25, 0.45)
HOLE = 0.2


def ring_definition(K: int = 8, hole_density: float = -1.0, representation: str = "spectral",
                    frequencies: int = 64, seed: int = 0, bandwidth=None) -> TaskDefinition:
    """Unit-mass density: hole_density (x uniform = 1 / m^2) inside r < HOLE, uniform on the ring, 0 elsewhere.

    representation "kernel": the same signed density as a 256 x 256 midpoint sample measure, bandwidth by
    Scott's rule over 1800 samples of the ring (a 30 s demonstration at 60 Hz), fixed before any run."""
    space = FeatureSpace(("x", "y"), (0.0, 0.0), (1.0, 1.0), (False, False), K)
    a_ring = np.pi * (RING[1] ** 2 - RING[0] ** 2)
    a_hole = np.pi * HOLE ** 2
    ring_level = (1.0 - hole_density * a_hole) / a_ring

    def density(p):
        r = np.hypot(*(p - CENTRE).T)
        return np.where(r < HOLE, hole_density, np.where((r > RING[0]) & (r < RING[1]), ring_level, 0.0))

    if representation == "kernel":
        from ergimit.kernel_ergodic import kernel_space

        rng = np.random.default_rng(seed)
        ang, rad = rng.uniform(0, 2 * np.pi, 1800), np.sqrt(rng.uniform(RING[0] ** 2, RING[1] ** 2, 1800))
        ring_samples = CENTRE + np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
        space = kernel_space(space, ring_samples, frequencies, seed, bandwidth)
    phi = space.basis.phi_k_from_density(density, points_per_dim=256)
    return TaskDefinition(space, phi, {"method": "synthetic-ring"})


def ring_starts(n: int, seed: int = 0) -> np.ndarray:
    """Starts at rest on the ring (0.3 < r < 0.4), uniform angle: the ring's mass lies across the hole."""
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0, 2 * np.pi, n)
    r = rng.uniform(0.3, 0.4, n)
    return CENTRE + np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def run_ring(start, duration: float, sac=ARM_SAC, seed: int = 0, safety=None, definition=None):
    plant = DoubleIntegrator(dims=2, accel_limit=0.5, speed_limit=0.1)
    kw = {} if safety is None else {"safety": safety}
    rec = reconstruct(definition or ring_definition(), plant, duration, seed=seed, config=sac, x0=np.r_[start, 0.0, 0.0],
                      bounds=np.array([[0.0, 1.0], [0.0, 1.0]]), **kw)
    xy = rec.trajectory.states[:, :2]
    r = np.hypot(*(xy - CENTRE).T)
    inside = r < HOLE
    t = rec.trajectory.t
    first = float(t[np.argmax(inside)]) if inside.any() else float("nan")
    return inside.any(), first, float(inside.mean()), float(r.min()), rec


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--horizon", type=float, default=None)
    ap.add_argument("--eta", type=float, default=None, help="running density weight (SACConfig.density_weight)")
    ap.add_argument("--keep-out", action="store_true", help="declare the hole as a CBF keep-out disc")
    ap.add_argument("--representation", choices=("spectral", "kernel"), default="spectral")
    ap.add_argument("--frequencies", type=int, default=64, help="kernel: random frequencies")
    ap.add_argument("--bandwidth", type=float, default=None, help="kernel: bandwidth in m (default: Scott's rule)")
    a = ap.parse_args()
    definition = ring_definition(representation=a.representation, frequencies=a.frequencies, bandwidth=a.bandwidth)
    if a.representation == "kernel":
        print(f"kernel: m = {definition.basis.m}, bandwidth {definition.basis.sigma.round(4).tolist()} m "
              f"({'given' if a.bandwidth else 'Scott'})")
    sac = ARM_SAC if a.horizon is None else replace(ARM_SAC, horizon=a.horizon)
    if a.eta is not None:
        sac = replace(sac, density_weight=a.eta)
    safety = None
    if a.keep_out:
        from ergimit.control.cbf import SafetySet, disc
        safety = SafetySet(keep_out=(disc(CENTRE, HOLE),))
    entered, metrics = 0, []
    t0 = time.perf_counter()
    for i, s in enumerate(ring_starts(a.runs)):
        hit, first, frac, rmin, rec = run_ring(s, a.duration, sac, seed=i, safety=safety, definition=definition)
        metrics.append(rec.epsilon[-1])
        entered += hit
        print(f"run {i + 1:2d} start ({s[0]:.3f}, {s[1]:.3f}) entered {hit!s:5} first {first:5.2f} s "
              f"inside {100 * frac:4.1f} %  r_min {rmin:.6f}")
    print(f"entered the hole in {entered} of {a.runs} runs; final metric median {np.median(metrics):.3g} "
          f"({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
