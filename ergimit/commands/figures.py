"""`python -m ergimit figures ...`: the paper's Figs. 2-4 from the pipeline's results (PNG and PDF).

Fig. 2: the expert definition and its reconstruction; Fig. 3: one subject's posonly, negonly and posneg
definitions and reconstructions; Fig. 4: demos vs posonly vs posneg over all subjects with the tests.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--study", required=True, metavar="STUDY", help="study folder whose protocol defines success")
    p.add_argument("--expert-definition", required=True, metavar="expert.json")
    p.add_argument("--expert-reconstructions", required=True, metavar="DIR")
    p.add_argument("--example-selection", required=True, metavar="selection.csv", help="Fig. 3's subject")
    p.add_argument("--example-definitions", nargs="*", default=[], metavar="DEF.json")
    p.add_argument("--example-reconstructions", nargs="*", default=[], metavar="DIR", help="none, or its folder")
    p.add_argument("--values", required=True, metavar="subjects.csv", help="per-subject values (ergimit stats)")
    p.add_argument("--comparisons", required=True, metavar="comparisons.csv")
    p.add_argument("--out", nargs=3, required=True, metavar=("FIG2", "FIG3", "FIG4"),
                   help="the three figures' paths (each written as .png and .pdf)")


def run(args) -> int:
    import pandas as pd

    from ..definitions import TaskDefinition
    from ..errors import InputError
    from ..figures.cartpole import comparison_figure, definitions_figure, expert_figure
    from ..figures.style import savefig
    from ..study.format import read_study
    from ..study.results import load_reconstructions, subject_panels
    from ..study.select import read_selection, study_success

    success = study_success(read_study(args.study))
    runs = load_reconstructions(args.expert_reconstructions).get("expert", {})
    if not runs:
        raise InputError(f"{args.expert_reconstructions}: no expert_<seed>.csv reconstruction to draw.")
    seed = min(runs)
    fig = expert_figure(TaskDefinition.load(args.expert_definition), runs[seed], success,
                        title=f"Expert task definition and its reconstruction (seed {seed})")
    savefig(fig, args.out[0])
    subject = read_selection(args.example_selection).subject
    panels = subject_panels(args.example_selection, args.example_definitions, args.example_reconstructions)
    savefig(definitions_figure(subject, panels, success), args.out[1])
    savefig(comparison_figure(pd.read_csv(args.values), pd.read_csv(args.comparisons, keep_default_na=False,
                                                                      na_values=[""])), args.out[2])
    print(f"wrote {', '.join(args.out)} (.png, .pdf); Fig. 3 shows {subject}")
    return 0
