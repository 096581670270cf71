"""The study's statistics (ergimit/stats/, docs/method.md §6): the tests of the paper's claims (the paired
comparisons, the non-inferiority tests) and the per-subject values they compare; what each reconstruction did
and where each definition puts its density (run_stats); beside them bootstrap CIs, a mixed model, power
(stats_review) and learning across sets from every attempt of the study (stats_learning). The replicate
(config reconstruction.replicate_seeds: the same study reconstructed from other perturbed starts) gets the
tests of the claims again, under stats/replicate/."""


rule stats:
    input:
        metrics=f"{R}/metrics.csv",
        validated=f"{R}/validated/study.json",
    output:
        comparisons=report(f"{R}/stats/comparisons.csv", caption=caption("table_comparisons"), category="2. Statistics"),
        values=report(f"{R}/stats/subjects.csv", caption=caption("table_subjects"), category="2. Statistics"),
        noninferiority=report(f"{R}/stats/noninferiority.csv", caption=caption("table_noninferiority"), category="2. Statistics"),
    params:
        s=config["stats"],
    log:
        f"{LOGS}/stats.log",
    conda:
        ENV
    shell:
        "python -m ergimit stats {input.metrics} --validated {input.validated}"
        " --margin {params.s[noninferiority_margin]} --alpha {params.s[alpha]}"
        " --out-comparisons {output.comparisons} --out-subjects {output.values}"
        " --out-noninferiority {output.noninferiority} > {log} 2>&1"


use rule stats as stats_replicate with:
    input:
        metrics=f"{R}/replicate/metrics.csv",
        validated=f"{R}/validated/study.json",
    output:
        comparisons=f"{R}/stats/replicate/comparisons.csv",
        values=f"{R}/stats/replicate/subjects.csv",
        noninferiority=f"{R}/stats/replicate/noninferiority.csv",
    log:
        f"{LOGS}/stats_replicate.log",


rule run_stats:
    input:
        definitions=lambda wildcards: [f for s in ALL_SUBJECTS for f in definition_files(s)],
        reconstructions=lambda wildcards: [d for s in ALL_SUBJECTS for d in reconstruction_dirs(s)],
        study=STUDY["study"],
    output:
        runs=report(f"{R}/stats/runs.csv", caption=caption("table_runs"), category="2. Statistics"),
        densities=report(f"{R}/stats/densities.csv", caption=caption("table_densities"), category="2. Statistics"),
    params:
        gap=GAP,
        theta_dot_max=config["features"]["theta_dot_max"],
    log:
        f"{LOGS}/run_stats.log",
    conda:
        ENV
    shell:
        "python -m ergimit run-stats --definitions {input.definitions} --reconstructions {input.reconstructions}"
        " --study {input.study} --gap {params.gap} --theta-dot-max {params.theta_dot_max}"
        " --out-runs {output.runs} --out-densities {output.densities} > {log} 2>&1"


rule run_stats_replicate:
    input:
        reconstructions=lambda wildcards: [d for s in ALL_SUBJECTS for d in replicate_dirs(s)],
        study=STUDY["study"],
    output:
        runs=f"{R}/stats/replicate/runs.csv",
    params:
        gap=GAP,
        theta_dot_max=config["features"]["theta_dot_max"],
    log:
        f"{LOGS}/run_stats_replicate.log",
    conda:
        ENV
    shell:
        "python -m ergimit run-stats --reconstructions {input.reconstructions} --study {input.study}"
        " --gap {params.gap} --theta-dot-max {params.theta_dot_max} --out-runs {output.runs} > {log} 2>&1"


rule stats_review:
    input:
        metrics=f"{R}/metrics.csv",
        validated=f"{R}/validated/study.json",
    output:
        bootstrap=report(f"{R}/stats/bootstrap.csv", caption=caption("table_bootstrap"), category="2. Statistics"),
        mixed=report(f"{R}/stats/mixed_model.csv", caption=caption("table_mixed_model"), category="2. Statistics"),
        power=report(f"{R}/stats/power.csv", caption=caption("table_power"), category="2. Statistics"),
    params:
        s=config["stats"],
    log:
        f"{LOGS}/stats_review.log",
    conda:
        ENV
    shell:
        "python -m ergimit stats-review {input.metrics} --validated {input.validated}"
        " --alpha {params.s[alpha]} --power {params.s[power]}"
        " --confidence {params.s[bootstrap][confidence]} --resamples {params.s[bootstrap][resamples]}"
        " --seed {params.s[bootstrap][seed]}"
        " --out-bootstrap {output.bootstrap}"
        " --out-mixed {output.mixed} --out-power {output.power} > {log} 2>&1"


rule stats_learning:
    input:
        study=STUDY["study"],
        validated=f"{R}/validated/study.json",
    output:
        attempts=report(f"{R}/stats/attempts.csv", caption=caption("table_attempts"), category="2. Statistics"),
        learning=report(f"{R}/stats/learning.csv", caption=caption("table_learning"), category="2. Statistics"),
    log:
        f"{LOGS}/stats_learning.log",
    conda:
        ENV
    shell:
        "python -m ergimit stats-learning {input.study} --validated {input.validated}"
        " --out-attempts {output.attempts} --out-learning {output.learning} > {log} 2>&1"
