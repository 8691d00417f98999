"""Read report.md's tables back (for tests): {heading: [{column: cell}]}."""

from __future__ import annotations


def tables(text: str) -> dict[str, list[dict[str, str]]]:
    out: dict[str, list[dict[str, str]]] = {}
    heading, header = None, None
    for line in text.splitlines():
        if line.startswith("#"):
            heading, header = line.lstrip("#").strip(), None
        elif line.startswith("|") and heading is not None:
            cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
            if header is None:
                header = cells
            elif set(line) <= set("|- "):
                continue
            else:
                out.setdefault(heading, []).append(dict(zip(header, cells, strict=False)))
        else:
            header = None if not line.startswith("|") else header
    return out


def row(text: str, heading: str, model: str) -> dict[str, str]:
    rows = [r for r in tables(text)[heading] if r.get("model") == model]
    assert len(rows) == 1, (heading, model, rows)
    return rows[0]
