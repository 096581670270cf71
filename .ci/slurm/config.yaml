# The SLURM step's study (.ci/slurm/run_ci_step.sh): every rule of the default target at a small size.
# With 10 attempts a set, S01 and S02 have no successful set-3 attempt: they get negonly alone (a subject
# short of demos, one definition a job), S03 all three (one learn_subject job); both paths run on SLURM.
# It proves that SLURM writes the local run's tables, not the science (config/small.yaml is for that).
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
