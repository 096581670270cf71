"""Parameter sweep (off by default): the study's definitions and reconstructions once per row of a table
of settings (Snakemake Paramspace over K, horizon, q, negative_weight), then a summary table and figure.

    snakemake --cores all --configfile config/sweep.yaml sweep
"""

if SWEEP is not None:

    rule sweep_learn:
        input:
            table=f"{R}/selection/{{subject}}/selection.csv",
            demos=f"{R}/selection/{{subject}}/demos",
        output:
            f"{R}/sweep/{SWEEP.wildcard_pattern}/definitions/{{subject}}/{{definition}}.json",
        wildcard_constraints:
            definition="posonly|negonly|posneg",
        params:
            demos=learn_arguments,
            theta_dot_max=config["features"]["theta_dot_max"],
        log:
            f"{LOGS}/sweep/{SWEEP.wildcard_pattern}/learn_{{subject}}_{{definition}}.log",
        conda:
            ENV
        shell:
            "python -m ergimit learn {params.demos} --negative-weight {wildcards.negative_weight}"
            " --K {wildcards.K} --theta-dot-max {params.theta_dot_max} --out {output} > {log} 2>&1"

    rule sweep_reconstruct:
        input:
            definitions=lambda wildcards: sweep_definition_files(wildcards),
            table=f"{R}/selection/{{subject}}/selection.csv",
            study=STUDY["study"],
        output:
            directory(f"{R}/sweep/{SWEEP.wildcard_pattern}/reconstructions/{{subject}}"),
        params:
            seeds=" ".join(str(s) for s in config["sweep"]["seeds"]),
            duration=config["reconstruction"]["duration"],
            sac=sweep_sac_arguments,
        log:
            f"{LOGS}/sweep/{SWEEP.wildcard_pattern}/reconstruct_{{subject}}.log",
        conda:
            ENV
        shell:
            "python -m ergimit reconstruct-subject {input.definitions} --plant {input.study} --seeds {params.seeds}"
            " --duration {params.duration} {params.sac} --out {output} > {log} 2>&1"

    rule sweep_evaluate:
        input:
            tables=[selection_table(s) for s in SWEEP_SUBJECTS],
            reconstructions=lambda wildcards: sweep_reconstruction_dirs(wildcards),
            study=STUDY["study"],
        output:
            f"{R}/sweep/{SWEEP.wildcard_pattern}/metrics.csv",
        params:
            features=FEATURES,
        log:
            f"{LOGS}/sweep/{SWEEP.wildcard_pattern}/evaluate.log",
        conda:
            ENV
        shell:
            "python -m ergimit metrics --selection {input.tables} --reconstructions {input.reconstructions}"
            " --study {input.study} {params.features} --out {output} > {log} 2>&1"

    rule sweep_summary:
        input:
            table=config["sweep"]["table"],
            metrics=expand(f"{R}/sweep/{{params}}/metrics.csv", params=SWEEP.instance_patterns),
        output:
            csv=f"{R}/sweep/summary.csv",
            figure=report(multiext(f"{R}/sweep/sweep", ".png", ".pdf"), caption=caption("sweep"),
                          category="Parameter sweep"),
        params:
            figure=lambda wildcards, output: output.figure[0].removesuffix(".png"),
        log:
            f"{LOGS}/sweep/summary.log",
        conda:
            ENV
        shell:
            "python -m ergimit sweep-summary --table {input.table} --metrics {input.metrics}"
            " --out-csv {output.csv} --out-figure {params.figure} > {log} 2>&1"

    rule sweep:
        input:
            rules.sweep_summary.output,
