"""`python -m ergimit baselines-subject SEL.csv --study STUDY --seeds 0 1 2 --duration 30 --out DIR`.

One job trains all of a subject's baselines (behaviour cloning bc, k-nearest neighbours bc-knn, behaviour
cloning with the negatives' hinge bc-neg; ergimit/baselines/) on exactly the demonstrations of the task
definition each stands beside, once a seed, and runs each policy closed loop as the reconstructions run:
the study's plant and limits, the seed's hanging start, the reconstructions' control step (--sac, as rule
reconstruct gets it). Writes DIR/policies/<baseline>_<seed>.json and DIR/runs/<baseline>_<seed>.csv; DIR
appears only when complete.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("selection", metavar="SEL.csv", help="the subject's selection.csv (its demos are beside it)")
    p.add_argument("--study", required=True, metavar="STUDY", help="study folder whose plant (study.yaml) is used")
    p.add_argument("--seeds", type=int, nargs="+", required=True,
                   help="seeds; each trains the networks and draws the hanging start as reconstruction seed s does")
    p.add_argument("--duration", type=float, default=30.0, help="seconds to run (default 30)")
    p.add_argument("--sac", nargs="*", default=[], metavar="NAME=VALUE",
                   help="the reconstructions' SAC overrides: their dt, substeps and start_spread apply here")
    p.add_argument("--out", required=True, metavar="DIR")


def run(args) -> int:
    from ..baselines.study import write_subject_baselines
    from ..errors import InputError
    from ..study.format import read_study_file
    from .helpers import sac_config

    if args.duration <= 0:
        raise InputError(f"--duration must be positive, got {args.duration}.")
    plant = read_study_file(args.study).plant
    write_subject_baselines(args.selection, plant, args.seeds, args.duration, sac_config(args.sac), args.out)
    return 0
