"""Task definitions per subject (posonly, negonly, posneg) and the expert's, by `ergimit learn`."""


rule learn:
    input:
        table=f"{R}/selection/{{subject}}/selection.csv",
        demos=f"{R}/selection/{{subject}}/demos",
    output:
        f"{R}/definitions/{{subject}}/{{definition}}.json",
    wildcard_constraints:
        definition="posonly|negonly|posneg|expert",
    params:
        demos=learn_arguments,
        weight=config["learning"]["negative_weight"],
        features=FEATURES,
    log:
        f"{LOGS}/learn/{{subject}}_{{definition}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit learn {params.demos} --negative-weight {params.weight} {params.features}"
        " --out {output} > {log} 2>&1"
