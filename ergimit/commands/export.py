"""`python -m ergimit export STUDY --subject S [--set N [--attempt A]] --out F.csv|DIR`: a study's attempts
as the trajectory CSVs (t,theta,theta_dot,x,x_dot,u) that `learn`, `evaluate` and `replay` take."""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("study", metavar="STUDY", help="a study folder in the raw format (data/raw/README.md)")
    p.add_argument("--subject", required=True, metavar="S", help="subject id (as in participants.csv)")
    p.add_argument("--set", dest="set_", type=int, default=None, metavar="N",
                   help="only this set (default: every set of the subject)")
    p.add_argument("--attempt", type=int, default=None, metavar="A",
                   help="only this attempt of --set: --out is then the CSV file (default: every attempt)")
    p.add_argument("--out", required=True, metavar="F.csv|DIR",
                   help="the trajectory CSV of one attempt, else a folder for S_s<set>a<attempt>.csv files")


def file_name(subject: str, set_: int, attempt: int) -> str:
    """The name of one exported attempt in a folder (the item naming of selection.csv)."""
    return f"{subject}_s{set_}a{attempt}.csv"


def run(args) -> int:
    from pathlib import Path

    from ..errors import InputError
    from ..study.format import attempt_trajectory, read_study
    from ..study.validate import validate_study
    from ..trajectories import trajectory_text
    from ..fileio import atomic_write_text

    if args.attempt is not None and args.set_ is None:
        raise InputError(f"--attempt {args.attempt}: give its --set too (attempts are numbered within a set).")
    report = validate_study(args.study)
    if not report.ok:
        more = f" ({len(report.errors) - 1} more problems)" if len(report.errors) > 1 else ""
        raise InputError(f"{report.errors[0].rstrip('.')}{more}; the study must validate before export "
                         f"(python -m ergimit validate {args.study}).")
    study = read_study(args.study)
    if args.subject not in study.subjects:
        raise InputError(f"{study.folder / 'participants.csv'}: no subject {args.subject!r}; the study has "
                         f"{', '.join(study.subjects)}.")
    attempts = [(s, a, rows) for s, a, rows in study.attempts(args.subject)
                if args.set_ in (None, s) and args.attempt in (None, a)]
    if not attempts:
        what = (f"set {args.set_}, attempt {args.attempt}" if args.attempt is not None
                else f"set {args.set_}" if args.set_ is not None else "any attempt")
        raise InputError(f"{study.trial_files[args.subject]}: subject {args.subject!r} has no {what}.")
    out = Path(args.out)
    if args.attempt is not None and not out.is_dir():
        if out.suffix != ".csv":
            raise InputError(f"--out {out}: one attempt is written as a .csv trajectory file.")
        targets = [out]
    else:
        if out.exists() and not out.is_dir():
            raise InputError(f"--out {out}: is a file; several attempts are written into a folder.")
        targets = [out / file_name(args.subject, s, a) for s, a, _ in attempts]
    texts = [trajectory_text(attempt_trajectory(rows)) for _, _, rows in attempts]
    for path, text in zip(targets, texts):   # nothing is overwritten: a file there must already be this attempt
        if path.exists() and (not path.is_file() or path.read_bytes() != text.encode()):
            raise InputError(f"--out {path}: exists and holds something else; export writes no file over "
                             f"another (remove it, or export into a new folder).")
    for path, text in zip(targets, texts):
        atomic_write_text(path, text)
    where = targets[0] if len(targets) == 1 else f"{out}/"
    print(f"wrote {where}: {len(targets)} attempt{'s' if len(targets) > 1 else ''} of subject {args.subject} "
          f"(t,theta,theta_dot,x,x_dot,u).")
    return 0
