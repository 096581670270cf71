"""Benchmark of the simulated study: wall time, peak memory and file sizes.

    python benchmarks/bench_simulate.py [--seed 1] [--jobs 2]

Prints the closed loop alone (24 participants x 90 attempts x 1800 steps, in memory), the whole
`write_simulated_study` (simulation, CSV formatting, gzip, files) with the given worker count, the
expert study, and the sizes of what was written. Peak memory is the largest resident set of this
process and of any worker process (ru_maxrss).
"""

from __future__ import annotations

import argparse
import resource
import shutil
import tempfile
import time
from pathlib import Path

from ergimit.study.expert import write_expert_study
from ergimit.study.format import DEFAULT_PROTOCOL
from ergimit.study.simulate import draw_population, simulate_participant, write_simulated_study
from ergimit.systems import load_plant


def peak_mb() -> tuple[float, float]:
    """(this process, largest finished child) peak resident set in MB."""
    return (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)


def size_mb(folder: Path, pattern: str = "*") -> float:
    return sum(p.stat().st_size for p in folder.rglob(pattern) if p.is_file()) / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    plant = load_plant()

    list(simulate_participant(draw_population(1, 0)[0], 0, plant, {**DEFAULT_PROTOCOL, "attempts_per_set": 1,
                                                                   "sets": 1}, 0))   # numba cache load
    start = time.perf_counter()
    steps = 0
    for i, p in enumerate(draw_population(24, args.seed)):
        for _, _, states, _ in simulate_participant(p, i, plant, DEFAULT_PROTOCOL, args.seed):
            steps += len(states)
    loop = time.perf_counter() - start
    print(f"closed loop only: {steps} steps in {loop:.2f} s ({steps / loop / 1e6:.2f} M steps/s)")

    out = Path(tempfile.mkdtemp(prefix="bench_simulate_"))
    try:
        start = time.perf_counter()
        write_simulated_study(out / "study", args.seed, workers=args.jobs)
        wall = time.perf_counter() - start
        me, child = peak_mb()
        print(f"write_simulated_study (24 x 3 x 30 x 30 s, {args.jobs} worker(s)): {wall:.1f} s wall, "
              f"peak RSS {me:.0f} MB (main), {child:.0f} MB (largest worker)")
        trials = out / "study" / "trials"
        print(f"  trials/*.csv.gz: {size_mb(trials):.1f} MB in {len(list(trials.iterdir()))} files; "
              f"whole folder {size_mb(out / 'study'):.1f} MB")
        start = time.perf_counter()
        write_simulated_study(out / "one", args.seed, n_subjects=1, suffix=".csv")
        print(f"  one subject as plain CSV: {size_mb(out / 'one' / 'trials'):.1f} MB "
              f"({time.perf_counter() - start:.1f} s); x 24 for the study uncompressed")
        start = time.perf_counter()
        write_expert_study(out / "expert", args.seed)
        print(f"write_expert_study: {time.perf_counter() - start:.1f} s, {size_mb(out / 'expert'):.1f} MB")
    finally:
        shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
