# Snakemake workflow catalog (https://snakemake.github.io/snakemake-workflow-catalog): how to deploy and
# configure this workflow. The Snakefile stays at the top level of the repository.
usage:
  mandatory-flags:
    desc: >
      Run from the repository root with the software installed (pip install -r environment.txt and
      pip install -e .), or let Snakemake build the rules' conda environment (workflow/envs/ergimit.yaml,
      which installs ergimit from the checkout).
    flags: --cores all
  software-stack-deployment:
    conda: true
    apptainer: false
    apptainer+conda: false
  report: true
