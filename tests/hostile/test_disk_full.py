"""A full disk (ENOSPC) is one line naming the file, exit 2, and nothing finished lost (issue 30), not an exit 3
traceback."""

from __future__ import annotations

import os
import subprocess
import sys

from support.paths import REPO

COUNT = ["plugins=[support.stages]", "+count.n=4", "+count.power=2", "run=demo"]


def test_a_full_disk_is_one_line_and_keeps_what_was_finished(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(REPO / "tests")}

    def pipeline(*args, **extra_env):
        return subprocess.run(
            [sys.executable, "-m", "pipeline", f"outputs_dir={tmp_path}", *COUNT, *args],
            cwd=REPO,
            env={**env, **extra_env},
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )

    assert pipeline("stage=count").returncode == 0
    squares = (tmp_path / "demo" / "count" / "squares.jsonl").read_text()
    r = pipeline("stage=after_count", AFTER_COUNT_DISK_FULL="1")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    summary = tmp_path / "demo" / "after_count" / "summary.json"
    assert f"error: no space left on the device writing {summary}: finished records are kept" in r.stderr
    assert (tmp_path / "demo" / "count" / "squares.jsonl").read_text() == squares
    assert not (tmp_path / "demo" / "after_count" / "manifest.json").exists()
