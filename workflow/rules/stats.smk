"""The paired comparisons of the study (ergimit/stats.py) and the per-subject values they compare."""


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
