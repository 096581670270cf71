# Toy configuration for .ci/slurm/toy/Snakefile (stands in for config/small.yaml).
parts: 4
