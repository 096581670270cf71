"""Figures (ergimit/figures/, one style): the paper's Figs. 2-4, and two figures a subject for its page."""


rule figures:
    input:
        example_selection=[selection_table(s) for s in SUBJECTS],
        example_definitions=lambda wildcards: [f for s in SUBJECTS for f in definition_files(s)],
        example_reconstructions=lambda wildcards: [d for s in SUBJECTS for d in reconstruction_dirs(s)],
        study=STUDY["study"],
        expert_definition=f"{R}/definitions/{EXPERT}/expert.json",
        expert_reconstructions=f"{R}/reconstructions/{EXPERT}",
        metrics=f"{R}/metrics.csv",
        values=f"{R}/stats/subjects.csv",
        comparisons=f"{R}/stats/comparisons.csv",
    output:
        fig2=report(figure_file("fig2"), caption=caption("fig2"), category=registry.FIGURES["fig2"].category),
        fig3=report(figure_file("fig3"), caption=caption("fig3"), category=registry.FIGURES["fig3"].category),
        fig4=report(figure_file("fig4"), caption=caption("fig4"), category=registry.FIGURES["fig4"].category),
        pdfs=[figure_file(key, ".pdf") for key in ("fig2", "fig3", "fig4")],
        example=f"{R}/figures/fig3.json",
    params:
        rule=config["figures"]["example_subject_rule"],
        target=config["figures"]["example_demo_success_s"],
        # the configured subject only where the rule uses it (the job does not name a subject Fig. 3 may not show)
        subject=lambda wildcards: (f"--example-subject {config['figures']['example_subject']}"
                                   if config["figures"]["example_subject_rule"] == "configured" else ""),
        out_dir=lambda wildcards, output: os.path.dirname(output.fig2),
    log:
        f"{LOGS}/figures.log",
    conda:
        ENV
    shell:
        "python -m ergimit figures --study {input.study} --expert-definition {input.expert_definition}"
        " --expert-reconstructions {input.expert_reconstructions} --example-selection {input.example_selection}"
        " --example-definitions {input.example_definitions} --example-reconstructions {input.example_reconstructions}"
        " --example-rule {params.rule} --example-demo-success {params.target} {params.subject}"
        " --metrics {input.metrics} --values {input.values} --comparisons {input.comparisons}"
        " --out-dir {params.out_dir} --out-example {output.example} > {log} 2>&1"


rule subject_figures:
    input:
        selection=f"{R}/selection/{{subject}}/selection.csv",
        demos=f"{R}/selection/{{subject}}/demos",
        definitions=lambda wildcards: definition_files(wildcards.subject),
        reconstructions=lambda wildcards: reconstruction_dirs(wildcards.subject),
        study=study_dir,
    output:
        demos=report(f"{R}/figures/subjects/{{subject}}_demos.png", caption=caption("subject_demos"),
                     category="Subjects", subcategory="{subject}"),
        definitions=report(f"{R}/figures/subjects/{{subject}}_definitions.png",
                           caption=caption("subject_definitions"), category="Subjects", subcategory="{subject}"),
        pdfs=multiext(f"{R}/figures/subjects/{{subject}}_", "demos.pdf", "definitions.pdf"),
    params:
        theta_dot_max=config["features"]["theta_dot_max"],
    log:
        f"{LOGS}/subject_figures/{{subject}}.log",
    conda:
        ENV
    shell:
        "python -m ergimit subject-figures --study {input.study} --selection {input.selection}"
        " --definitions {input.definitions} --reconstructions {input.reconstructions} --theta-dot-max {params.theta_dot_max}"
        " --out-demos {output.demos} --out-definitions {output.definitions} > {log} 2>&1"
