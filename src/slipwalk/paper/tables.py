"""Tables as (header, rows) of text, rendered as Markdown or HTML."""

from __future__ import annotations

import html as _html

Table = tuple[list[str], list[list[str]]]  # header, rows


def _cell_md(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def table_md(table: Table) -> str:
    """``table`` as a Markdown table (``|`` in cells escaped)."""
    header, rows = table
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell_md(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def table_html(table: Table) -> str:
    """``table`` as an HTML table, cells escaped."""
    header, rows = table
    head = "".join(f"<th>{_html.escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{_html.escape(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
