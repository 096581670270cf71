"""The field's standard learners beside the task definitions (ergimit/baselines/, docs/method.md "Baselines"):
one job a subject trains bc, bc-knn and bc-neg on the demonstrations of posonly / posneg (the expert: its
definition's) for every reconstruction seed and runs each policy closed loop as the reconstructions run;
then the paired tests of the definitions against them (stats/baselines.csv) and their figure; on the arm
tasks the same learners as position-to-velocity policies, scored beside posneg (arm/baselines.csv)."""

import json
import shlex


rule baselines:
    input:
        table=f"{R}/selection/{{subject}}/selection.csv",
        demos=f"{R}/selection/{{subject}}/demos",
        study=study_dir,
    output:
        directory(f"{R}/baselines/{{subject}}"),
    params:
        seeds=" ".join(str(s) for s in SEEDS),
        duration=config["reconstruction"]["duration"],
        sac=sac_arguments(),
    log:
        f"{LOGS}/baselines/{{subject}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit baselines-subject {input.table} --study {input.study} --seeds {params.seeds}"
        " --duration {params.duration} {params.sac} --out {output} > {log} 2>&1"


rule stats_baselines:
    input:
        metrics=f"{R}/metrics.csv",
        validated=f"{R}/validated/study.json",
    output:
        table=report(f"{R}/stats/baselines.csv", caption=caption("table_baselines"), category="3. Baselines"),
        figure=report(f"{R}/figures/baselines.png", caption=caption("baselines"), category="3. Baselines"),
        pdf=f"{R}/figures/baselines.pdf",
        summary=f"{R}/stats/baselines.md",
    params:
        duration=config["reconstruction"]["duration"],
        alpha=config["stats"]["alpha"],
        stem=lambda wildcards, output: output.figure[: -len(".png")],
    log:
        f"{LOGS}/stats_baselines.log",
    conda:
        ENV
    shell:
        "python -m ergimit stats-baselines {input.metrics} --validated {input.validated} --alpha {params.alpha}"
        " --duration {params.duration} --out {output.table} --figure {params.stem} --summary {output.summary}"
        " > {log} 2>&1"


# --- the robot arm (the embedded study only): the same baselines on reaching and cleaning, beside posneg
ARM_BASELINE_OUTPUTS = [f"{R}/arm/baselines.csv", f"{R}/arm/baselines.md"]


rule arm_baselines:
    input:
        f"{R}/arm/demos/{{arm_task}}",
    output:
        directory(f"{R}/arm/baselines/{{arm_task}}"),
    wildcard_constraints:
        arm_task="reaching|cleaning",
    params:
        runs=config["arm"]["runs"],
        seed=config["arm"]["seed"],
        duration=lambda wildcards: config["arm"]["duration"][wildcards.arm_task],
        limits="--K {K} --speed-limit {speed_limit} --accel-limit {accel_limit}".format(**config["arm"]),
        sac=f"--sac {shlex.quote(json.dumps(config['arm']['sac'], sort_keys=True))}" if config["arm"]["sac"] else "",
    log:
        f"{LOGS}/arm/baselines_{{arm_task}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit arm-baselines --task {wildcards.arm_task} --demos {input} --runs {params.runs}"
        " --seed {params.seed} --duration {params.duration} {params.limits} {params.sac} --out {output} > {log} 2>&1"


rule arm_baselines_table:
    input:
        baselines=[f"{R}/arm/baselines/{task}" for task in ("reaching", "cleaning")],
        metrics=f"{R}/arm/metrics.csv",
    output:
        table=f"{R}/arm/baselines.csv",
        summary=f"{R}/arm/baselines.md",
    log:
        f"{LOGS}/arm/baselines_table.log",
    conda:
        ENV
    shell:
        "python -m ergimit arm-baselines --summarize {input.baselines} --arm-metrics {input.metrics}"
        " --out-table {output.table} --out-summary {output.summary} > {log} 2>&1"
