"""`arm-summary`: merge the arm batches' tables and write the arm section of the results summary.

    python -m ergimit arm-summary results/arm/reaching results/arm/cleaning --out-dir results/arm

Writes OUT/metrics.csv (task,definition,run,score,collided), OUT/tracking.csv and OUT/summary.md; with
--out-tests, the one-sided paired tests of the cleaning claims (ergimit.arm.summary.ARM_TEST_COLUMNS).
"""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("batches", nargs="+", type=Path, metavar="BATCH", help="batch folders written by arm-run")
    parser.add_argument("--out-dir", required=True, type=Path, help="where metrics.csv, tracking.csv, summary.md go")
    parser.add_argument("--out-tests", type=Path, default=None, metavar="arm_tests.csv",
                        help="the cleaning claims' one-sided paired tests (results/stats/arm_tests.csv)")


def run(args) -> int:
    from ..arm.summary import _per_definition, merged_tables, read_batch, summary_text, test_table
    from ..fileio import format_table
    from ..fileio import atomic_write_text

    batches = [read_batch(folder) for folder in args.batches]
    metrics, tracking = merged_tables(batches)
    atomic_write_text(args.out_dir / "metrics.csv", format_table(metrics))
    atomic_write_text(args.out_dir / "tracking.csv", format_table(tracking))
    atomic_write_text(args.out_dir / "summary.md", summary_text(batches))
    if args.out_tests:
        tests = test_table({b["task"].name: (b, _per_definition(b)) for b in batches})
        atomic_write_text(args.out_tests, format_table(tests))
    print(f"wrote {args.out_dir}/metrics.csv, tracking.csv and summary.md ({len(metrics)} runs)")
    return 0
