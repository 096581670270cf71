"""`python -m ergimit run-stats --definitions DEF.json... --reconstructions DIR... --study STUDY --gap 0.2
--out-runs runs.csv [--out-densities densities.csv]`.

What every reconstruction did (first entry, longest stay, time inside, the stay that lasts to the end, time
spent spinning fast and at the edge of the theta_dot box) and where every task definition puts its density
(ergimit/stats/runs.py, docs/method.md §6.8): the numbers the verdicts on held inversions cite. A definition
file is <results>/definitions/<subject>/<name>.json and a reconstruction folder <results>/.../<subject>: the
subject is the folder's name.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--definitions", nargs="*", default=[], metavar="DEF.json",
                   help="task definitions, in folders named by subject")
    p.add_argument("--reconstructions", nargs="+", required=True, metavar="DIR",
                   help="reconstruction folders, one a subject (named by it)")
    p.add_argument("--study", required=True, metavar="STUDY", help="study folder whose protocol defines success")
    p.add_argument("--gap", type=float, default=0.2,
                   help="stays in the success set separated by less than this (s) count as one (default 0.2)")
    p.add_argument("--theta-dot-max", type=float, required=True,
                   help="the feature space's theta_dot box, +- this (rad/s): its outer third is 'fast'")
    p.add_argument("--out-runs", required=True, metavar="runs.csv")
    p.add_argument("--out-densities", default=None, metavar="densities.csv")


def run(args) -> int:
    from pathlib import Path

    from ..definitions import TaskDefinition
    from ..errors import InputError
    from ..fileio import format_table
    from ..stats.runs import density_table, run_table
    from ..study.format import read_study_file
    from ..study.results import load_reconstructions
    from ..study.select import study_success
    from ..fileio import atomic_write_text

    if args.gap < 0:
        raise InputError(f"--gap must be 0 or more, got {args.gap}.")
    success = study_success(read_study_file(args.study))
    definitions: dict[str, dict] = {}
    for path in args.definitions:
        definitions.setdefault(Path(path).parent.name, {})[Path(path).stem] = TaskDefinition.load(path)
    if not args.theta_dot_max > 0:
        raise InputError(f"--theta-dot-max must be positive, got {args.theta_dot_max}.")
    other = sorted({f"{p}" for p, d in ((p, TaskDefinition.load(p)) for p in args.definitions)
                    if float(d.space.hi[1]) != args.theta_dot_max})
    if other:
        raise InputError(f"{other[0]}: its theta_dot box is not +-{args.theta_dot_max:g} rad/s (--theta-dot-max); "
                         "one study has one feature space.")
    runs = {Path(folder).name: load_reconstructions(folder) for folder in args.reconstructions}
    tables = {args.out_runs: run_table(runs, success, args.gap, args.theta_dot_max)}
    if args.out_densities:
        tables[args.out_densities] = density_table(definitions, success)
    for path, table in tables.items():
        atomic_write_text(path, format_table(table))
        print(f"wrote {path}: {len(table)} rows")
    return 0
