"""Benchmark: the whole study pipeline from nothing to the reports, alone or against another commit.

    python benchmarks/bench_pipeline.py [--target all] [--configfile config/config.yaml] [--cores 2] [--keep DIR]
    python benchmarks/bench_pipeline.py --compare REV [--repeat N] [--no-warmup] ...

Alone, it runs Snakemake on this working tree in a fresh working directory. With --compare REV, it also
checks REV out in a temporary `git worktree` and runs the same target there, each tree with its own
results folder and PYTHONPATH (so each runs its own ergimit), old and new alternately (old, new; then
new, old; ... for --repeat N rounds). Before timing, each tree is warmed up once on config/small.yaml
(numba compiles into each tree's __pycache__; a fresh worktree would otherwise pay it in its first run).

Printed for each run: the wall time; the peak memory of the whole process tree (the sum of the resident
sets of Snakemake and its jobs, sampled every 0.2 s from /proc) and of the largest single process
(getrusage(RUSAGE_CHILDREN).ru_maxrss of a wrapper around Snakemake); a per-rule table (jobs, total
and per-job seconds, from Snakemake's own records: .snakemake/metadata starttime/endtime of each job's
outputs). With --compare: the old/new ratios (median over rounds) and whether the results' tables
(*.csv, *.tsv, summary.md files) are byte-identical. Linux only (/proc).

A relative --configfile is resolved in each tree (each runs its own copy of the config); an absolute one is
shared. The working tree is measured as it is, uncommitted changes included ("new" = this tree).
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TABLE_SUFFIXES = (".csv", ".tsv")
TABLE_NAMES = ("summary.md",)
# a wrapper around Snakemake: the largest resident set (kB) of any process it waited for, written to argv[1]
MAXRSS_WRAPPER = ("import resource, subprocess, sys; rc = subprocess.call(sys.argv[2:]); "
                  "open(sys.argv[1], 'w').write(str(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)); "
                  "sys.exit(rc)")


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


def snakefile_of(tree: Path) -> Path:
    for rel in ("workflow/Snakefile", "Snakefile"):
        if (tree / rel).is_file():
            return tree / rel
    raise SystemExit(f"bench_pipeline: error: no Snakefile (workflow/Snakefile or Snakefile) in {tree}.")


def rule_times(work: Path) -> dict[str, list[float]]:
    """Rule -> wall seconds of each of its jobs, from Snakemake's metadata records in `work`/.snakemake:
    a job's outputs share a job hash; it ran from its earliest start time to its latest end time."""
    jobs: dict[tuple[str, int], list[float]] = {}
    folder = work / ".snakemake" / "metadata"
    for path in sorted(folder.iterdir()) if folder.is_dir() else []:
        try:
            record = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if record.get("starttime") is None or record.get("endtime") is None:
            continue
        key = (record["rule"], record.get("job_hash"))
        start, end = jobs.get(key, (record["starttime"], record["endtime"]))
        jobs[key] = [min(start, record["starttime"]), max(end, record["endtime"])]
    out: dict[str, list[float]] = collections.defaultdict(list)
    for (rule, _), (start, end) in sorted(jobs.items(), key=lambda kv: kv[1][0]):
        out[rule].append(max(0.0, end - start))
    return dict(out)


def rule_table(runs: dict[str, dict[str, list[float]]]) -> str:
    """A markdown table, one row a rule: jobs, total s and per-job s of each labelled run's rule times."""
    labels = list(runs)
    rules = sorted({r for t in runs.values() for r in t}, key=lambda r: -max(sum(t.get(r, [])) for t in runs.values()))
    head = "| rule | " + " | ".join(f"{lab} jobs | {lab} total s | {lab} per job s" for lab in labels) + " |"
    lines = [head, "|" + "---|" * (1 + 3 * len(labels))]
    for rule in rules:
        cells = []
        for lab in labels:
            times = runs[lab].get(rule, [])
            cells += [str(len(times)), f"{sum(times):.1f}", f"{sum(times) / len(times):.2f}" if times else ""]
        lines.append(f"| {rule} | " + " | ".join(cells) + " |")
    totals = []
    for lab in labels:
        times = [x for t in runs[lab].values() for x in t]
        totals += [str(len(times)), f"{sum(times):.1f}", ""]
    lines.append("| (all jobs) | " + " | ".join(totals) + " |")
    return "\n".join(lines)


def result_tables(results: Path) -> dict[str, bytes]:
    """Relative path -> bytes of every table of a results folder (logs and Snakemake's records left out)."""
    if not results.is_dir():
        return {}
    return {p.relative_to(results).as_posix(): p.read_bytes() for p in sorted(results.rglob("*"))
            if p.is_file() and (p.name.endswith(TABLE_SUFFIXES) or p.name in TABLE_NAMES)
            and "logs" not in p.relative_to(results).parts}


def compare_results(old: Path, new: Path) -> dict[str, list[str]]:
    """Tables of two results folders sorted into identical, differ, only_old, only_new."""
    a, b = result_tables(old), result_tables(new)
    both = sorted(set(a) & set(b))
    return {"identical": [p for p in both if a[p] == b[p]], "differ": [p for p in both if a[p] != b[p]],
            "only_old": sorted(set(a) - set(b)), "only_new": sorted(set(b) - set(a))}


