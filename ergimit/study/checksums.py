"""Checksums of a finished run's tables, and the check of a run against published ones.

A run's tables are its numbers: `metrics.csv` (every demo and reconstruction), the statistics
(`stats/*.csv`), the selections and the arm's tables. The package ships the SHA-256 of each for the
default study and for the small configuration (`ergimit/data/checksums/`), so that a reader can
tell that their run is the report's run, byte for byte, on their own machine
(`python -m ergimit verify RESULTS`). The files are in `sha256sum` format: `sha256sum -c` in the
results folder checks them too.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ..errors import InputError

# The tables of a run (and of its replicate), as glob patterns relative to the results folder.
TABLE_PATTERNS = ("metrics.csv", "stats/*.csv", "selection/*/selection.csv", "arm/*.csv", "arm/*/details.csv",
                  "replicate/metrics.csv", "stats/replicate/*.csv")
PUBLISHED = ("default", "small")


@dataclass(frozen=True)
class Mismatch:
    """One table that does not match: `kind` is "differs", "missing" (published, not in the run)
    or "extra" (in the run, not published)."""

    table: str
    kind: str
    expected: str = ""
    found: str = ""

    def sentence(self, results: Path, name: str) -> str:
        if self.kind == "missing":
            return f"{results / self.table}: missing; the published {name} run has this table."
        if self.kind == "extra":
            return f"{results / self.table}: not a table of the published {name} run."
        return (f"{results / self.table}: differs from the published {name} run "
                f"(sha256 {self.found[:12]}, published {self.expected[:12]}).")


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def table_checksums(results: str | Path) -> dict[str, str]:
    """{relative POSIX path: sha256} of every table of the run in `results`, sorted by path."""
    root = Path(results)
    if not root.is_dir():
        raise InputError(f"{root}: not a folder; give the results folder of a finished run.")
    found = {p.relative_to(root).as_posix(): p for pattern in TABLE_PATTERNS for p in root.glob(pattern) if p.is_file()}
    return {rel: sha256_file(found[rel]) for rel in sorted(found)}


def format_checksums(sums: dict[str, str]) -> str:
    """sha256sum's format: `<hash>  <path>` a line."""
    return "".join(f"{digest}  {rel}\n" for rel, digest in sums.items())


def parse_checksums(text: str, source: str) -> dict[str, str]:
    """The {path: sha256} of a checksum file in sha256sum's format."""
    out = {}
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        digest, sep, rel = line.partition("  ")
        if not sep or len(digest) != 64 or any(c not in "0123456789abcdef" for c in digest) or not rel:
            raise InputError(f"{source}, line {number}: not a sha256sum line ('<64 hex digits>  <path>').")
        out[rel] = digest
    if not out:
        raise InputError(f"{source}: no checksums.")
    return out


def published(name: str) -> dict[str, str]:
    """The checksums the package publishes for run `name` (one of PUBLISHED)."""
    if name not in PUBLISHED:
        raise InputError(f"published checksums exist for {', '.join(PUBLISHED)}, not {name!r}.")
    ref = resources.files("ergimit") / "data" / "checksums" / f"{name}.sha256"
    return parse_checksums(ref.read_text(), f"the published checksums of the {name} run")


def compare(results: str | Path, expected: dict[str, str]) -> list[Mismatch]:
    """Every way in which the run in `results` differs from `expected` (empty: byte-identical tables)."""
    found = table_checksums(results)
    out = []
    for rel in sorted(set(expected) | set(found)):
        if rel not in found:
            out.append(Mismatch(rel, "missing", expected[rel]))
        elif rel not in expected:
            out.append(Mismatch(rel, "extra", "", found[rel]))
        elif found[rel] != expected[rel]:
            out.append(Mismatch(rel, "differs", expected[rel], found[rel]))
    return out
