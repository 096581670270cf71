"""Benchmark: wall time of a 30 s cart-pole reconstruction (`upright`, study plant), alone or against a commit.

    python benchmarks/bench_engine.py [--seeds 5] [--duration 30] [--cpu 0]
    python benchmarks/bench_engine.py --compare REV [--seeds 5] [--cpu 0]

Prints the real-time factor, the time per MPC (SAC) cycle and the outcome of each run. The first call
compiles the numba kernels (cached on disk afterwards) and is reported separately, untimed.

With --compare REV, REV is checked out in a temporary `git worktree` and both trees run in their own
worker process (PYTHONPATH = that tree, so each runs its own ergimit; both pinned to --cpu if given);
the seeds are run old and new alternately (old, new; new, old; ...), and each run's trajectory CSV is
hashed (sha256) to tell whether both trees give the same trajectory for the same seed.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def worker(duration: float) -> int:
    """Serve runs over stdin/stdout: read a seed a line, answer one JSON line (wall, cycles, sha256, ...)."""
    import hashlib

    import numpy as np

    import ergimit
    from ergimit.control.sac import SACConfig, reconstruct
    from ergimit.definitions import upright
    from ergimit.evaluation import success_time
    from ergimit.systems import load_plant
    from ergimit.trajectories import write_trajectory

    plant, definition, cfg = load_plant(), upright(), SACConfig()
    t0 = time.perf_counter()
    reconstruct(definition, plant, 0.5, seed=0, config=cfg)
    cycles = int(round(duration / cfg.dt / cfg.replan_every))
    print(json.dumps({"ready": True, "first_call_s": time.perf_counter() - t0, "package": ergimit.__file__,
                      "cycles": cycles, "horizon": cfg.horizon, "dt": cfg.dt, "K": definition.space.K}), flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for line in sys.stdin:
            seed = int(line)
            t0 = time.perf_counter()
            run = reconstruct(definition, plant, duration, seed=seed, config=cfg)
            wall = time.perf_counter() - t0
            path = Path(tmp) / "run.csv"
            write_trajectory(path, run.trajectory)
            print(json.dumps({"seed": seed, "wall": wall, "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
                              "success_s": float(success_time(run.trajectory)),
                              "max_abs_x": float(np.abs(run.trajectory.column("x")).max())}), flush=True)
    return 0


class Worker:
    """A worker process running one tree's ergimit."""

    def __init__(self, tree: Path, duration: float, cpu: int | None):
        env = {**os.environ, "PYTHONPATH": str(tree)}
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--duration", str(duration)]
        if cpu is not None:
            cmd = ["taskset", "-c", str(cpu), *cmd]
        self.proc = subprocess.Popen(cmd, cwd=tree, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.info = self._read()

    def _read(self) -> dict:
        line = self.proc.stdout.readline()
        if not line:
            raise SystemExit(f"bench_engine: error: the worker of {self.proc.args} stopped (see above).")
        return json.loads(line)

    def run(self, seed: int) -> dict:
        self.proc.stdin.write(f"{seed}\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()


def line(label: str, r: dict, duration: float, cycles: int) -> str:
    return (f"{label}seed {r['seed']}: {r['wall'] * 1e3:7.1f} ms  real-time x{duration / r['wall']:6.0f}  "
            f"{r['wall'] / cycles * 1e6:7.1f} us/SAC cycle  success {r['success_s']:5.1f} s  "
            f"max|x| {r['max_abs_x']:.2f} m  sha256 {r['sha256'][:12]}")


def git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, check=True, capture_output=True, text=True).stdout.strip()


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="runs (seeds 0..N-1) per tree (default 5)")
    ap.add_argument("--duration", type=float, default=30.0, help="seconds of each run (default 30)")
    ap.add_argument("--compare", metavar="REV", default=None, help="also run commit REV, alternately")
    ap.add_argument("--cpu", type=int, default=None, help="pin the worker(s) to this CPU (taskset)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.duration <= 0:
        ap.error("--seeds must be at least 1 and --duration positive")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.worker:
        return worker(args.duration)
    trees, tmp = {"new": ROOT}, None
    if args.compare:
        sha = git("rev-parse", "--verify", f"{args.compare}^{{commit}}")
        tmp = Path(tempfile.mkdtemp(prefix="ergimit-bench-engine-")) / f"tree-{sha[:10]}"
        git("worktree", "add", "--detach", str(tmp), sha)
        trees = {"old": tmp, "new": ROOT}
        print(f"old: {args.compare} = {sha[:10]} ({tmp}); new: this tree ({ROOT}, HEAD {git('rev-parse', '--short=10', 'HEAD')})")
    try:
        workers = {label: Worker(tree, args.duration, args.cpu) for label, tree in trees.items()}
        print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores"
              + (f", workers pinned to CPU {args.cpu}" if args.cpu is not None else ""))
        for label, w in workers.items():
            print(f"{label}: ergimit from {w.info['package']}; first call (compile or load cache): "
                  f"{w.info['first_call_s']:.2f} s")
        results = {label: [] for label in workers}
        for seed in range(args.seeds):
            order = list(workers) if seed % 2 == 0 else list(reversed(workers))
            for label in order:
                r = workers[label].run(seed)
                results[label].append(r)
                print(line(f"{label:4s} " if args.compare else "", r, args.duration, workers[label].info["cycles"]),
                      flush=True)
        for w in workers.values():
            w.close()
        med = {label: statistics.median(r["wall"] for r in rs) for label, rs in results.items()}
        for label, m in med.items():
            info, cycles = workers[label].info, workers[label].info["cycles"]
            print(f"{label + ' ' if args.compare else ''}median: {m * 1e3:.1f} ms for {args.duration:g} s -> real-time "
                  f"factor x{args.duration / m:.0f}, {m / cycles * 1e6:.1f} us per SAC cycle ({cycles} SAC cycles of "
                  f"{info['horizon']:g} s horizon, dt {info['dt']:.4f} s, K = {info['K']})")
        if args.compare:
            same = [a["sha256"] == b["sha256"] for a, b in zip(results["old"], results["new"])]
            per_cycle = {label: med[label] / workers[label].info["cycles"] for label in med}
            print(f"cost per SAC cycle: new/old {per_cycle['new'] / per_cycle['old']:.3f} (new is "
                  f"{per_cycle['old'] / per_cycle['new']:.2f}x "
                  f"as fast); trajectories identical for {sum(same)} of {len(same)} seeds"
                  + ("" if all(same) else f" (differ: seeds {', '.join(str(i) for i, s in enumerate(same) if not s)})"))
        return 0
    finally:
        if tmp is not None:
            subprocess.run(["git", "worktree", "remove", "--force", str(tmp)], cwd=ROOT, capture_output=True)
            tmp.parent.rmdir() if tmp.parent.exists() and not any(tmp.parent.iterdir()) else None


if __name__ == "__main__":
    sys.exit(main())
