"""Task definitions: one job a subject (`ergimit learn-subject`: one interpreter start, not one a definition)
learns every definition its selection allows (posonly, negonly, posneg; the expert's: expert) into
definitions/<subject>/<definition>.json. The select_demos checkpoint decides which: a subject short of demos
gets fewer definitions, and the rules that read them list the files its selection.csv allows."""


rule learn_subject:
    input:
        table=f"{R}/selection/{{subject}}/selection.csv",
        demos=f"{R}/selection/{{subject}}/demos",
        study=study_dir,
    output:
        directory(f"{R}/definitions/{{subject}}"),
    params:
        weight=config["learning"]["negative_weight"],
        features=FEATURES,
        relative=RELATIVE_TO_RESULTS,
    log:
        f"{LOGS}/learn_subject/{{subject}}.log",
    conda:
        ENV
    shell:
        # the definitions record their demos' paths relative to the results folder
        "python -m ergimit learn-subject {input.table} --negative-weight {params.weight} {params.features}"
        " --plant {input.study:q} {params.relative} --out-dir {output} > {log} 2>&1"
