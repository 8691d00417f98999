"""One self-contained HTML page with the report's content: the images inlined as base64 data URIs.

It renders the same blocks as report.md, so the page can be mailed or
opened anywhere without the PNG files beside it.
"""

from __future__ import annotations

import base64
from html import escape
from pathlib import Path

from pipeline.report.document import Block, GroupLabel, Heading, Image, Table, Text

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2rem auto; max-width: 72rem;
       padding: 0 1rem; color: #222; }
table { border-collapse: collapse; margin: 0.5rem 0 0.3rem; font-size: 0.9rem; }
th, td { border: 1px solid #ccc; padding: 0.25rem 0.6rem; text-align: right; }
th:first-child, td:first-child { text-align: left; }
th { background: #f3f3f3; }
tr.group th { background: #fff6d9; font-style: italic; text-align: left; }
p.note { font-size: 0.85rem; color: #555; font-style: italic; }
img { max-width: 100%; height: auto; border: 1px solid #eee; }
"""


def _table(table: Table) -> str:
    out = ["<table>", "<thead>"]
    if table.groups:
        cells = "".join(f'<th colspan="{span}">{escape(label)}</th>' for label, span in table.groups)
        out.append(f"<tr>{cells}</tr>")
    out.append("<tr>" + "".join(f"<th>{escape(h)}</th>" for h in table.header) + "</tr>")
    out += ["</thead>", "<tbody>"]
    for row in table.rows:
        if isinstance(row, GroupLabel):
            out.append(f'<tr class="group"><th colspan="{len(table.header)}">{escape(row.text)}</th></tr>')
        else:
            out.append("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in row.cells) + "</tr>")
    out += ["</tbody>", "</table>"]
    if table.note:
        out.append(f'<p class="note">{escape(table.note)}</p>')
    return "\n".join(out)


def _image(image: Image, folder: Path) -> str:
    data = base64.b64encode((folder / image.file).read_bytes()).decode("ascii")
    return f'<figure><img alt="{escape(image.alt)}" src="data:image/png;base64,{data}"></figure>'


def to_html(blocks: list[Block], folder: Path, title: str) -> str:
    """The page; image files are read from ``folder`` (the report folder) and inlined."""
    body = []
    for block in blocks:
        if isinstance(block, Heading):
            level = min(max(block.level, 1), 6)
            body.append(f"<h{level}>{escape(block.text)}</h{level}>")
        elif isinstance(block, Text):
            body.append(f"<p>{escape(block.text)}</p>")
        elif isinstance(block, Table):
            body.append(_table(block))
        elif isinstance(block, Image):
            body.append(_image(block, folder))
        else:
            raise TypeError(f"unknown report block {block!r}")
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{escape(title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
        + "\n".join(body)
        + "\n</body>\n</html>\n"
    )
