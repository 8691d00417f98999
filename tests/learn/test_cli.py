"""python -m pipeline.learn: learn, quality, and family demos read from demos.jsonl."""

from __future__ import annotations

import json
import shutil

from support.paths import BW_HARD

from pipeline.learn import family_demos, write_demos
from pipeline.learn.__main__ import main
from pipeline.learn.sam import family_problems
from pipeline.pddl import domain_task


def test_learn_then_quality(tmp_path, capsys):
    out = tmp_path / "learned.pddl"
    demos = tmp_path / "demos.jsonl"
    argv = [
        "learn",
        "bw_hard",
        "--demos",
        "6",
        "--sizes",
        "3",
        "4",
        "--demo-mode",
        "bw-optimal",
        "--out",
        str(out),
        "--save-demos",
        str(demos),
    ]
    assert main(argv) == 0
    assert set(domain_task(out.read_text()).schemas) <= {"pick-up", "put-down", "stack", "unstack"}
    assert len(demos.read_text().splitlines()) == 6
    capsys.readouterr()
    problems = family_problems("bw_hard", 3, seed=5, sizes=(3, 4))
    files = []
    for i, text in enumerate(problems):
        files.append(tmp_path / f"p{i}.pddl")
        files[-1].write_text(text)
    argv = ["quality", str(out), str(BW_HARD / "domain.pddl"), *map(str, files), "--reference-mode", "bw-optimal"]
    assert main(argv) == 0
    q = json.loads(capsys.readouterr().out)
    assert q["problems"] == 3 and q["soundness"] in (1.0, None)


def test_bad_input_exits_2(tmp_path, capsys):
    assert main(["learn", str(tmp_path / "nowhere")]) == 2
    assert "error:" in capsys.readouterr().err
    assert main(["quality", str(BW_HARD / "domain.pddl"), str(BW_HARD / "domain.pddl")]) == 2
    assert "no problems" in capsys.readouterr().err


def test_family_demos_prefers_demos_jsonl(tmp_path, bw_demos):
    folder = tmp_path / "my_bw"
    shutil.copytree(BW_HARD, folder)
    write_demos(folder / "demos.jsonl", bw_demos[:2])
    got = family_demos(str(folder), n=10)
    assert [d.actions for d in got] == [d.actions for d in bw_demos[:2]]
