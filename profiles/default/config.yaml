# Local runs: `snakemake` from the repository root picks this profile up by itself (as the workflow
# profile). Its keys also override the same keys of any --profile (e.g. profiles/slurm): only keys
# that suit every executor belong here, with the values the cluster profile gives them too.
# Override on the command line, e.g. `--cores 2`.
cores: all
printshellcmds: true
keep-going: false
rerun-incomplete: true
latency-wait: 30
