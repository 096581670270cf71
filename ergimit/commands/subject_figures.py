"""`python -m ergimit subject-figures --selection SEL.csv [--definitions DEF.json...] [--reconstructions DIR] ...`.

The two figures of a subject's report page: its selected demonstrations, and its task definitions with
their reconstructions (the layout of Fig. 3). Each is written as .png and .pdf.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--study", required=True, metavar="STUDY", help="study folder whose protocol defines success")
    p.add_argument("--selection", required=True, metavar="selection.csv")
    p.add_argument("--definitions", nargs="*", default=[], metavar="DEF.json")
    p.add_argument("--reconstructions", nargs="*", default=[], metavar="DIR", help="none, or the subject's folder")
    p.add_argument("--theta-dot-max", type=float, default=None, help="theta_dot half-width of the box (rad/s)")
    p.add_argument("--out-demos", required=True, metavar="PATH", help="demos figure (.png and .pdf)")
    p.add_argument("--out-definitions", required=True, metavar="PATH", help="definitions figure (.png and .pdf)")


def run(args) -> int:
    from ..definitions import cartpole_features
    from ..figures.cartpole import definitions_figure, demos_figure
    from ..figures.style import savefig
    from ..study.format import read_study_file
    from ..study.results import subject_panels
    from ..study.select import demo_paths, read_selection, study_success
    from ..trajectories import read_trajectory

    success = study_success(read_study_file(args.study))
    subject = read_selection(args.selection).subject
    demos = [(role, p.stem, read_trajectory(p)) for role in ("positive", "negative")
             for p in demo_paths(args.selection, role)]
    space = cartpole_features(args.theta_dot_max)
    savefig(demos_figure(subject, demos, success, space), args.out_demos)
    panels = subject_panels(args.selection, args.definitions, args.reconstructions)
    savefig(definitions_figure(subject, panels, success), args.out_definitions)
    print(f"wrote {args.out_demos} and {args.out_definitions} (.png, .pdf)")
    return 0
