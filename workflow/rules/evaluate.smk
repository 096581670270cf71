"""Both outcomes of every demonstration, reconstruction and baseline run: results/metrics.csv (the results contract)."""


rule evaluate:
    input:
        tables=[selection_table(s) for s in ALL_SUBJECTS],
        demos=[f"{R}/selection/{s}/demos" for s in ALL_SUBJECTS],
        reconstructions=lambda wildcards: [d for s in ALL_SUBJECTS for d in reconstruction_dirs(s)],
        baselines=lambda wildcards: [d for s in ALL_SUBJECTS for d in baseline_dirs(s)],
        study=STUDY["study"],
    output:
        f"{R}/metrics.csv",
    params:
        features=FEATURES,
        gap=GAP,
    log:
        f"{LOGS}/evaluate.log",
    conda:
        ENV
    shell:
        "python -m ergimit metrics --selection {input.tables} --reconstructions {input.reconstructions}"
        " --baselines {input.baselines} --study {input.study} {params.features} --gap {params.gap} --out {output} > {log} 2>&1"


use rule evaluate as evaluate_replicate with:
    input:
        tables=[selection_table(s) for s in ALL_SUBJECTS],
        demos=[f"{R}/selection/{s}/demos" for s in ALL_SUBJECTS],
        reconstructions=lambda wildcards: [d for s in ALL_SUBJECTS for d in replicate_dirs(s)],
        baselines=[],   # the replicate re-runs the task definitions only
        study=STUDY["study"],
    output:
        f"{R}/replicate/metrics.csv",
    log:
        f"{LOGS}/evaluate_replicate.log",
