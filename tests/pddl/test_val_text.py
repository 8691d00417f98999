"""`validate --format val [-v]` prints what VAL's Validate prints, byte for byte, checked against VAL itself."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from support.val_oracle import VALIDATE

from pipeline.validate import main

BW = Path(__file__).resolve().parents[2] / "domains" / "blocksworld"
GOOD = ["(unstack a b)", "(put-down a)", "(unstack b c)", "(stack b a)", "(pick-up c)", "(stack c b)"]
PLANS = {
    "good": GOOD,
    "again": GOOD,
    "goal_unmet": GOOD[:4],  # one goal literal false
    "two_unmet": GOOD[:1],  # two goal literals false
    "bad_step": ["(unstack a b)", "(stack a c)", "(put-down a)"],  # (clear c) false at step 2
    "two_pre": ["(stack b c)"],  # (clear c) and (holding b) false
}
CASES = [["good"], ["bad_step"], ["goal_unmet"], ["two_unmet"], ["two_pre"], ["good", "bad_step", "goal_unmet"]]


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plans")
    for name, steps in PLANS.items():
        (folder / name).write_text("".join(s + "\n" for s in steps))
    return folder


@pytest.mark.parametrize("names", CASES + [["good", "again"]], ids="+".join)
@pytest.mark.parametrize("verbose", [False, True], ids=["plain", "v"])
def test_the_text_is_vals(names, verbose, plan_dir, capsys, monkeypatch):
    domain, problem = str(BW / "domain.pddl"), str(BW / "problems" / "p01.pddl")
    flag = ["-v"] if verbose else []
    monkeypatch.chdir(plan_dir)  # VAL and we name each plan as it was given
    val = subprocess.run([str(VALIDATE), *flag, domain, problem, *names], capture_output=True, text=True, check=False)
    code = main([domain, problem, *names, "--format", "val", *flag])
    assert capsys.readouterr().out == val.stdout
    assert code == (0 if val.returncode == 0 else 1)  # VAL exits with the number of failed plans; we with 1


def test_val_format_takes_plan_files_and_v_needs_it(capsys):
    with pytest.raises(SystemExit) as exc:
        main([f"{BW}/domain.pddl", f"{BW}/problems/p01.pddl", "--jsonl", "x.jsonl", "--format", "val"])
    assert exc.value.code == 2 and "--format val checks plan files" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main([f"{BW}/domain.pddl", f"{BW}/problems/p01.pddl", "p", "-v"])
    assert exc.value.code == 2 and "give --format val" in capsys.readouterr().err
