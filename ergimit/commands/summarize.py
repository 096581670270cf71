"""`python -m ergimit summarize --comparisons C.csv --values V.csv --expert-reconstructions DIR ... --out summary.md`.

results/summary.md: our statistics beside the paper's, which claims reproduce, and likely causes for
those that do not (ergimit/reports/summary.py).
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--comparisons", required=True, metavar="comparisons.csv")
    p.add_argument("--values", required=True, metavar="subjects.csv")
    p.add_argument("--expert-reconstructions", required=True, metavar="DIR")
    p.add_argument("--validated", required=True, metavar="validated.json", help="the study's validation summary")
    p.add_argument("--study", required=True, metavar="STUDY", help="study folder whose protocol defines success")
    p.add_argument("--duration", type=float, required=True, help="reconstruction length (s)")
    p.add_argument("--append", nargs="*", default=[], metavar="PART.md",
                   help="further sections to append as they are (e.g. results/arm/summary.md)")
    p.add_argument("--out", required=True, metavar="summary.md")


def run(args) -> int:
    import json
    from pathlib import Path

    import pandas as pd

    from ..figures.cartpole import success_intervals
    from ..reports.summary import summary_markdown
    from ..study.format import read_study
    from ..study.results import load_reconstructions
    from ..study.select import study_success
    from ..trajectories import atomic_write_text

    validated = json.loads(Path(args.validated).read_text())
    success = study_success(read_study(args.study))
    runs = load_reconstructions(args.expert_reconstructions).get("expert", {})
    intervals = {seed: success_intervals(traj, success) for seed, traj in runs.items()}
    text = summary_markdown(validated.get("name") or Path(args.study).name, list(validated["subjects"]),
                            pd.read_csv(args.comparisons, keep_default_na=False, na_values=[""]),
                            pd.read_csv(args.values, keep_default_na=False, na_values=[""]), intervals, args.duration)
    for part in args.append:
        text = text.rstrip("\n") + "\n\n" + Path(part).read_text()
    atomic_write_text(args.out, text)
    print(text)
    return 0
