"""Reconstructions: ergodic SAC from the hanging start, one job a subject (all its definitions x seeds); the
replicate (config reconstruction.replicate_seeds) reconstructs the same definitions from other perturbed starts,
and its metrics are evaluated like the study's."""


rule reconstruct_subject:
    input:
        definitions=lambda wildcards: definitions_dirs(wildcards.subject),
        table=f"{R}/selection/{{subject}}/selection.csv",
        study=study_dir,
    output:
        directory(f"{R}/reconstructions/{{subject}}"),
    params:
        definitions=lambda wildcards: definition_files(wildcards.subject),
        seeds=" ".join(str(s) for s in SEEDS),
        duration=config["reconstruction"]["duration"],
        sac=sac_arguments(),
    log:
        f"{LOGS}/reconstruct_subject/{{subject}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit reconstruct-subject {params.definitions} --plant {input.study} --seeds {params.seeds}"
        " --duration {params.duration} {params.sac} --out {output} > {log} 2>&1"


use rule reconstruct_subject as reconstruct_subject_replicate with:
    output:
        directory(f"{R}/replicate/reconstructions/{{subject}}"),
    params:
        definitions=lambda wildcards: definition_files(wildcards.subject),
        seeds=" ".join(str(s) for s in REPLICATE_SEEDS),
        duration=config["reconstruction"]["duration"],
        sac=sac_arguments(),
    log:
        f"{LOGS}/reconstruct_subject_replicate/{{subject}}.log",
