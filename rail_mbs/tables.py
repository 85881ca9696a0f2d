"""Markdown tables: the one builder the studies, the report and the scripts write tables with."""

from __future__ import annotations

__all__ = ["markdown_table"]


def markdown_table(header, rows) -> str:
    """A Markdown table (cells converted with ``str``, a ``|`` in a cell escaped so that it
    does not split the cell, as in ``|A/θ_st|``)."""
    def cell(value) -> str:
        return str(value).replace("|", "\\|")

    lines = ["| " + " | ".join(map(cell, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(cell, row)) + " |" for row in rows]
    return "\n".join(lines)
