"""Demonstrations per subject (ergimit/study/select.py): selection.csv and the demos' trajectories.
A checkpoint: which task definitions a subject gets depends on what it selected. A subject short of demos
is said on the console (its notes), not only in the log."""


checkpoint select_demos:
    input:
        validated=lambda wildcards: f"{R}/validated/{study_of(wildcards.subject)}.json",
        study=study_dir,
    output:
        table=f"{R}/selection/{{subject}}/selection.csv",
        demos=directory(f"{R}/selection/{{subject}}/demos"),
    params:
        rule=selection_arguments,
    log:
        f"{LOGS}/select_demos/{{subject}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit select {input.study} --subject {wildcards.subject} {params.rule}"
        " --out-table {output.table} --out-demos {output.demos} > {log} 2>&1;"
        " grep 'ergimit select: note:' {log} >&2 || true"
