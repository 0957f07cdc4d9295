"""HTML tables for the results' ``_repr_html_`` (Jupyter): one layout for every result."""

from __future__ import annotations

import html
from collections.abc import Sequence

__all__ = ["html_table"]

_STYLE = "border-collapse:collapse;font-size:90%"


def html_table(
    title: str,
    header: Sequence[str],
    rows: Sequence[Sequence[object]],
    notes: Sequence[str] = (),
) -> str:
    """A titled table: every cell and note escaped (messages can hold ``<``)."""
    head = "".join(f"<th style='text-align:left'>{html.escape(str(h))}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows
    )
    lines = "".join(f"<p style='margin:2px 0'>{html.escape(n)}</p>" for n in notes)
    return (
        f"<div><strong>{html.escape(title)}</strong>"
        f"<table style='{_STYLE}'><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
        f"{lines}</div>"
    )
