"""The study's statistics (ergimit/stats/, docs/method.md §6): the paper's paired comparisons and the
per-subject values they compare; beside them equivalence, bootstrap CIs, a mixed model, power
(stats_review) and learning across sets from every attempt of the study (stats_learning)."""


rule stats:
    input:
        metrics=f"{R}/metrics.csv",
        validated=f"{R}/validated/study.json",
    output:
        comparisons=report(f"{R}/stats/comparisons.csv", caption="../report/stats.rst", category="2. Statistics"),
        values=report(f"{R}/stats/subjects.csv", caption="../report/stats.rst", category="2. Statistics"),
    log:
        f"{LOGS}/stats.log",
    conda:
        ENV
    shell:
        "python -m ergimit stats {input.metrics} --validated {input.validated}"
        " --out-comparisons {output.comparisons} --out-subjects {output.values} > {log} 2>&1"


rule stats_review:
    input:
        metrics=f"{R}/metrics.csv",
        validated=f"{R}/validated/study.json",
    output:
        equivalence=report(f"{R}/stats/equivalence.csv", caption="../report/stats_review.rst", category="2. Statistics"),
        bootstrap=report(f"{R}/stats/bootstrap.csv", caption="../report/stats_review.rst", category="2. Statistics"),
        mixed=report(f"{R}/stats/mixed_model.csv", caption="../report/stats_review.rst", category="2. Statistics"),
        power=report(f"{R}/stats/power.csv", caption="../report/stats_review.rst", category="2. Statistics"),
    params:
        s=config["stats"],
    log:
        f"{LOGS}/stats_review.log",
    conda:
        ENV
    shell:
        "python -m ergimit stats-review {input.metrics} --validated {input.validated}"
        " --margin {params.s[equivalence_margin]} --alpha {params.s[alpha]} --power {params.s[power]}"
        " --confidence {params.s[bootstrap][confidence]} --resamples {params.s[bootstrap][resamples]}"
        " --seed {params.s[bootstrap][seed]}"
        " --out-equivalence {output.equivalence} --out-bootstrap {output.bootstrap}"
        " --out-mixed {output.mixed} --out-power {output.power} > {log} 2>&1"


rule stats_learning:
    input:
        study=STUDY["study"],
        validated=f"{R}/validated/study.json",
    output:
        attempts=report(f"{R}/stats/attempts.csv", caption="../report/stats_review.rst", category="2. Statistics"),
        learning=report(f"{R}/stats/learning.csv", caption="../report/stats_review.rst", category="2. Statistics"),
    log:
        f"{LOGS}/stats_learning.log",
    conda:
        ENV
    shell:
        "python -m ergimit stats-learning {input.study} --validated {input.validated}"
        " --out-attempts {output.attempts} --out-learning {output.learning} > {log} 2>&1"
