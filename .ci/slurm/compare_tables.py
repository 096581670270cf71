"""Compare the tables of two results folders byte for byte and list the files that differ.

Used by CI to show that the DAG run through SLURM writes the same tables as a local run:

    python .ci/slurm/compare_tables.py RESULTS_A RESULTS_B --require metrics.csv --require stats/comparisons.csv

Exit status: 0 when every table is identical and every required table exists in both folders,
1 when any table differs or is missing from one side, 2 on a usage error.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

TABLE_SUFFIXES = (".csv", ".tsv")


def tables(root: Path, suffixes: tuple[str, ...]) -> set[str]:
    """Relative POSIX paths of the table files anywhere under `root`."""
    return {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file() and p.name.endswith(suffixes)}


def compare(a: Path, b: Path, required: list[str], suffixes: tuple[str, ...] = TABLE_SUFFIXES) -> dict[str, list[str]]:
    """Tables of both folders sorted into `identical`, `differ`, `missing_in_a` and `missing_in_b`
    (a required table counts whatever its suffix, and is missing where it is not a file)."""
    in_a = tables(a, suffixes) | {r for r in required if (a / r).is_file()}
    in_b = tables(b, suffixes) | {r for r in required if (b / r).is_file()}
    both = sorted(in_a & in_b)
    same = [rel for rel in both if (a / rel).read_bytes() == (b / rel).read_bytes()]
    return {
        "identical": same,
        "differ": [rel for rel in both if rel not in same],
        "missing_in_a": sorted((in_b - in_a) | {r for r in required if r not in in_a}),
        "missing_in_b": sorted((in_a - in_b) | {r for r in required if r not in in_b}),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("a", type=Path, help="first results folder")
    parser.add_argument("b", type=Path, help="second results folder")
    parser.add_argument("--require", action="append", default=[], metavar="REL_PATH",
                        help="a table that must exist in both folders (repeatable)")
    parser.add_argument("--suffix", action="append", metavar=".EXT",
                        help=f"file endings that count as tables (repeatable; default {' '.join(TABLE_SUFFIXES)})")
    args = parser.parse_args(argv)
    for folder in (args.a, args.b):
        if not folder.is_dir():
            print(f"compare_tables: error: {folder} is not a folder", file=sys.stderr)
            return 2
    result = compare(args.a, args.b, args.require, tuple(args.suffix or TABLE_SUFFIXES))
    for rel in result["differ"]:
        print(f"DIFFERS   {rel}")
    for key, folder in (("missing_in_a", args.a), ("missing_in_b", args.b)):
        for rel in result[key]:
            print(f"MISSING   {rel} in {folder}")
    bad = len(result["differ"]) + len(result["missing_in_a"]) + len(result["missing_in_b"])
    print(f"compare_tables: {len(result['identical'])} identical, {bad} differing or missing "
          f"({args.a} vs {args.b})")
    if not result["identical"] and not bad:
        print("compare_tables: no tables found: nothing was compared", file=sys.stderr)
    return 1 if bad or not result["identical"] else 0


if __name__ == "__main__":
    sys.exit(main())
