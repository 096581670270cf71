"""Reports: the report folder (the index page and an HTML page a subject), and results/summary.md (our numbers beside
the paper's)."""


rule report_index:
    # the report folder: the index and every subject's page, so that its links resolve inside it (and inside
    # the zip of snakemake --report, which bundles the folder)
    input:
        values=f"{R}/stats/subjects.csv",
        stats=stats_tables,
        tables=[selection_table(s) for s in ALL_SUBJECTS],
        metrics=f"{R}/metrics.csv",
        subject_figures=[f"{R}/figures/subjects/{s}_{kind}.png" for s in ALL_SUBJECTS for kind in ("demos", "definitions")],
        figures=lambda wildcards: index_figures(("cartpole", "arm") if config["raw_dir"] is None else ("cartpole",)),
        example=f"{R}/figures/fig3.json",
        summary=f"{R}/summary.md",
        study=STUDY["study"],
        calibration=CALIBRATION,
    output:
        report(directory(f"{R}/report"), htmlindex="index.html", caption=caption("index"), category="1. Summary"),
    params:
        calibration=CALIBRATION_ARG,
        expert=EXPERT_KIND,
        gap=GAP,
    log:
        f"{LOGS}/report_index.log",
    conda:
        ENV
    shell:
        "python -m ergimit report-index --selection {input.tables} --values {input.values} --metrics {input.metrics}"
        " --subject-figures {input.subject_figures} --gap {params.gap}"
        " --stats {input.stats} --figures {input.figures} --example {input.example}"
        " --summary {input.summary} --study {input.study} {params.calibration} --expert {params.expert}"
        " --out {output}/index.html > {log} 2>&1"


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
        report(f"{R}/summary.md", caption=caption("summary"), category="1. Summary"),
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
