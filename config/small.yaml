# A small study for CI and a first look (3 subjects, the full 3 x 30 attempts, 15 s attempts and
# reconstructions, 2 seeds and a replicate of 2 other seeds):
#   snakemake --cores 2 --configfile config/small.yaml
# Keys not given here come from config/config.yaml. The small study is too small to test the paper's
# claims; it exercises every rule and regenerates every figure in a minute or two.
results_dir: results/small
simulation:
  seed: 2021
  subjects: 3
  sets: 3
  attempts: 30
  duration: 15.0
reconstruction:
  duration: 15.0
  seeds: [0, 1]
  replicate_seeds: [2, 3]
figures:
  example_subject: S02
arm:
  runs: 2
  duration: {reaching: 15.0, cleaning: 30.0}
