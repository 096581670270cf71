"""`python -m ergimit sweep-summary --table SWEEP.tsv --metrics M.csv... --out-csv S.csv --out-figure FIG`."""


def add_arguments(p) -> None:
    p.add_argument("--table", required=True, metavar="SWEEP.tsv", help="the sweep's settings, one row each")
    p.add_argument("--metrics", nargs="+", required=True, metavar="metrics.csv", help="one per row, in row order")
    p.add_argument("--out-csv", required=True)
    p.add_argument("--out-figure", required=True, help="figure path without suffix (PNG and PDF are written)")


def run(args) -> int:
    from ..study.sweep import read_sweep_table, summarize_sweep, sweep_figure, write_summary

    summary = summarize_sweep(read_sweep_table(args.table), args.metrics)
    write_summary(summary, args.out_csv)
    sweep_figure(summary, args.out_figure)
    print(f"wrote {args.out_csv} and {args.out_figure}.png/.pdf: {len(summary) // 2} settings")
    return 0
