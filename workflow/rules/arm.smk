"""The robot-arm branch (paper §IV, Figs. 5-6): scripted keyboard demonstrations -> posonly, negonly and
posneg definitions over (x, y) -> ergodic SAC plans on the double integrator, executed on the simulated
Franka Panda -> scores from the measured end effector -> results/arm/ tables, figures and summary.md.
Uses R, LOGS and ENV from common.smk; the settings are config `arm:` (workflow/schemas/config.schema.yaml)."""

import json
import os
import shlex

ARM = config["arm"]
ARM_TASKS = ("reaching", "cleaning")
ARM_OUTPUTS = [
    f"{R}/arm/metrics.csv",
    f"{R}/arm/tracking.csv",
    f"{R}/arm/summary.md",
    f"{R}/stats/arm_tests.csv",
    *multiext(f"{R}/arm/figures/fig", "5.png", "6.png", "5.pdf", "6.pdf"),
]
ARM_SAC = f"--sac {shlex.quote(json.dumps(ARM['sac'], sort_keys=True))}" if ARM["sac"] else ""
ARM_PLANNER = " ".join([f"--K {ARM['K']} --negative-weight {ARM['negative_weight']}",
                        f"--speed-limit {ARM['speed_limit']} --accel-limit {ARM['accel_limit']}",
                        f"--safety {ARM['safety']} --safety-threshold {ARM['safety_threshold']}", ARM_SAC]).strip()


rule arm_all:
    input:
        ARM_OUTPUTS,


rule arm_demos:
    output:
        directory(f"{R}/arm/demos/{{arm_task}}"),
    wildcard_constraints:
        arm_task="reaching|cleaning",
    params:
        seed=ARM["demo_seed"],
    log:
        f"{LOGS}/arm/demos_{{arm_task}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit arm-demos --task {wildcards.arm_task} --seed {params.seed} --out {output} > {log} 2>&1"


rule arm_run:
    input:
        f"{R}/arm/demos/{{arm_task}}",
    output:
        directory(f"{R}/arm/{{arm_task}}"),
    wildcard_constraints:
        arm_task="reaching|cleaning",
    threads: 2
    params:
        runs=ARM["runs"],
        seed=ARM["seed"],
        duration=lambda wildcards: ARM["duration"][wildcards.arm_task],
        planner=ARM_PLANNER,
    log:
        f"{LOGS}/arm/run_{{arm_task}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit arm-run --task {wildcards.arm_task} --demos {input} --runs {params.runs}"
        " --seed {params.seed} --duration {params.duration} {params.planner} --jobs {threads}"
        " --out {output} > {log} 2>&1"


rule arm_summary:
    input:
        [f"{R}/arm/{task}" for task in ARM_TASKS],
    output:
        metrics=f"{R}/arm/metrics.csv",
        tracking=f"{R}/arm/tracking.csv",
        summary=f"{R}/arm/summary.md",
        tests=report(f"{R}/stats/arm_tests.csv", caption=caption("table_arm_tests"), category="2. Statistics"),
    params:
        out=lambda wildcards, output: os.path.dirname(output.metrics),
    log:
        f"{LOGS}/arm/summary.log",
    conda:
        ENV
    shell:
        "python -m ergimit arm-summary {input} --out-dir {params.out} --out-tests {output.tests} > {log} 2>&1"


rule arm_figures:
    input:
        reaching=f"{R}/arm/reaching",
        cleaning=f"{R}/arm/cleaning",
        demos=f"{R}/arm/demos/cleaning",
    output:
        fig5=report(f"{R}/arm/figures/fig5.png", caption=caption("fig5"), category="Arm tasks"),
        fig6=report(f"{R}/arm/figures/fig6.png", caption=caption("fig6"), category="Arm tasks"),
        pdfs=multiext(f"{R}/arm/figures/fig", "5.pdf", "6.pdf"),
    params:
        run=ARM["figure_run"],
        out=lambda wildcards, output: os.path.dirname(output.fig5),
    log:
        f"{LOGS}/arm/figures.log",
    conda:
        ENV
    shell:
        "python -m ergimit arm-figures --reaching {input.reaching} --cleaning {input.cleaning}"
        " --cleaning-demos {input.demos} --run {params.run} --out-dir {params.out} > {log} 2>&1"
