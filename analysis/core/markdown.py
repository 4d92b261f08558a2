"""Markdown tables: the one helper the reports render their tables with.

table(["rho", "phi_c"], [["1.4", "0.843 ± 0.001"]])
-> ["| rho | phi_c |", "|---|---|", "| 1.4 | 0.843 ± 0.001 |"]
"""

from __future__ import annotations

from typing import Iterable, Sequence

__all__ = ["row", "table"]


def row(cells: Iterable) -> str:
    """One line of a table: its cells (each ``str()``) between bars."""
    return "| " + " | ".join(str(c) for c in cells) + " |"


def table(head: Sequence, rows: Iterable[Iterable] = ()) -> list[str]:
    """A table's lines: its head, the rule under it and one line per row."""
    return [row(head), "|" + "---|" * len(head)] + [row(r) for r in rows]
