"""Reports: an HTML page a subject, the index page, and results/summary.md (our numbers beside the paper's)."""


rule report:
    input:
        table=f"{R}/selection/{{subject}}/selection.csv",
        metrics=f"{R}/metrics.csv",
        demos=f"{R}/figures/subjects/{{subject}}_demos.png",
        definitions=f"{R}/figures/subjects/{{subject}}_definitions.png",
    output:
        f"{R}/report/{{subject}}.html",
    log:
        f"{LOGS}/report/{{subject}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit report --selection {input.table} --metrics {input.metrics}"
        " --figures {input.demos} {input.definitions} --out {output} > {log} 2>&1"


rule report_index:
    input:
        pages=SUBJECT_PAGES,
        values=f"{R}/stats/subjects.csv",
        comparisons=f"{R}/stats/comparisons.csv",
        tables=[selection_table(s) for s in ALL_SUBJECTS],
        figures=multiext(f"{R}/figures/fig", "4.png", "2.png", "3.png"),
        summary=f"{R}/summary.md",
    output:
        f"{R}/report/index.html",
    log:
        f"{LOGS}/report_index.log",
    conda:
        ENV
    shell:
        "python -m ergimit report-index --pages {input.pages} --selection {input.tables} --values {input.values}"
        " --comparisons {input.comparisons} --figures {input.figures} --summary {input.summary}"
        " --out {output} > {log} 2>&1"


rule summarize:
    input:
        comparisons=f"{R}/stats/comparisons.csv",
        values=f"{R}/stats/subjects.csv",
        expert_reconstructions=f"{R}/reconstructions/{EXPERT}",
        validated=f"{R}/validated/study.json",
        study=STUDY["study"],
        arm=[f"{R}/arm/summary.md"] if config["raw_dir"] is None else [],   # a user's study has no arm part
    output:
        f"{R}/summary.md",
    params:
        duration=config["reconstruction"]["duration"],
    log:
        f"{LOGS}/summarize.log",
    conda:
        ENV
    shell:
        "python -m ergimit summarize --comparisons {input.comparisons} --values {input.values}"
        " --expert-reconstructions {input.expert_reconstructions}"
        " --validated {input.validated} --study {input.study} --duration {params.duration}"
        " --append {input.arm} --out {output} > {log} 2>&1"
