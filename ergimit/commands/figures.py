"""`python -m ergimit figures ...`: the paper's Figs. 2-4 from the pipeline's results (PNG and PDF).

Fig. 2: the expert definition and its reconstruction; Fig. 3: one subject's posonly, negonly and posneg
definitions and reconstructions, the subject picked by a rule given in advance (--example-rule) and named
in the figure; Fig. 4: demos vs posonly vs posneg over all subjects with the tests.
"""

from __future__ import annotations

RULES = ("nearest_demo_success", "configured")


def add_arguments(p) -> None:
    p.add_argument("--study", required=True, metavar="STUDY", help="study folder whose protocol defines success")
    p.add_argument("--expert-definition", required=True, metavar="expert.json")
    p.add_argument("--expert-reconstructions", required=True, metavar="DIR")
    p.add_argument("--example-selection", nargs="+", required=True, metavar="selection.csv",
                   help="the selection tables of Fig. 3's candidate subjects")
    p.add_argument("--example-definitions", nargs="*", default=[], metavar="DEF.json",
                   help="their definitions (<subject>/<name>.json)")
    p.add_argument("--example-reconstructions", nargs="*", default=[], metavar="DIR",
                   help="their reconstruction folders (named after the subject)")
    p.add_argument("--example-rule", choices=RULES, default="nearest_demo_success",
                   help="Fig. 3's subject: the one whose positive demos' mean success time is nearest "
                        "--example-demo-success, or --example-subject")
    p.add_argument("--example-demo-success", type=float, default=5.6,
                   help="target mean success time of the demos (s; the paper's Subject 6: 5.6 s)")
    p.add_argument("--example-subject", default=None, help="the subject of the 'configured' rule")
    p.add_argument("--metrics", required=True, metavar="metrics.csv", help="the demos' success times")
    p.add_argument("--values", required=True, metavar="subjects.csv", help="per-subject values (ergimit stats)")
    p.add_argument("--comparisons", required=True, metavar="comparisons.csv")
    p.add_argument("--out-dir", required=True, metavar="DIR",
                   help="writes fig2, fig3 and fig4 here, named as the registry names them (.png and .pdf)")
    p.add_argument("--out-example", required=True, metavar="fig3.json", help="Fig. 3's subject and why")


def choose_example(candidates: list[str], demo_success: dict[str, float], rule: str, target: float,
                   configured: str | None) -> tuple[str, str]:
    """(subject, why) for Fig. 3 among the candidates (subjects with all three definitions, in order)."""
    if rule == "configured" and configured in candidates:
        return configured, f"{configured}: the subject named in the configuration"
    scored = [(abs(demo_success[s] - target), i, s) for i, s in enumerate(candidates) if s in demo_success]
    if not scored:
        return candidates[0], f"{candidates[0]}: the first subject with all three definitions"
    s = min(scored)[2]
    prefix = f"{configured} is not a subject with all three definitions; " if rule == "configured" else ""
    return s, (f"{prefix}{s}: the subject whose positive demos' mean success time ({demo_success[s]:.2f} s) is "
               f"nearest {target:g} s (the paper's Subject 6)")


def run(args) -> int:
    import json
    from pathlib import Path

    import pandas as pd

    from .. import registry
    from ..definitions import TaskDefinition
    from ..errors import InputError
    from ..figures.cartpole import comparison_figure, definitions_figure, expert_figure
    from ..figures.style import savefig
    from ..study.format import read_study
    from ..study.results import load_reconstructions, read_metrics, subject_panels
    from ..study.select import read_selection, study_success
    from ..trajectories import atomic_write_text

    out = {key: Path(args.out_dir) / Path(registry.FIGURES[key].file).name for key in ("fig2", "fig3", "fig4")}
    success = study_success(read_study(args.study))
    runs = load_reconstructions(args.expert_reconstructions).get("expert", {})
    if not runs:
        raise InputError(f"{args.expert_reconstructions}: no expert_<seed>.csv reconstruction to draw.")
    seed = min(runs)
    fig = expert_figure(TaskDefinition.load(args.expert_definition), runs[seed], success,
                        title=f"Expert task definition and its reconstruction (seed {seed})")
    savefig(fig, out["fig2"])

    tables = {read_selection(p).subject: p for p in args.example_selection}
    full = [s for s, p in tables.items() if all(r is None for r in read_selection(p).definitions().values())]
    candidates = full or list(tables)
    metrics = read_metrics(args.metrics)
    demos = metrics[metrics["source"] == "demo_pos"].groupby("subject")["success_time_s"].mean().to_dict()
    subject, why = choose_example(candidates, demos, args.example_rule, args.example_demo_success,
                                  args.example_subject)
    values = pd.read_csv(args.values)
    v = values[(values["subject"] == subject) & (values["outcome"] == "success_time_s")]
    numbers = ", ".join(f"{g} {v[g].iloc[0]:.2f} s" for g in ("demos", "posonly", "negonly", "posneg")
                        if len(v) and g in v and pd.notna(v[g].iloc[0]))
    annotation = f"{why}; mean success time: {numbers}" if numbers else why
    panels = subject_panels(tables[subject], [p for p in args.example_definitions if Path(p).parent.name == subject],
                            [d for d in args.example_reconstructions if Path(d).name == subject])
    savefig(definitions_figure(subject, panels, success, annotation=annotation), out["fig3"])
    savefig(comparison_figure(values, pd.read_csv(args.comparisons, keep_default_na=False, na_values=[""])),
            out["fig4"])
    atomic_write_text(args.out_example, json.dumps({"subject": subject, "rule": args.example_rule,
                                                    "why": why, "annotation": annotation}, indent=1) + "\n")
    print(f"wrote {', '.join(map(str, out.values()))} (.png, .pdf); Fig. 3 shows {annotation}")
    return 0
