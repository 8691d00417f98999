"""docs/adding-a-stage.md, followed: its module written out as the page gives it and run by the real command line.

The page's config is `+count.*` overrides, so its three files are the module, those overrides and this test.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

from support.paths import REPO

GUIDE = REPO / "docs" / "adding-a-stage.md"


def guide_blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", GUIDE.read_text(), flags=re.S)


def test_the_guides_stages_run_as_a_plugin_and_stage_all_derives_their_order(tmp_path):
    (tmp_path / "my_stages.py").write_text(guide_blocks("python")[0])
    [command] = [c for c in guide_blocks("bash") if "stage=all" in c]
    args = command.split()[3:]  # after `python -m pipeline`
    r = subprocess.run(
        [sys.executable, "-m", "pipeline", *args, f"outputs_dir={tmp_path / 'out'}", "run=demo", "workers=1"],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(tmp_path)},
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    run = tmp_path / "out" / "demo"
    assert json.loads((run / "sum_squares" / "total.json").read_text()) == {"sum": 0 + 4 + 16}  # 0, 2, 4 squared
    assert r.stderr.index("stage count: run") < r.stderr.index("stage sum_squares: run")  # count first: it is needed
    manifest = json.loads((run / "sum_squares" / "manifest.json").read_text())
    assert set(manifest["upstream"]) == {"count"} and manifest["summary"] == {"squares": 3}
