"""`arm-figures`: the arm tasks' Figs. 5 and 6 (PNG and PDF) from the reaching and cleaning batches.

    python -m ergimit arm-figures --reaching results/arm/reaching --cleaning results/arm/cleaning \
        --cleaning-demos results/arm/demos/cleaning --run 1 --out-dir results/arm/figures

Fig. 5 draws run RUN of posonly and posneg (the same start), Fig. 6 run RUN of posneg and the
demonstrations pos_01 and neg_01; see ergimit/figures/arm.py.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--reaching", required=True, type=Path, help="reaching batch folder (arm-run)")
    parser.add_argument("--cleaning", required=True, type=Path, help="cleaning batch folder (arm-run)")
    parser.add_argument("--cleaning-demos", required=True, type=Path, help="cleaning demos folder (arm-demos)")
    parser.add_argument("--run", type=int, default=1, help="which run to draw (default 1)")
    parser.add_argument("--out-dir", required=True, type=Path, help="writes fig5 and fig6 .png/.pdf here")


def run(args) -> int:
    from ..arm.runs import METRIC_COLUMNS, batch_definitions, read_run, read_table, run_name
    from ..arm.tasks import CLEANING, REACHING
    from ..arm.teleop import demo_files, read_recording
    from ..errors import InputError
    from ..figures.arm import cleaning_figure, reaching_figure
    from ..figures.style import savefig

    def runs_of(folder, names):
        path = {n: folder / "runs" / run_name(n, args.run) for n in names}
        missing = [str(p) for p in path.values() if not p.exists()]
        if missing:
            raise InputError(f"{missing[0]}: no such run; --run must be one of the batch's runs.")
        return {n: read_run(p) for n, p in path.items()}

    from ..arm.plan import SAFE

    reaching_defs = batch_definitions(args.reaching)
    fig5 = reaching_figure(REACHING, reaching_defs,
                           runs_of(args.reaching, ("posonly", "posneg") + ((SAFE,) if SAFE in reaching_defs else ())),
                           args.run)
    savefig(fig5, args.out_dir / "fig5")
    files = demo_files(args.cleaning_demos)
    first = {label: f for f, label in reversed(files)}   # the first file of each label
    if set(first) != {"positive", "negative"}:
        raise InputError(f"{args.cleaning_demos}: Fig. 6 needs a positive and a negative demonstration.")
    demos = tuple((first[label].name, read_recording(first[label])) for label in ("positive", "negative"))
    fig6 = cleaning_figure(CLEANING, batch_definitions(args.cleaning), demos,
                           runs_of(args.cleaning, ("posneg",))["posneg"],
                           read_table(args.cleaning / "metrics.csv", METRIC_COLUMNS), args.run)
    savefig(fig6, args.out_dir / "fig6")
    print(f"wrote {args.out_dir}/fig5 and fig6 (.png, .pdf), run {args.run}")
    return 0
