"""The ergimit study pipeline: raw cart-pole logs -> validated study -> demonstrations per subject ->
task definitions (posonly, negonly, posneg; the expert's) -> ergodic SAC reconstructions -> metrics ->
statistics -> figures -> per-subject reports and results/summary.md (Kalinowska et al., ICRA 2021).

    snakemake --cores all                                      # the embedded simulated study
    snakemake --cores 2 --configfile config/small.yaml         # 3 subjects, a short horizon
    snakemake --cores all --config raw_dir=PATH [results_dir=OUT]   # another study folder (no arm tasks)
    snakemake --report report.zip                              # Snakemake's report of every figure
    snakemake sweep --cores all --configfile config/sweep.yaml # a parameter sweep (none by default)

Rules are thin `python -m ergimit ...` calls; the logic lives in the ergimit package.
"""


configfile: f"{workflow.basedir}/config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/study.smk"
include: "workflow/rules/select.smk"
include: "workflow/rules/learn.smk"
include: "workflow/rules/reconstruct.smk"
include: "workflow/rules/baselines.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/arm.smk"
include: "workflow/rules/sweep.smk"


localrules:
    all,
    cartpole_all,


rule cartpole_all:
    input:
        f"{R}/metrics.csv",
        f"{R}/stats/comparisons.csv",
        multiext(f"{R}/stats/", "noninferiority.csv", "bootstrap.csv", "mixed_model.csv", "power.csv", "learning.csv",
                 "runs.csv", "densities.csv"),
        list(REPLICATE_TABLES.values()),
        multiext(f"{R}/figures/fig", "2.png", "3.png", "4.png"),
        f"{R}/stats/baselines.csv",
        f"{R}/figures/baselines.png",
        f"{R}/summary.md",
        f"{R}/report",
        [f"{R}/calibration"] if config["raw_dir"] is None else [],   # the simulated participants' calibration


rule all:
    input:
        rules.cartpole_all.input,
        ARM_OUTPUTS + ARM_BASELINE_OUTPUTS if config["raw_dir"] is None else [],   # a user's study: its own analysis only
    default_target: True
