"""`python -m ergimit verify RESULTS`: are this run's tables the published run's, byte for byte?"""

from __future__ import annotations

import sys


def add_arguments(parser) -> None:
    parser.add_argument("results", metavar="RESULTS", help="the results folder of a finished run")
    parser.add_argument("--run", default="default", metavar="NAME",
                        help="the published run to check against: default (config/config.yaml) or small "
                             "(config/small.yaml); default: default")
    parser.add_argument("--checksums", default=None, metavar="FILE",
                        help="check against this sha256sum file instead of a published run")
    parser.add_argument("--write", default=None, metavar="FILE",
                        help="write this run's checksums to FILE (sha256sum format) instead of checking")


def run(args) -> int:
    from pathlib import Path

    from ..study import checksums
    from ..fileio import atomic_write_text, check_output

    results = Path(args.results)
    if args.write:
        check_output(args.write, "--write")
        sums = checksums.table_checksums(results)
        atomic_write_text(args.write, checksums.format_checksums(sums))
        print(f"ergimit verify: wrote the checksums of {len(sums)} tables of {results} to {args.write}")
        return 0
    if args.checksums:
        from ..trajectories import read_text
        name = args.checksums
        expected = checksums.parse_checksums(read_text(args.checksums, "checksum file"), args.checksums)
    else:
        name = args.run
        expected = checksums.published(args.run)
    problems = checksums.compare(results, expected)
    if problems:
        for p in problems:
            print(f"ergimit verify: {p.sentence(results, name)}", file=sys.stderr)
        print(f"ergimit verify: {results}: {len(problems)} of {len(expected)} tables do not match the "
              f"published {name} run.", file=sys.stderr)
        return 1
    print(f"ergimit verify: {results}: all {len(expected)} tables are byte-identical to the published {name} run.")
    return 0
