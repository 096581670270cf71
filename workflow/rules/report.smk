"""Reports: an HTML page a subject, the index page, and results/summary.md (our numbers beside the paper's)."""


rule report:
    input:
        table=f"{R}/selection/{{subject}}/selection.csv",
        metrics=f"{R}/metrics.csv",
        demos=f"{R}/figures/subjects/{{subject}}_demos.png",
        definitions=f"{R}/figures/subjects/{{subject}}_definitions.png",
        reconstructions=lambda wildcards: reconstruction_dirs(wildcards.subject),
        study=study_dir,
        main_study=STUDY["study"],
        calibration=CALIBRATION,
    output:
        f"{R}/report/{{subject}}.html",
    params:
        subjects=" ".join(ALL_SUBJECTS),
        gap=GAP,
        calibration=CALIBRATION_ARG,
    log:
        f"{LOGS}/report/{{subject}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit report --selection {input.table} --metrics {input.metrics}"
        " --figures {input.demos} {input.definitions} --reconstructions {input.reconstructions}"
        " --study {input.study} --main-study {input.main_study} --subjects {params.subjects} --gap {params.gap}"
        " {params.calibration} --out {output} > {log} 2>&1"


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
    log:
        f"{LOGS}/report_index.log",
    conda:
        ENV
    shell:
        "python -m ergimit report-index --pages {input.pages} --selection {input.tables} --values {input.values}"
        " --stats {input.stats} --figures {input.figures} {input.arm_figures} --example {input.example}"
        " --summary {input.summary} --study {input.study} {params.calibration} --out {output} > {log} 2>&1"


rule summarize:
    input:
        comparisons=f"{R}/stats/comparisons.csv",
        values=f"{R}/stats/subjects.csv",
        expert_reconstructions=f"{R}/reconstructions/{EXPERT}",
        reconstructions=lambda wildcards: [d for s in SUBJECTS for d in reconstruction_dirs(s)],
        validated=f"{R}/validated/study.json",
        study=STUDY["study"],
        baselines=f"{R}/stats/baselines.md",
        arm=[f"{R}/arm/summary.md", f"{R}/arm/baselines.md"] if config["raw_dir"] is None else [],   # a user's study has no arm part
    output:
        report(f"{R}/summary.md", caption="../report/summary.rst", category="1. Summary"),
    params:
        duration=config["reconstruction"]["duration"],
        gap=GAP,
    log:
        f"{LOGS}/summarize.log",
    conda:
        ENV
    shell:
        "python -m ergimit summarize --comparisons {input.comparisons} --values {input.values}"
        " --expert-reconstructions {input.expert_reconstructions} --reconstructions {input.reconstructions}"
        " --validated {input.validated} --study {input.study} --duration {params.duration} --gap {params.gap}"
        " --append {input.baselines} {input.arm} --out {output} > {log} 2>&1"
