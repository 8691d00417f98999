"""The template CoT reads a schema's literal lists: a task beyond STRIPS is a rejected record, not a crash."""

from __future__ import annotations

import random
from pathlib import Path
from types import SimpleNamespace

from support.bw_problems import bw_classic_problems, solution_of

import pipeline.kinds.pddl.cot as pddl_cot
from pipeline.kinds import kind
from pipeline.pddl import load_task
from pipeline.records import Reason

MIX = Path(__file__).resolve().parents[2] / "fixtures" / "adl" / "mix"


def test_template_cot_rejects_an_adl_task_with_what_it_uses(tmp_path, monkeypatch):
    (p,) = bw_classic_problems(tmp_path, sizes=(4,))[:1]
    adl = load_task(MIX / "domain.pddl", MIX / "problem.pddl").strips
    monkeypatch.setattr(pddl_cot, "problem_task", lambda problem, files: SimpleNamespace(strips=adl))
    plan = ["(move a b)", "(move b home)", "(seal c)"]
    got = kind("pddl").cot_answer(
        p,
        tmp_path,
        solution_of(p, plan=plan),
        "template",
        {"template": {"alternatives": 1, "backtrack": 0.0}},
        random.Random(0),
    )
    assert got.text is None
    assert got.rejection.reason == Reason.OTHER
    assert "conditional effects" in got.rejection.detail and "derived predicates" in got.rejection.detail
