"""report.html: self-contained, with the same tables and pictures as report.md."""

from __future__ import annotations

import base64
import re
from html.parser import HTMLParser

from report import md
from report.helpers import make_report


class _Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.srcs, self.hrefs, self.cells, self.scripts = [], [], [], 0
        self._in_td = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.srcs.append(a.get("src", ""))
        if tag in ("link", "a") and a.get("href"):
            self.hrefs.append(a["href"])
        if tag == "script":
            self.scripts += 1
        self._in_td = tag == "td"

    def handle_data(self, data):
        if self._in_td:
            self.cells.append(data)

    def handle_endtag(self, tag):
        self._in_td = False


def test_html_is_self_contained_and_matches_markdown(tmp_path):
    folder = make_report(tmp_path)
    page = (folder / "report.html").read_text()
    parser = _Collect()
    parser.feed(page)
    assert len(parser.srcs) == 3 and not parser.hrefs and not parser.scripts
    for src in parser.srcs:
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1])[:4] == b"\x89PNG"
    # every Markdown table cell appears as an HTML cell, in the same order
    md_cells = [c for rows in md.tables((folder / "report.md").read_text()).values() for r in rows for c in r.values()]
    md_cells = [c for c in md_cells if c and not c.startswith("*")]  # group labels are <th> in HTML
    assert [c for c in parser.cells] == md_cells
    assert re.search(r"<th colspan=\"\d+\">seen</th>", page)  # real spanning seen/unseen header


def test_html_escapes_model_names(tmp_path):
    models = {"<b>x</b> | y": ("endpoint", "plain")}
    folder = make_report(tmp_path, models=models, plots=False)
    page = (folder / "report.html").read_text()
    assert "<b>x</b>" not in page and "&lt;b&gt;x&lt;/b&gt; | y" in page
    assert "&lt;b&gt;x&lt;/b&gt; \\| y" not in page
    assert "<b>x</b> \\| y" in (folder / "report.md").read_text()  # Markdown escapes the pipe instead
