"""`python -m ergimit select STUDY --subject S --out-table selection.csv --out-demos DIR`: pick a subject's demos.

The paper's rule (ergimit/study/select.py): the best attempts of the positive set, unsuccessful attempts
of the negative set, labelled attempts as labelled. Writes selection.csv and one trajectory CSV a demo.
"""

from __future__ import annotations

import sys


def add_arguments(p) -> None:
    p.add_argument("study", metavar="STUDY", help="a validated study folder")
    p.add_argument("--subject", required=True, help="subject id (as in participants.csv)")
    p.add_argument("--positive-set", type=int, default=3, help="set whose best attempts are the positives (default 3)")
    p.add_argument("--positives", type=int, default=3, help="number of positive demos (default 3)")
    p.add_argument("--negative-set", type=int, default=1, help="set whose unsuccessful attempts are the negatives (default 1)")
    p.add_argument("--negatives", type=int, default=3, help="number of negative demos (default 3)")
    p.add_argument("--rule", choices=("sets", "extremes", "labels"), default="sets",
                   help="sets: the paper's (best of the positive set, unsuccessful of the negative set); extremes: "
                        "best and worst attempts by success time (one session); labels: labelled attempts only")
    p.add_argument("--allow-unsuccessful-positives", action="store_true",
                   help="let an attempt that never entered the success set be a positive")
    p.add_argument("--out-table", required=True, metavar="selection.csv")
    p.add_argument("--out-demos", required=True, metavar="DIR", help="folder for the demos' trajectory CSVs")


def run(args) -> int:
    from ..errors import InputError
    from ..study.format import read_study
    from ..study.select import SelectionRule, select_subject

    if min(args.positives, args.negatives) < 1:
        raise InputError(f"--positives and --negatives must be at least 1, got {args.positives} and {args.negatives}.")
    study = read_study(args.study)
    if args.subject not in study.subjects:
        raise InputError(f"{study.folder / 'participants.csv'}: no subject {args.subject!r}.")
    rule = SelectionRule(args.positive_set, args.positives, args.negative_set, args.negatives,
                         require_success=not args.allow_unsuccessful_positives, kind=args.rule)
    selection = select_subject(study, args.subject, rule, args.out_table, args.out_demos)
    for role, note in selection.notes.items():
        print(f"ergimit select: note: {args.subject}: {note}", file=sys.stderr)
    learnable = selection.learnable()
    print(f"wrote {args.out_table}: {args.subject}: {len(selection.positives)} positive and "
          f"{len(selection.negatives)} negative demos; definitions: {', '.join(learnable) or 'none'}")
    return 0
