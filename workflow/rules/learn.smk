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
        results=results_folder,
        demos=learn_arguments_from_results,
        weight=config["learning"]["negative_weight"],
        features=FEATURES,
        out=lambda wildcards, output: from_results(output[0]),
    log:
        f"{LOGS}/learn/{{subject}}_{{definition}}.log",
    conda:
        ENV
    shell:
        # from the results folder: the definition records its demos' paths relative to it
        "(cd {params.results:q} && python -m ergimit learn {params.demos} --negative-weight {params.weight}"
        " {params.features} --out {params.out}) > {log} 2>&1"
