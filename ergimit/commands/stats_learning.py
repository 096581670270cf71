"""`python -m ergimit stats-learning STUDY --validated study.json --out-attempts attempts.csv
--out-learning learning.csv`: success by set and the set-to-set contrasts (ergimit/stats/learning.py,
docs/method.md §6.6), testing the selection rule's premise that the last set is the best and the first
the worst. attempts.csv has every attempt's success time in the study's success set.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("study", metavar="STUDY", help="a validated study folder")
    p.add_argument("--validated", required=True, metavar="study.json",
                   help="the study's validation summary (its subjects are the ones analysed)")
    p.add_argument("--out-attempts", required=True, metavar="attempts.csv")
    p.add_argument("--out-learning", required=True, metavar="learning.csv")


def run(args) -> int:
    from ..errors import InputError
    from ..fileio import format_table
    from ..stats.learning import attempt_table, learning
    from ..study.format import read_study
    from ..fileio import atomic_write_text
    from .helpers import validated_subjects

    subjects = validated_subjects(args.validated)
    study = read_study(args.study)
    missing = [s for s in subjects if s not in study.subjects]
    if missing:
        raise InputError(f"{study.folder / 'participants.csv'}: no subject {missing[0]!r}, which "
                         f"{args.validated} lists; validate the study again.")
    attempts = attempt_table(study, subjects)
    table = learning(attempts)
    atomic_write_text(args.out_attempts, format_table(attempts))
    atomic_write_text(args.out_learning, format_table(table))
    for r in table.itertuples(index=False):
        print(f"{r.term:13s} {r.outcome:15s} {r.unit:10s} {r.estimate:.4g} p={r.p:.3g} p_holm={r.p_holm:.3g} "
              f"best={r.n_best} worst={r.n_worst} {r.note}")
    return 0
