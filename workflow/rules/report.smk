"""Reports: an HTML page a subject, the index page, and results/summary.md (our numbers beside the paper's)."""


rule report:
    input:
        table=f"{R}/selection/{{subject}}/selection.csv",
        metrics=f"{R}/metrics.csv",
        demos=f"{R}/figures/subjects/{{subject}}_demos.png",
        definitions=f"{R}/figures/subjects/{{subject}}_definitions.png",
        study=study_dir,
        main_study=STUDY["study"],
        calibration=CALIBRATION,
    output:
        f"{R}/report/{{subject}}.html",
    params:
        subjects=" ".join(ALL_SUBJECTS),
        gap=GAP,
        calibration=CALIBRATION_ARG,
        expert=EXPERT_KIND,
    log:
        f"{LOGS}/report/{{subject}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit report --selection {input.table} --metrics {input.metrics}"
        " --figures {input.demos} {input.definitions}"
        " --study {input.study} --main-study {input.main_study} --subjects {params.subjects} --gap {params.gap}"
        " {params.calibration} --expert {params.expert} --out {output} > {log} 2>&1"


rule report_index:
    input:
        pages=SUBJECT_PAGES,
        values=f"{R}/stats/subjects.csv",
        stats=stats_tables,
        tables=[selection_table(s) for s in ALL_SUBJECTS],
        figures=multiext(f"{R}/figures/fig", "4.png", "2.png", "3.png") + [f"{R}/figures/baselines.png"],
        arm_figures=multiext(f"{R}/arm/figures/fig", "5.png", "6.png") if config["raw_dir"] is None else [],
        example=f"{R}/figures/fig3.json",
        summary=f"{R}/summary.md",
        study=STUDY["study"],
        calibration=CALIBRATION,
    output:
        report(f"{R}/report/index.html", caption="../report/index.rst", category="1. Summary"),
    params:
        calibration=CALIBRATION_ARG,
        expert=EXPERT_KIND,
    log:
        f"{LOGS}/report_index.log",
    conda:
        ENV
    shell:
        "python -m ergimit report-index --pages {input.pages} --selection {input.tables} --values {input.values}"
        " --stats {input.stats} --figures {input.figures} {input.arm_figures} --example {input.example}"
        " --summary {input.summary} --study {input.study} {params.calibration} --expert {params.expert}"
        " --out {output} > {log} 2>&1"


rule summarize:
    input:
        unpack(lambda wildcards: REPLICATE_TABLES),
        comparisons=f"{R}/stats/comparisons.csv",
        noninferiority=f"{R}/stats/noninferiority.csv",
        values=f"{R}/stats/subjects.csv",
        runs=f"{R}/stats/runs.csv",
        densities=f"{R}/stats/densities.csv",
        validated=f"{R}/validated/study.json",
        baselines=f"{R}/stats/baselines.md",
        arm=[f"{R}/arm/summary.md", f"{R}/arm/baselines.md"] if config["raw_dir"] is None else [],   # a user's study has no arm part
    output:
        report(f"{R}/summary.md", caption="../report/summary.rst", category="1. Summary"),
    params:
        duration=config["reconstruction"]["duration"],
        gap=GAP,
        weight=config["learning"]["negative_weight"],
        replicate=lambda wildcards, input: " ".join(
            [f"--replicate-{k.removeprefix('replicate_')} {input[k]}" for k in REPLICATE_TABLES]
            + ([f"--replicate-seeds {' '.join(map(str, REPLICATE_SEEDS))}"] if REPLICATE_SEEDS else [])),
        about=STUDY_ABOUT,
    log:
        f"{LOGS}/summarize.log",
    conda:
        ENV
    shell:
        "python -m ergimit summarize --comparisons {input.comparisons} --noninferiority {input.noninferiority}"
        " --values {input.values} --runs {input.runs} --densities {input.densities} {params.replicate}"
        " --validated {input.validated} --duration {params.duration} --gap {params.gap}"
        " --negative-weight {params.weight} --append {input.baselines} {input.arm} --about {params.about:q} --out {output} > {log} 2>&1"
