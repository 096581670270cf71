"""What each table of results/stats/ holds, as {name: (title, caption, {column: meaning})}: a view of the
tables of `ergimit.registry` (kept for callers of `table_docs`)."""

from __future__ import annotations

from .registry import TABLES


def table_docs() -> dict[str, tuple[str, str, dict[str, str]]]:
    """{table name (results/stats/<name>.csv): (title, one-paragraph caption, {column: description})}."""
    return {name: (t.title, t.caption, dict(t.columns)) for name, t in TABLES.items()}
