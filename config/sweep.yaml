# A parameter sweep over the study's subjects: one row of config/sweep.tsv per setting, the first row
# the baseline (the defaults). Run it with
#   snakemake sweep --cores all --configfile config/sweep.yaml
# Results: results/sweep/summary.csv and results/sweep/sweep.png (how the outcomes move with each
# parameter, the others held at the baseline). Keys not given here come from config/config.yaml.
sweep:
  table: config/sweep.tsv
  subjects: 24
  seeds: [0]
