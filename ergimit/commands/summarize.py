"""`python -m ergimit summarize --comparisons C.csv --noninferiority N.csv --values V.csv --runs runs.csv
--densities densities.csv --validated validated.json --duration 30 --out summary.md`.

results/summary.md: our statistics beside the paper's, which claims reproduce by rules printed with them,
each verdict computed again on the replicate (--replicate-*: a changed verdict is borderline), and the likely
causes, argued from the numbers, of those that do not. Every number it cites is read from the tables given.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--comparisons", required=True, metavar="comparisons.csv")
    p.add_argument("--noninferiority", required=True, metavar="noninferiority.csv")
    p.add_argument("--values", required=True, metavar="subjects.csv")
    p.add_argument("--runs", required=True, metavar="runs.csv", help="every reconstruction's stays (run-stats)")
    p.add_argument("--densities", required=True, metavar="densities.csv", help="every definition's density (run-stats)")
    p.add_argument("--replicate-comparisons", default=None, metavar="comparisons.csv")
    p.add_argument("--replicate-noninferiority", default=None, metavar="noninferiority.csv")
    p.add_argument("--replicate-runs", default=None, metavar="runs.csv")
    p.add_argument("--replicate-seeds", type=int, nargs="*", default=[], help="the replicate's seeds (for the text)")
    p.add_argument("--validated", required=True, metavar="validated.json", help="the study's validation summary")
    p.add_argument("--duration", type=float, required=True, help="reconstruction length (s)")
    p.add_argument("--gap", type=float, default=0.2,
                   help="stays in the success set separated by less than this (s) count as one")
    p.add_argument("--negative-weight", type=float, default=None, help="gamma of the definitions (the uniform term's "
                   "level in negonly is 1 / (1 - gamma))")
    p.add_argument("--append", nargs="*", default=[], metavar="PART.md",
                   help="further sections to append (e.g. results/arm/summary.md; its unmet claims are listed)")
    p.add_argument("--about", default="", metavar="TEXT",
                   help="what the study is (design, selection rule, participants, expert), printed under the title")
    p.add_argument("--out", required=True, metavar="summary.md")


def run(args) -> int:
    import json
    from pathlib import Path

    import pandas as pd

    from ..errors import InputError
    from ..reports.summary import summary_markdown
    from ..fileio import atomic_write_text

    def table(path):
        return pd.read_csv(path, keep_default_na=False, na_values=[""])

    given = [args.replicate_comparisons, args.replicate_noninferiority, args.replicate_runs]
    if any(given) and not all(given):
        raise InputError("--replicate-comparisons, --replicate-noninferiority and --replicate-runs go together: "
                         "give all three (the replicate's tables) or none.")
    replicate = None
    if all(given):
        replicate = {"comparisons": table(args.replicate_comparisons), "runs": table(args.replicate_runs),
                     "noninferiority": table(args.replicate_noninferiority), "seeds": args.replicate_seeds}
    validated = json.loads(Path(args.validated).read_text())
    arm = "\n\n".join(Path(p).read_text().strip("\n") for p in args.append)
    text = summary_markdown(validated.get("name") or "study", list(validated["subjects"]), table(args.comparisons),
                            table(args.noninferiority), table(args.values), table(args.runs), table(args.densities),
                            args.duration, args.gap, args.negative_weight, replicate, arm, about=args.about)
    atomic_write_text(args.out, text)
    print(text)
    return 0