def run_pipeline(tree: Path, work: Path, target: str, configfile: str, cores: str) -> dict:
    """Snakemake on `tree`'s Snakefile with `tree` on PYTHONPATH, into `work` (results in work/results)."""
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    config = Path(configfile) if Path(configfile).is_absolute() else tree / configfile
    cmd = [sys.executable, "-m", "snakemake", target, "-s", str(snakefile_of(tree)), "--directory", str(work),
           "--cores", cores, "--configfile", str(config), "--config", f"results_dir={work / 'results'}"]
    env = {**os.environ, "PYTHONPATH": str(tree), "MPLBACKEND": "Agg"}
    log, maxrss = work / "snakemake.log", work / "maxrss.kb"
    peak = 0.0
    t0 = time.perf_counter()
    with log.open("w") as fh:
        proc = subprocess.Popen([sys.executable, "-c", MAXRSS_WRAPPER, str(maxrss), *cmd], cwd=tree, env=env,
                                stdout=fh, stderr=subprocess.STDOUT)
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
    largest = int(maxrss.read_text()) / 1024.0 if maxrss.is_file() else float("nan")
    return {"tree": str(tree), "work": str(work), "rc": rc, "wall": wall, "peak_tree_mb": peak,
            "peak_process_mb": largest, "rules": rule_times(work), "log": str(log)}


def describe(label: str, run: dict) -> str:
    jobs = sum(len(t) for t in run["rules"].values())
    return (f"{label:4s} {run['wall']:8.1f} s wall  peak {run['peak_tree_mb']:6.0f} MB (process tree), "
            f"{run['peak_process_mb']:5.0f} MB (largest process)  {jobs} jobs  exit {run['rc']}  log {run['log']}")


def git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, check=True, capture_output=True, text=True).stdout.strip()


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", default="all",
                        help="Snakemake target rule (default: all, the whole study); each run has its own results folder")
    parser.add_argument("--configfile", default="config/config.yaml",
                        help="config file; a relative path is taken in each tree (default config/config.yaml)")
    parser.add_argument("--cores", default="2")
    parser.add_argument("--compare", metavar="REV", default=None, help="also run commit REV and compare")
    parser.add_argument("--repeat", type=int, default=1, metavar="N", help="rounds of old/new runs (default 1)")
    parser.add_argument("--no-warmup", dest="warmup", action="store_false",
                        help="do not warm each tree (numba cache) on config/small.yaml before timing")
    parser.add_argument("--keep", default=None, metavar="DIR", help="working directory to use and keep")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error(f"--repeat must be at least 1, got {args.repeat}")
    if args.repeat > 1 and args.compare is None:
        parser.error("--repeat needs --compare REV")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    base = Path(args.keep).resolve() if args.keep else Path(tempfile.mkdtemp(prefix="ergimit-bench-"))
    base.mkdir(parents=True, exist_ok=True)
    trees = {"new": ROOT}
    if args.compare:
        sha = git("rev-parse", "--verify", f"{args.compare}^{{commit}}")
        old = base / f"tree-{sha[:10]}"
        if not old.is_dir():
            git("worktree", "add", "--detach", str(old), sha)
        trees = {"old": old, "new": ROOT}
        print(f"old  {args.compare} = {sha[:10]} (worktree {old})")
    head = git("rev-parse", "--short=10", "HEAD")
    dirty = " + uncommitted changes" if git("status", "--porcelain", "--untracked-files=no") else ""
    print(f"new  HEAD = {head}{dirty} ({ROOT})")
    print(f"target {args.target}, config {args.configfile}, cores {args.cores}, repeat {args.repeat}")
    try:
        if args.warmup:
            for label, tree in trees.items():
                warm = run_pipeline(tree, base / f"warmup-{label}", args.target, "config/small.yaml", args.cores)
                print(f"warm-up {label} (config/small.yaml): {warm['wall']:.1f} s, exit {warm['rc']}")
        runs = collections.defaultdict(list)
        for i in range(args.repeat):
            order = list(trees) if i % 2 == 0 else list(reversed(trees))
            for label in order:
                run = run_pipeline(trees[label], base / f"{label}-{i}", args.target, args.configfile, args.cores)
                runs[label].append(run)
                print(describe(f"{label}", run), flush=True)
        last = {label: r[-1] for label, r in runs.items()}
        print("\nper rule (the last run of each; seconds are job wall times, jobs overlap on several cores):")
        print(rule_table({label: run["rules"] for label, run in last.items()}))
        if any(r["rc"] != 0 for rs in runs.values() for r in rs):
            print("\na run failed: see its log", file=sys.stderr)
            return 1
        if args.compare:
            med = {label: {k: statistics.median(r[k] for r in rs) for k in ("wall", "peak_tree_mb", "peak_process_mb")}
                   for label, rs in runs.items()}
            print(f"\nmedian of {args.repeat} round(s):")
            print(f"wall time    old {med['old']['wall']:.1f} s, new {med['new']['wall']:.1f} s: "
                  f"new is {med['old']['wall'] / med['new']['wall']:.2f}x as fast")
            for key, name in (("peak_tree_mb", "peak memory (process tree)"), ("peak_process_mb", "peak memory (largest process)")):
                print(f"{name:30s} old {med['old'][key]:.0f} MB, new {med['new'][key]:.0f} MB: "
                      f"new/old {med['new'][key] / med['old'][key]:.2f}")
            diff = compare_results(Path(last["old"]["work"]) / "results", Path(last["new"]["work"]) / "results")
            print(f"tables       {len(diff['identical'])} identical, {len(diff['differ'])} differ, "
                  f"{len(diff['only_old'])} only in old, {len(diff['only_new'])} only in new")
            for key in ("differ", "only_old", "only_new"):
                for rel in diff[key]:
                    print(f"  {key:8s} {rel}")
        return 0
    finally:
        if args.compare and not args.keep:   # the runs' folders stay (their logs are printed above)
            subprocess.run(["git", "worktree", "remove", "--force", str(trees["old"])], cwd=ROOT, capture_output=True)
        print(f"work folder {base}")


if __name__ == "__main__":
    sys.exit(main())
