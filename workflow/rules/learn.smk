"""Task definitions per subject (posonly, negonly, posneg) and the expert's.

A subject whose selection allows all three definitions learns them in one job (`ergimit learn-subject`:
one interpreter start instead of three). Snakemake tries rule learn_subject first (ruleorder); for a
subject short of demos (and the expert) its input names a file no rule makes, so Snakemake falls back to
rule learn, one definition a job. Both write the same bytes for the same demos."""

import os


ruleorder: learn_subject > learn


rule learn_subject:
    input:
        # selection.csv if it allows every subject definition, else a file no rule makes (falls back to learn)
        table=lambda wildcards: selection_table(wildcards.subject) + (
            "" if definitions(wildcards.subject) == SUBJECT_DEFINITION_NAMES else ".short-of-demos"),
        demos=f"{R}/selection/{{subject}}/demos",
    output:
        [f"{R}/definitions/{{subject}}/{d}.json" for d in SUBJECT_DEFINITION_NAMES],
    params:
        results=results_folder,
        table=lambda wildcards, input: from_results(input.table),
        definitions=" ".join(SUBJECT_DEFINITION_NAMES),
        out=lambda wildcards, output: from_results(os.path.dirname(output[0])),
        weight=config["learning"]["negative_weight"],
        features=FEATURES,
        plant=lambda wildcards: os.path.abspath(study_dir(wildcards)),
    log:
        f"{LOGS}/learn/{{subject}}.log",
    conda:
        ENV
    shell:
        # from the results folder, as rule learn: the definitions record their demos' paths relative to it
        "(cd {params.results:q} && python -m ergimit learn-subject {params.table} --definitions {params.definitions}"
        " --negative-weight {params.weight} {params.features} --plant {params.plant:q} --out-dir {params.out})"
        " > {log} 2>&1"


rule learn:
    input:
        table=f"{R}/selection/{{subject}}/selection.csv",
        demos=f"{R}/selection/{{subject}}/demos",
    output:
        f"{R}/definitions/{{subject}}/{{definition}}.json",
    wildcard_constraints:
        definition=DEFINITION_PATTERN,
    params:
        results=results_folder,
        demos=learn_arguments_from_results,
        weight=config["learning"]["negative_weight"],
        features=FEATURES,
        out=lambda wildcards, output: from_results(output[0]),
        plant=lambda wildcards: os.path.abspath(study_dir(wildcards)),
    log:
        f"{LOGS}/learn/{{subject}}_{{definition}}.log",
    conda:
        ENV
    shell:
        # from the results folder: the definition records its demos' paths relative to it
        "(cd {params.results:q} && python -m ergimit learn {params.demos} --negative-weight {params.weight}"
        " {params.features} --plant {params.plant:q} --out {params.out}) > {log} 2>&1"
