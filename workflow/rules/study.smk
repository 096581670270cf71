"""The study source and its validation: simulate the embedded study and expert (unless the config names
folders), then validate each; nothing downstream runs on a study that fails validation."""


rule simulate_study:
    output:
        directory(f"{R}/raw/simulated"),
    params:
        sim=config["simulation"],
    threads: 2
    log:
        f"{LOGS}/simulate_study.log",
    conda:
        ENV
    shell:
        "python -m ergimit simulate-study --out {output} --seed {params.sim[seed]} --subjects {params.sim[subjects]}"
        " --sets {params.sim[sets]} --attempts {params.sim[attempts]} --duration {params.sim[duration]}"
        " --workers {threads}"
        " > {log} 2>&1"


rule simulate_expert:
    output:
        directory(f"{R}/raw/expert"),
    params:
        seed=config["expert"]["seed"],
    log:
        f"{LOGS}/simulate_expert.log",
    conda:
        ENV
    shell:
        "python -m ergimit simulate-expert --out {output} --seed {params.seed} > {log} 2>&1"


if config["raw_dir"] is None:

    rule calibrate:
        input:
            study=f"{R}/raw/simulated",
            validated=f"{R}/validated/study.json",
        output:
            report(directory(f"{R}/calibration"), patterns=["{name}.png"], caption=caption("calibration"),
                   category="3. Calibration"),
        params:
            results=results_folder,
            study=lambda wildcards, input: from_results(input.study),
            out=lambda wildcards, output: from_results(output[0]),
        log:
            f"{LOGS}/calibrate.log",
        conda:
            ENV
        shell:
            # from the results folder: the report names the study relative to it
            "(cd {params.results:q} && python -m ergimit calibrate {params.study} --out {params.out}) > {log} 2>&1"


rule validate_study:
    input:
        lambda wildcards: STUDY[wildcards.study],
    output:
        f"{R}/validated/{{study}}.json",
    wildcard_constraints:
        study="study|expert",
    params:
        results=results_folder,
        study=lambda wildcards, input: from_results(input[0]),
        summary=lambda wildcards, output: from_results(output[0]),
    log:
        f"{LOGS}/validate_study/{{study}}.log",
    conda:
        ENV
    shell:
        # from the results folder (the summary names the study relative to it); on a bad study, show the
        # validator's messages on the console, not only in the log
        "(cd {params.results:q} && python -m ergimit validate {params.study} --summary {params.summary}) > {log} 2>&1"
        " || (cat {log} >&2; exit 1)"
