"""Scoring the answers LLMs write: `python -m pipeline.validate DOMAIN PROBLEM --answers FILE` against PlanBench's
own verdicts, on a sample of its published raw answers (tests/fixtures/planbench, README there), wrapped in <FINAL>.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from support.paths import FIXTURES

from pipeline import validate as validate_tool
from pipeline.cli import run_tool
from pipeline.evaluation.scoring import score
from pipeline.pddl import load_task

PLANBENCH = FIXTURES / "planbench"
# The sample's answers that state the plan twice, first in words ("1. Unstack block C from block D."), then in
# PDDL: the steps in words start with an action name, so the reader keeps them as (failed) steps. PlanBench's
# LLM-based extraction reads the PDDL ones. Three such answers in the full 1,800.
STATED_TWICE = {("blocksworld", 98), ("logistics", 48)}


def planbench_answers():
    """(domain, instance, the <FINAL>-wrapped raw answer, PlanBench's verdict) of the sample."""
    for path in sorted((PLANBENCH / "results").glob("*/*/*.json")):
        domain = path.relative_to(PLANBENCH / "results").parts[0]
        for row in json.loads(path.read_text())["instances"]:
            verdict = row.get("llm_correct", row.get("correct"))
            yield domain, row["instance_id"], f"<FINAL>\n{row['llm_raw_response']}\n</FINAL>", verdict


def files(domain: str, instance: int) -> tuple[str, str]:
    folder = PLANBENCH / "instances" / domain
    return str(folder / "generated_domain.pddl"), str(folder / "generated_basic" / f"instance-{instance}.pddl")


def validate(capsys, *argv):
    code = run_tool(validate_tool.main, [str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, [json.loads(line) for line in out.splitlines()], err


def agreement(tmp_path, capsys, keep=None) -> tuple[set, int, int]:
    """(instances where validate --answers disagrees with PlanBench, the strict reader's agreements, answers)."""
    by_instance: dict[tuple[str, int], list] = {}
    for domain, instance, answer, verdict in planbench_answers():
        if keep is None or (domain, instance) in keep:
            by_instance.setdefault((domain, instance), []).append((answer, verdict))
    differ, strict_agree, n = set(), 0, 0
    for (domain, instance), rows in by_instance.items():
        f = tmp_path / f"{domain}-{instance}.jsonl"
        f.write_text("".join(json.dumps({"id": k, "answer": a}) + "\n" for k, (a, _) in enumerate(rows)))
        code, lenient, err = validate(capsys, *files(domain, instance), "--answers", f)
        assert code == 0 and f"of {len(rows)} answers valid" in err
        _, strict, _ = validate(capsys, *files(domain, instance), "--answers", f, "--extract", "strict")
        for (_, verdict), ours, paper in zip(rows, lenient, strict, strict=True):
            n += 1
            strict_agree += paper["success"] == verdict
            if ours["success"] != verdict:
                differ.add((domain, instance))
    return differ, strict_agree, n


# One answer of each shape: a bare fence, a fence and a (plan ...) wrapper, [QUERY PLAN] markers, o1's "\" line
# ends, a lead-in with parentheses, plus the two stated twice.
SHAPES = {("logistics", 11), ("blocksworld", 155), ("blocksworld", 26), ("logistics", 82), ("logistics", 10)}


def test_answers_of_each_shape_agree_with_planbench_but_for_plans_stated_twice(tmp_path, capsys):
    differ, strict_agree, n = agreement(tmp_path, capsys, SHAPES | STATED_TWICE)
    assert n == 7 and differ == STATED_TWICE
    assert strict_agree == 0  # all valid by PlanBench; the paper's reader fails each at its first line


@pytest.mark.slow
def test_the_whole_sample_agrees_with_planbench_but_for_plans_stated_twice(tmp_path, capsys):
    differ, strict_agree, n = agreement(tmp_path, capsys)
    assert n == 30 and differ == STATED_TWICE
    assert strict_agree < n - 10  # the paper's reader fails the fenced, marked and introduced plans


def test_an_answer_line_says_what_was_skipped(tmp_path, capsys):
    f = tmp_path / "a.jsonl"
    raw = "Here is the plan:\n```\n(LOAD-TRUCK p0 t0 l0-0)\n(DRIVE-TRUCK t0 l0-0 l0-1 c0)\n```\nDone, I think."
    f.write_text(json.dumps({"id": "o1-11", "answer": f"<FINAL>\n{raw}\n</FINAL>"}) + "\n")
    code, (line,), _ = validate(capsys, *files("logistics", 11), "--answers", f)
    assert code == 0
    assert (line["id"], line["line"], line["length"], line["success"]) == ("o1-11", 1, 2, False)
    assert line["valid"] is True and line["first_invalid_step"] is None and "goal" in line["reason"]
    assert [(k["line"], k["why"]) for k in line["skipped"]] == [
        (2, "prose: a line ending with ':'"),
        (3, "code fence"),
        (6, "code fence"),
        (7, "prose: 3 words, the first ('done') no action of the domain"),
    ]


def test_the_verdict_is_evaluates(tmp_path, capsys):
    domain, instance, answer, _ = next(a for a in planbench_answers() if "```" in a[2])
    f = tmp_path / "a.jsonl"
    f.write_text(json.dumps({"answer": answer}) + "\n")
    task = load_task(*files(domain, instance)).strips
    for extract in ("lenient", "strict"):
        _, (line,), _ = validate(capsys, *files(domain, instance), "--answers", f, "--extract", extract)
        s = score(task, answer, None, extract)
        assert (line["success"], line["first_invalid_step"], line["reason"]) == (
            s["success"],
            s["first_invalid_step"],
            s["reason"],
        )
        assert line["skipped"] == s["metrics"].get("skipped", [])
    assert line["skipped"] == [] and line["first_invalid_step"] == 0  # strict: the fence is step 0


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        ('{"id": 1, "answer": "<FINAL>(x)</FINAL>"}\n{"id": 2, "answer": ', "a.jsonl:2: not JSON"),
        ('{"id": 1, "plan": ["(x)"]}\n', "a.jsonl:1: expected an object with an 'answer'"),
        ('\n\n["<FINAL>(x)</FINAL>"]\n', "a.jsonl:3: expected an object with an 'answer'"),
    ],
)
def test_a_malformed_line_is_exit_2_naming_file_and_line_before_any_verdict(tmp_path, capsys, content, expected):
    f = tmp_path / "a.jsonl"
    f.write_text(content)
    code, lines, err = validate(capsys, *files("logistics", 11), "--answers", f)
    assert code == 2 and lines == [] and expected in err and len(err.strip().splitlines()) == 1


def test_answers_mode_excludes_plan_files(tmp_path):
    f = tmp_path / "a.jsonl"
    f.write_text("")
    r = subprocess.run(
        [sys.executable, "-m", "pipeline.validate", *files("logistics", 11), "x.txt", "--answers", str(f)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert r.returncode == 2 and "one of the three" in r.stderr
