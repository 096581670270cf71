"""Benchmark: the whole study pipeline (default: config/config.yaml, 24 subjects) from nothing to the reports.

    python benchmarks/bench_pipeline.py [--cores 2] [--configfile config/small.yaml] [--target all] [--keep DIR]

Runs Snakemake in a fresh working directory and prints the wall time, the peak memory of the whole process
tree (the sum of the resident sets of Snakemake and its jobs, sampled every 0.2 s from /proc) and of the
largest single process, and the number of jobs a rule. Linux only (/proc).
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def tree_rss_mb(root: int) -> float:
    """Resident memory (MB) of process `root` and all its descendants."""
    children = collections.defaultdict(list)
    rss = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            status = Path(f"/proc/{entry}/status").read_text()
        except OSError:
            continue
        ppid = re.search(r"^PPid:\s+(\d+)", status, re.M)
        vm = re.search(r"^VmRSS:\s+(\d+) kB", status, re.M)
        if ppid:
            children[int(ppid.group(1))].append(int(entry))
        rss[int(entry)] = int(vm.group(1)) if vm else 0
    total, stack = 0, [root]
    while stack:
        pid = stack.pop()
        total += rss.get(pid, 0)
        stack += children.get(pid, [])
    return total / 1024.0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cores", default="2")
    parser.add_argument("--configfile", default=str(ROOT / "config" / "config.yaml"))
    parser.add_argument("--target", default="cartpole_all", help="Snakemake target (default: the cart-pole study)")
    parser.add_argument("--keep", default=None, metavar="DIR", help="working directory to use and keep")
    args = parser.parse_args(argv)
    work = Path(args.keep or tempfile.mkdtemp(prefix="ergimit-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "snakemake", args.target, "-s", str(ROOT / "Snakefile"), "--directory", str(work),
           "--cores", args.cores, "--configfile", str(Path(args.configfile).resolve()),
           "--config", f"results_dir={work / 'results'}"]
    log = work / "snakemake.log"
    peak = 0.0
    t0 = time.perf_counter()
    with log.open("w") as fh:
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=fh, stderr=subprocess.STDOUT)
        done = threading.Event()

        def sample():
            nonlocal peak
            while not done.is_set():
                peak = max(peak, tree_rss_mb(proc.pid))
                time.sleep(0.2)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        rc = proc.wait()
        done.set()
        sampler.join()
    wall = time.perf_counter() - t0
    largest = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    jobs = collections.Counter(re.findall(r"^(?:local)?(?:rule|checkpoint) (\w+):", log.read_text(), re.M))
    print(f"config       {args.configfile} (target {args.target})")
    print(f"cores        {args.cores}")
    print(f"exit status  {rc}")
    print(f"wall time    {wall:.1f} s")
    print(f"peak memory  {peak:.0f} MB (process tree), {largest:.0f} MB (largest single process)")
    print("jobs         " + ", ".join(f"{name} {n}" for name, n in jobs.items()) + f" (total {sum(jobs.values())})")
    print(f"log          {log}")
    return rc


if __name__ == "__main__":
    sys.exit(main())
