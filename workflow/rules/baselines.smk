"""The field's standard learners beside the task definitions (ergimit/baselines/, docs/method.md "Baselines"):
one job a subject trains bc, bc-knn and bc-neg on the demonstrations of posonly / posneg (the expert: its
definition's) for every reconstruction seed and runs each policy closed loop as the reconstructions run;
then the paired tests of the definitions against them (stats/baselines.csv) and their figure."""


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
        table=report(f"{R}/stats/baselines.csv", caption="../report/baselines.rst", category="3. Baselines"),
        figure=report(f"{R}/figures/baselines.png", caption="../report/baselines.rst", category="3. Baselines"),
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
