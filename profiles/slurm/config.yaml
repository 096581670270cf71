# Run the DAG through SLURM: `snakemake --profile profiles/slurm` (Snakemake 9 with
# snakemake-executor-plugin-slurm 2.x). Proven in CI on a single-node cluster (.ci/slurm/up.sh).
# On a real cluster, override on the command line or in a copy of this file:
#   partition        none by default: jobs go to the cluster's default partition (the one `sinfo`
#                    marks with *); name one with --default-resources slurm_partition=<name>
#   account          --default-resources slurm_account=<name>     (else the plugin guesses it via sacct)
#   status polling   --slurm-status-command sacct   where accounting (slurmdbd) exists; squeue only
#                    sees jobs that slurmctld still remembers (MinJobAge, 300 s on the CI cluster).
#   first check      --slurm-init-seconds-before-status-checks 40 (the plugin's default) spares
#                    a busy slurmctld; 2 s suits short CI jobs.
#   jobs             how many jobs may sit in the queue at once.
# Run from the repository root, Snakemake loads profiles/default/ as well (the workflow profile) and
# its keys win over the same keys here, so keys set in both must agree (tests/test_slurm_profile.py);
# the command line wins over both, e.g. --latency-wait 120 for a slow shared filesystem.
executor: slurm
jobs: 8
latency-wait: 30     # seconds for outputs to appear on a shared filesystem
# sacct polling never finishes without accounting storage ("Slurm accounting storage is disabled").
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 2
default-resources:
  runtime: 30          # minutes
  mem_mb: 1000
  cpus_per_task: 1
# Per-rule resources, keyed by rule name (tests/test_slurm_profile.py checks the names against the
# Snakefile). Sized from runs on a 2-core x86_64 machine (2026-12-14; /usr/bin/time and
# benchmarks/bench_pipeline.py, 24 subjects): peak memory 230-300 MB a process (numba + pandas),
# simulate_study 29-70 s with 2 workers (+180 MB each), a subject's reconstructions (3 definitions x 3
# seeds x 30 s) 5 s, an arm batch of 10 runs x 60 s about 50 s; every other job a few seconds.
# Limits are a few times the measurements, so that slower nodes and larger studies still fit.
set-resources:
  simulate_study:  {runtime: 15, mem_mb: 2000, cpus_per_task: 2}
  simulate_expert: {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  validate_study:  {runtime: 5,  mem_mb: 2000, cpus_per_task: 1}
  calibrate:       {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  select_demos:    {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  learn_subject:   {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  learn:           {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  reconstruct:     {runtime: 15, mem_mb: 1000, cpus_per_task: 1}
  reconstruct_replicate: {runtime: 15, mem_mb: 1000, cpus_per_task: 1}   # as reconstruct, other seeds
  evaluate:        {runtime: 10, mem_mb: 2000, cpus_per_task: 1}
  evaluate_replicate: {runtime: 10, mem_mb: 2000, cpus_per_task: 1}
  baselines:       {runtime: 15, mem_mb: 1000, cpus_per_task: 1}   # 14 s CPU, 175 MB (small: 3 baselines x 2 seeds x 15 s)
  stats_baselines: {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  stats:           {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  stats_replicate: {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  run_stats:       {runtime: 10, mem_mb: 1000, cpus_per_task: 1}   # reads every reconstruction
  run_stats_replicate: {runtime: 10, mem_mb: 1000, cpus_per_task: 1}
  stats_review:    {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}   # 6-11 s, 260 MB (24 subjects)
  stats_learning:  {runtime: 10, mem_mb: 1000, cpus_per_task: 1}   # 18-37 s, 290 MB (reads every attempt)
  figures:         {runtime: 10, mem_mb: 2000, cpus_per_task: 1}
  subject_figures: {runtime: 10, mem_mb: 2000, cpus_per_task: 1}
  report_index:    {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  summarize:       {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  arm_demos:       {runtime: 10, mem_mb: 2000, cpus_per_task: 1}
  arm_run:         {runtime: 20, mem_mb: 2000, cpus_per_task: 2}   # threads: 2 (--jobs), one run per worker
  arm_summary:     {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  arm_baselines:   {runtime: 30, mem_mb: 2000, cpus_per_task: 1}   # one process: 3 baselines x runs, each executed on the arm
  arm_baselines_table: {runtime: 5, mem_mb: 1000, cpus_per_task: 1}
  arm_figures:     {runtime: 10, mem_mb: 2000, cpus_per_task: 1}
  sweep_learn:       {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
  sweep_reconstruct: {runtime: 15, mem_mb: 1000, cpus_per_task: 1}
  sweep_evaluate:    {runtime: 10, mem_mb: 2000, cpus_per_task: 1}
  sweep_summary:     {runtime: 5,  mem_mb: 1000, cpus_per_task: 1}
