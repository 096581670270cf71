# The SLURM step's study (.ci/slurm/run_ci_step.sh): every rule of the default target, at the smallest
# size that still gives each subject its three definitions and the statistics their pairs. It proves that
# SLURM writes the local run's tables, not the science (config/small.yaml is the small study for that).
# Keys not given here come from config/config.yaml.
results_dir: results/ci-slurm
simulation:
  seed: 2021
  subjects: 3
  sets: 3
  attempts: 10
  duration: 10.0
reconstruction:
  duration: 8.0
  seeds: [0]
figures:
  example_subject: S02
arm:
  runs: 1
  duration: {reaching: 8.0, cleaning: 10.0}
