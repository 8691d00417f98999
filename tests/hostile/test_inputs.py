"""Input people really have (issue 13): files, standard input, arguments and cache lines as met in practice.

Each bad input is exit 2 with a message naming the file (and line, column) and what was expected, never a
traceback. The tools are run in-process through ``run_tool`` (the same path as ``python -m``) to stay fast.
"""

from __future__ import annotations

import io
import json
import sys

import pytest
from support.paths import BLOCKSWORLD, LOGISTICS

from pipeline import solve as solve_tool
from pipeline import validate as validate_tool
from pipeline.cli import run_tool
from pipeline.errors import InputFileError, PDDLError
from pipeline.outputs import Output, read_output
from pipeline.pddl import domain_task, parse_plan, parse_task, validate_plan_text
from pipeline.pddl.ground import parse_literal
from pipeline.pddl.parse import MAX_INPUT_BYTES, read_text
from pipeline.records import Solution
from pipeline.store import WorkCache
from pipeline.work import Outcome

DOMAIN = BLOCKSWORLD / "domain.pddl"
P01 = BLOCKSWORLD / "problems" / "p01.pddl"
# p01's goal is (and (on c b) (on b a)); this plan reaches it.
P01_PLAN = "(unstack a b)\n(put-down a)\n(unstack b c)\n(stack b a)\n(pick-up c)\n(stack c b)\n"
SOL = Solution("p1", "f", "train", "0-10", 2, "optimal", ["(a)", "(b)"], 2, [["x"], ["y"], ["z"]], "ff", 0.1)


