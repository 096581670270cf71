"""`python -m ergimit summarize --comparisons C.csv --values V.csv --expert-reconstructions DIR ... --out summary.md`.

results/summary.md: our statistics beside the paper's, which claims reproduce by rules printed with them,
and the likely causes, argued from the numbers, of those that do not.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--comparisons", required=True, metavar="comparisons.csv")
    p.add_argument("--values", required=True, metavar="subjects.csv")
    p.add_argument("--expert-reconstructions", required=True, metavar="DIR")
    p.add_argument("--reconstructions", nargs="*", default=[], metavar="DIR",
                   help="the subjects' reconstruction folders (their negonly runs are judged)")
    p.add_argument("--validated", required=True, metavar="validated.json", help="the study's validation summary")
    p.add_argument("--study", required=True, metavar="STUDY", help="study folder whose protocol defines success")
    p.add_argument("--duration", type=float, required=True, help="reconstruction length (s)")
    p.add_argument("--gap", type=float, default=0.2,
                   help="stays in the success set separated by less than this (s) count as one")
    p.add_argument("--append", nargs="*", default=[], metavar="PART.md",
                   help="further sections to append (e.g. results/arm/summary.md; its unmet claims are listed)")
    p.add_argument("--about", default="", metavar="TEXT",
                   help="what the study is (design, selection rule, participants, expert), printed under the title")
    p.add_argument("--out", required=True, metavar="summary.md")


def run(args) -> int:
    import json
    from pathlib import Path

    import pandas as pd

    from ..evaluation import stays
    from ..reports.summary import summary_markdown
    from ..study.format import read_study
    from ..study.results import load_reconstructions
    from ..study.select import study_success
    from ..trajectories import atomic_write_text

    validated = json.loads(Path(args.validated).read_text())
    success = study_success(read_study(args.study))
    runs = load_reconstructions(args.expert_reconstructions).get("expert", {})
    expert = {seed: stays(traj, *success, gap=args.gap) for seed, traj in runs.items()}
    negonly = {}
    for folder in args.reconstructions:
        seeds = load_reconstructions(folder).get("negonly", {})
        if seeds:
            negonly[Path(folder).name] = [stays(t, *success, gap=args.gap)["longest_stay_s"] for _, t in sorted(seeds.items())]
    arm = "\n\n".join(Path(p).read_text().strip("\n") for p in args.append)
    text = summary_markdown(validated.get("name") or Path(args.study).name, list(validated["subjects"]),
                            pd.read_csv(args.comparisons, keep_default_na=False, na_values=[""]),
                            pd.read_csv(args.values, keep_default_na=False, na_values=[""]), expert, negonly,
                            args.duration, args.gap, arm, about=args.about)
    atomic_write_text(args.out, text)
    print(text)
    return 0