def validate(capsys, *argv):
    code = run_tool(validate_tool.main, [str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


# ---- 1. a byte-order mark -----------------------------------------------------------------------------------


def test_a_plan_and_a_domain_saved_with_a_byte_order_mark_are_read(tmp_path, capsys):
    domain, problem, plan = tmp_path / "domain.pddl", tmp_path / "p01.pddl", tmp_path / "plan.txt"
    domain.write_bytes(b"\xef\xbb\xbf" + DOMAIN.read_bytes())
    problem.write_bytes(b"\xef\xbb\xbf" + P01.read_bytes())
    plan.write_bytes(b"\xef\xbb\xbf" + P01_PLAN.encode())
    code, out, err = validate(capsys, domain, problem, plan)
    assert code == 0, err
    assert json.loads(out)["success"]


def test_a_byte_order_mark_in_text_from_elsewhere_is_ignored():
    steps = parse_plan("\ufeff(unstack a b)\n")
    assert [(s.name, s.args, s.error) for s in steps] == [("unstack", ("a", "b"), None)]
    task = parse_task("\ufeff" + DOMAIN.read_text(), "\ufeff" + P01.read_text())
    assert task.strips.goal_pos


# ---- 2. several actions on one line --------------------------------------------------------------------------


@pytest.mark.parametrize("strict", [False, True])
def test_a_one_line_plan_is_read_step_by_step(strict):
    task = parse_task(DOMAIN.read_text(), P01.read_text()).strips
    one_line = P01_PLAN.replace("\n", "")
    verdict = validate_plan_text(task, one_line, strict=strict)
    assert verdict.success and verdict.plan_length == 6
    assert [s.index for s in parse_plan("(a x) (b y)\n(c)", strict=strict)] == [0, 1, 2]


def test_actions_mixed_with_other_text_on_one_line_say_why_they_are_not_read():
    (step,) = parse_plan("1. (unstack a b)(put-down a)")
    assert step.name is None and "2 actions mixed with other text" in step.error


# ---- 3. a file without end -----------------------------------------------------------------------------------


def test_dev_zero_is_refused_at_the_size_cap():
    with pytest.raises(InputFileError, match=r"/dev/zero: more than 64 MiB, expected a PDDL or plan file"):
        read_text("/dev/zero")


def test_validate_of_dev_zero_exits_2_and_says_so(capsys):
    code, _, err = validate(capsys, "/dev/zero", P01, "-")
    assert code == 2 and "/dev/zero: more than" in err


def test_standard_input_is_capped_too(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"(a)\n" * (MAX_INPUT_BYTES // 4 + 1))))
    code, _, err = validate(capsys, DOMAIN, P01, "-")
    assert code == 2 and "standard input: more than 64 MiB" in err


# ---- 4. parse messages in words ----------------------------------------------------------------------------

BW, BW_P = DOMAIN.read_text(), P01.read_text()
LOG, LOG_P = (LOGISTICS / "domain.pddl").read_text(), (LOGISTICS / "problems" / "problem.pddl").read_text()

PARSE_CASES = {
    "undeclared type in a problem": (
        LOG,
        LOG_P.replace("tru1 tru2 - truck", "tru1 tru2 - mug"),
        "prob.pddl:7:25: type mug is not declared in the domain's :types",
    ),
    "undeclared type in a domain": (
        LOG.replace("?truck - truck ?loc", "?truck - mug ?loc", 1),
        LOG_P,
        "dom.pddl:12:33: type mug is not declared in the domain's :types",
    ),
    "undeclared object": (
        BW,
        BW_P.replace("(on b a))", "(on b nowhere))"),
        "prob.pddl:6:30: object nowhere is not declared (not in the problem's :objects nor the domain's :constants)",
    ),
    "wrong arity in a problem": (
        BW,
        BW_P.replace("(on b a))", "(on b a c))"),
        "prob.pddl:6:24: predicate on takes 2 argument(s), got 3",
    ),
    "wrong arity in a domain": (
        BW.replace("(and (clear ?y) (holding ?x))", "(and (clear ?y ?x) (holding ?x))"),
        BW_P,
        "dom.pddl:18:24: predicate clear takes 1 argument(s), got 2",
    ),
    "undeclared predicate": (
        BW,
        BW_P.replace("(on b a))", "(onn b a))"),
        "prob.pddl:6:24: cannot read (onn b a): an undeclared predicate or a malformed expression",
    ),
    "unicode object name": (
        BW,
        BW_P.replace("a b c)", "a b c café)").replace("(on b a))", "(on b café))"),
        "prob.pddl:4:19: name 'café' holds the non-ASCII character 'é': PDDL names are ASCII letters",
    ),
}


@pytest.mark.parametrize("case", list(PARSE_CASES))
def test_parse_errors_say_what_is_wrong_with_file_line_and_column(case):
    domain, problem, expected = PARSE_CASES[case]
    with pytest.raises(PDDLError) as err:
        parse_task(domain, problem, "dom.pddl", "prob.pddl")
    message = str(err.value)
    assert message.startswith(expected)
    assert "Error from" not in message and " From" not in message and "\n" not in message


# ---- 5. invalid UTF-8 on standard input ----------------------------------------------------------------------


def test_invalid_utf8_on_standard_input_exits_2_as_for_a_file(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"\xff\xfe(unstack a b)\n")))
    code, _, err = validate(capsys, DOMAIN, P01, "-")
    assert code == 2 and "standard input: not UTF-8 text" in err


# ---- 6. solve's limits ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("option", "value", "expected"),
    [
        ("--timeout", "nan", "finite, positive number of seconds"),
        ("--timeout", "inf", "finite, positive number of seconds"),
        ("--timeout", "-1", "finite, positive number of seconds"),
        ("--timeout", "soon", "expected a number of seconds"),
        ("--memory", "1", "at least 64 MB"),
        ("--memory", "-5", "at least 64 MB"),
        ("--memory", "lots", "whole number of MB"),
    ],
)
def test_solve_refuses_limits_it_cannot_use(capsys, option, value, expected):
    with pytest.raises(SystemExit) as exit_:
        solve_tool.main([str(DOMAIN), str(P01), option, value])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and f"argument {option}: " in err and expected in err and "Traceback" not in err


# ---- 7. deep nesting -----------------------------------------------------------------------------------------


def nested(atom: str, head: str, depth: int) -> str:
    return f"({head} " * depth + atom + ")" * depth


def test_a_goal_nested_60_ands_deep_is_read():
    goal = nested("(on c b) (on b a)", "and", 60)
    task = parse_task(BW, BW_P.replace("(:goal (and (on c b) (on b a)))", f"(:goal {goal})")).strips
    assert sorted(task.goal_pos) == [("on", ("b", "a")), ("on", ("c", "b"))]


def test_a_precondition_nested_60_ands_deep_is_read():
    deep = BW.replace("(and (clear ?y) (holding ?x))", nested("(clear ?y) (holding ?x)", "and", 60))
    task = parse_task(deep, BW_P).strips
    assert {a.predicate for a in task.schemas["stack"].pre_pos} == {"clear", "holding"}


def test_nesting_too_deep_to_read_is_a_clear_error():
    goal = nested("(on c b)", "not", 300)
    with pytest.raises(PDDLError, match=r"^prob\.pddl:6:\d+: expressions nested too deeply to read"):
        parse_task(BW, BW_P.replace("(:goal (and (on c b) (on b a)))", f"(:goal {goal})"), "d.pddl", "prob.pddl")


# ---- 8. JSON lines of the wrong shape --------------------------------------------------------------------------

GOOD_ENTRY = json.dumps({"key": "k1", **Outcome.keep(SOL).to_json()})


@pytest.mark.parametrize(
    "line",
    [
        '{"foo": 1}',
        "[1, 2]",
        '"k1"',
        '{"key": "k2", "records": 5, "rejections": []}',
        '{"key": "k2", "records": [{"problem_id": "p"}], "rejections": []}',
        '{"key": "k2", "records": [{"type": "NoSuchRecord"}], "rejections": []}',
        '{"key": "k2", "records": [{"type": "Solution", "problem_id": "p"}], "rejections": []}',
        '{"key": "k2", "records": [], "rejections": [{"reason": "no-such-reason", "detail": "x"}]}',
        # a field of the wrong type (issue 30: passed, and make_cot ended in exit 3)
        json.dumps({"key": "k2", **Outcome.keep(SOL).to_json()}).replace('["(a)", "(b)"]', "5"),
    ],
)
def test_a_cache_line_of_the_wrong_shape_names_cache_jsonl_and_its_line(tmp_path, line):
    (tmp_path / "cache.jsonl").write_text(GOOD_ENTRY + "\n\n" + line + "\n")
    with pytest.raises(InputFileError, match=r"cache\.jsonl:3: ") as err:
        cache = WorkCache(tmp_path)
        assert cache.get("k1").records == [SOL]  # the good line is still read
        cache.get("k2")
    assert "Traceback" not in str(err.value)


@pytest.mark.parametrize(
    ("line", "expected"),
    [
        ('{"foo": 1}', "unknown field(s) foo"),
        ("[1, 2]", "expected a JSON object"),
        (json.dumps({k: v for k, v in SOL.to_json().items() if k != "plan"}), "missing field(s) plan"),
        (json.dumps({**SOL.to_json(), "plan": 5}), "a Solution record: plan=5: expected list[str]"),
        (json.dumps({**SOL.to_json(), "states": [["x"], [7]]}), "states=[['x'], [7]]: expected list[list[str]]"),
        (json.dumps({**SOL.to_json(), "length": True, "same_as": 1}), "length=True: expected int; same_as=1: expected"),
    ],
)
def test_an_upstream_line_of_the_wrong_shape_names_its_file_and_line(tmp_path, line, expected):
    path = tmp_path / "solutions.jsonl"
    path.write_text(json.dumps(SOL.to_json()) + "\n" + line + "\n")
    with pytest.raises(InputFileError, match=r"solutions\.jsonl:2: ") as err:
        read_output(path, Output("solutions", "solutions.jsonl", Solution))
    assert expected in str(err.value)


@pytest.mark.parametrize(
    ("literal", "expected"),
    [
        ("(on b a c)", "goal atom (on b a c): predicate on takes 2 argument(s), got 3"),
        ("(not (on b))", "goal atom (on b): predicate on takes 2 argument(s), got 1"),
        ("(onn b a)", "goal atom (onn b a): predicate onn is not declared in the domain"),
        ("(on b nowhere)", "goal atom (on b nowhere): object(s) nowhere not declared"),
        ("on b a", "expected a literal '(predicate arg ...)' or '(not (predicate arg ...))', got 'on b a'"),
        ("(on (b) a)", "expected a literal"),
        (5, "expected a literal"),
    ],
)
def test_a_problem_goal_atom_the_domain_cannot_hold_is_a_clear_error(literal, expected):
    dom = domain_task(BW)
    with pytest.raises(InputFileError) as err:
        positive, atom = parse_literal(literal)
        dom.instance({"a": "object", "b": "object"}, [], [atom] if positive else [], [] if positive else [atom])
    assert str(err.value) == expected or str(err.value).startswith(expected)


def test_a_key_error_that_is_not_about_a_type_is_not_called_one():
    from pipeline.pddl.parse import _translate_up_error

    message = str(_translate_up_error(KeyError("b"), "prob.pddl", BW_P))
    assert message.startswith("prob.pddl:") and "type" not in message


def test_a_goal_nested_500_ands_deep_is_solved_not_a_planner_recursion_dump():
    # The reader flattens nested ands (associative); Fast Downward's translator recursed on them (issue 30).
    import re

    from pipeline.pddl import parse_task
    from pipeline.planners import solve

    domain = (BLOCKSWORLD / "domain.pddl").read_text()
    problem = (BLOCKSWORLD / "problems" / "p01.pddl").read_text()
    goal = re.search(r"\(:goal\s*(\(.*\))\s*\)\s*\)\s*$", problem, re.S)
    deep = problem[: goal.start(1)] + "(and " * 500 + goal.group(1) + ")" * 500 + problem[goal.end(1) :]
    result = solve(parse_task(domain, deep), mode="lama-first", timeout=60)
    assert result.status.found and result.plan == solve(parse_task(domain, problem), mode="lama-first").plan


@pytest.mark.parametrize("field, value", [("problem_file", "../../../etc/hostname"), ("domain_file", "/etc/hostname")])
def test_a_record_path_outside_its_run_is_refused_naming_it(tmp_path, field, value):
    # problems.jsonl is the run's own; a path that leaves its pddl folder was read and its first bytes shown in
    # rejected.jsonl (issue 30).
    from support.bw_problems import bw_classic_problems

    from pipeline.errors import InputFileError
    from pipeline.problems import problem_task

    problem = bw_classic_problems(tmp_path, sizes=(3,))[0]
    with pytest.raises(InputFileError) as err:
        problem_task(problem.replace(id="p-out", **{field: value}), tmp_path)
    assert f"{field} {value!r} is outside {tmp_path}" in str(err.value)
    assert problem_task(problem, tmp_path).strips  # the record's own paths still read
