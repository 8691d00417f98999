"""python -m pipeline.validate / pipeline.solve as a user runs them."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from support.paths import BLOCKSWORLD, FIXTURES, fixture_pair

DOMAIN = str(BLOCKSWORLD / "domain.pddl")
P03 = str(BLOCKSWORLD / "problems" / "p03.pddl")


def tool(name, *args, stdin=None):
    return subprocess.run(
        [sys.executable, "-m", f"pipeline.{name}", *map(str, args)],
        input=stdin,
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )


def test_solve_then_validate_round_trip(tmp_path):
    solved = tool("solve", DOMAIN, P03)
    assert solved.returncode == 0, solved.stderr
    lines = solved.stdout.splitlines()
    assert lines and all(ln.startswith("(") and ln.endswith(")") for ln in lines)
    checked = tool("validate", DOMAIN, P03, "-", stdin=solved.stdout)
    assert checked.returncode == 0
    verdict = json.loads(checked.stdout)
    assert verdict["success"] and verdict["first_invalid_step"] is None
    for key in ("valid", "goal_reached", "reason", "final_state", "goal_fraction", "progress_score"):
        assert key in verdict


def test_solve_json(tmp_path):
    r = tool("solve", DOMAIN, P03, "--mode", "optimal", "--json", "--timeout", "30")
    out = json.loads(r.stdout)
    assert r.returncode == 0 and out["status"] == "solved" and out["length"] == 12 == len(out["plan"])
    assert out["optimal"] and "expanded" in out["stats"] and out["seconds"] > 0


def test_validate_invalid_plan_exits_1(tmp_path):
    plan = tmp_path / "plan.txt"
    plan.write_text("1. unstack(d, c)\n2. pick-up a\n")
    r = tool("validate", DOMAIN, P03, plan)
    v = json.loads(r.stdout)
    assert r.returncode == 1 and v["first_invalid_step"] == 1 and "(arm-empty)" in v["unmet_preconditions"]


def test_validate_strict(tmp_path):
    plan = tmp_path / "plan.txt"
    plan.write_text("(unstack d c)\nput-down d\n")
    assert json.loads(tool("validate", DOMAIN, P03, plan).stdout)["steps_applied"] == 2
    strict = json.loads(tool("validate", DOMAIN, P03, plan, "--strict").stdout)
    assert strict["first_invalid_step"] == 1 and "expected a PDDL action line" in strict["reason"]


def test_solve_unsolvable_exits_1(tmp_path):
    p = tmp_path / "u.pddl"
    p.write_text(
        "(define (problem u) (:domain blocksworld) (:objects a b) (:init (on-table a) (on-table b) "
        "(clear a) (clear b) (arm-empty)) (:goal (and (on a b) (on b a))))"
    )
    r = tool("solve", DOMAIN, p)
    assert r.returncode == 1 and "unsolvable" in r.stderr


@pytest.mark.parametrize("name", ["solve", "validate"])
def test_malformed_pddl_is_file_line_col_and_exit_2(tmp_path, name):
    bad = tmp_path / "domain.pddl"
    bad.write_text(
        (BLOCKSWORLD / "domain.pddl").read_text().replace("(holding ?x)\n    :effect", "(holding ?x\n    :effect")
    )
    args = [bad, P03] + (["/dev/null"] if name == "validate" else [])
    r = tool(name, *args)
    assert r.returncode == 2
    assert r.stderr.startswith(f"error: {bad}:16:")
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("name", ["solve", "validate"])
def test_unsupported_requirement_exit_2(name):
    dom = FIXTURES / "unsupported" / "numeric.pddl"
    args = [dom, P03] + (["/dev/null"] if name == "validate" else [])
    r = tool(name, *args)
    assert r.returncode == 2 and ":numeric-fluents" in r.stderr and "Traceback" not in r.stderr


def test_missing_plan_file_exit_2(tmp_path):
    r = tool("validate", DOMAIN, P03, tmp_path / "nope.txt")
    assert r.returncode == 2 and "no such file" in r.stderr


@pytest.mark.parametrize("name", ["logistics_typed", "gripper_upper", "keys_neg"])
def test_tools_on_other_domains(name):
    dom, prob = fixture_pair(name)
    solved = tool("solve", dom, prob)
    assert solved.returncode == 0
    assert tool("validate", dom, prob, "-", stdin=solved.stdout).returncode == 0


# ---- batch validation -----------------------------------------------------------------------------


def _p03_plan(tmp_path):
    plan = tool("solve", DOMAIN, P03).stdout.splitlines()
    assert plan
    return plan


def test_validate_several_plan_files_prints_one_verdict_a_line(tmp_path):
    plan = _p03_plan(tmp_path)
    good, short = tmp_path / "good.txt", tmp_path / "short.txt"
    good.write_text("\n".join(plan))
    short.write_text("\n".join(plan[:-1]))
    r = tool("validate", DOMAIN, P03, good, short)
    assert r.returncode == 1  # one of them does not reach the goal
    lines = [json.loads(line) for line in r.stdout.splitlines()]
    assert [(v["plan_file"], v["success"]) for v in lines] == [(str(good), True), (str(short), False)]
    assert "1 of 2 plans" in r.stderr
    assert tool("validate", DOMAIN, P03, good, good).returncode == 0


def test_validate_jsonl_keeps_order_and_ids(tmp_path):
    plan = _p03_plan(tmp_path)
    rows = [{"id": "a", "plan": plan}, {"plan": "\n".join(plan[:1])}, {"id": 3, "plan": ["(fly a b)"]}]
    r = tool("validate", DOMAIN, P03, "--jsonl", "-", stdin="\n".join(map(json.dumps, rows)) + "\n\n")
    out = [json.loads(line) for line in r.stdout.splitlines()]
    assert [(v.get("id"), v["line"], v["success"], v["valid"]) for v in out] == [
        ("a", 1, True, True),
        (None, 2, False, True),
        (3, 3, False, False),
    ]
    assert r.returncode == 1


@pytest.mark.parametrize("line", ['{"plan": 3}', "[1, 2]", "not json", '{"id": 1}', '{"plan": ["(a)", 4]}'])
def test_validate_jsonl_bad_line_is_exit_2_naming_the_line_before_any_verdict(tmp_path, line):
    plan = _p03_plan(tmp_path)
    f = tmp_path / "plans.jsonl"
    f.write_text(json.dumps({"plan": plan}) + "\n" + line + "\n")
    r = tool("validate", DOMAIN, P03, "--jsonl", f)
    assert r.returncode == 2
    assert f"{f}:2:" in r.stderr and "Traceback" not in r.stderr
    assert r.stdout == ""  # nothing half printed


def test_validate_needs_plans_or_jsonl_not_both(tmp_path):
    assert tool("validate", DOMAIN, P03).returncode == 2
    f = tmp_path / "p.jsonl"
    f.write_text("")
    assert tool("validate", DOMAIN, P03, "x.txt", "--jsonl", f).returncode == 2
    assert "once" in tool("validate", DOMAIN, P03, "-", "-").stderr


# ---- what the tools import, and a problem for another domain -------------------------------------


def test_validate_and_solve_do_not_import_the_planning_engines(tmp_path):
    """unified_planning.engines (ConfigSpace, scipy) is over a second of start-up the tools do not need."""
    plan = tmp_path / "plan.txt"
    plan.write_text("\n".join(_p03_plan(tmp_path)))
    code = (
        "import sys\n"
        "from pipeline.validate import main as validate\n"
        "from pipeline.solve import main as solve\n"
        f"assert validate([{DOMAIN!r}, {P03!r}, {str(plan)!r}]) == 0\n"
        f"assert solve([{DOMAIN!r}, {P03!r}, '--mode', 'ff']) == 0\n"
        "heavy = sorted(m for m in ('unified_planning.engines', 'ConfigSpace', 'scipy') if m in sys.modules)\n"
        "print('heavy:', heavy, file=sys.stderr)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    assert r.returncode == 0, r.stderr
    assert "heavy: []" in r.stderr


def test_the_lazy_environment_still_gives_engines_when_asked(tmp_path):
    """A parsed problem can still be handed to a unified-planning engine (the factory is made on first use)."""
    from unified_planning.engines import ValidationResultStatus
    from unified_planning.environment import Environment
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import PlanValidator

    from pipeline.pddl import load_task
    from pipeline.pddl.up_env import LazyFactoryEnvironment

    # Every field the library's own environment has, ours has (a new field in a later unified-planning
    # would otherwise be an AttributeError deep inside it).
    assert set(vars(Environment())) <= set(vars(LazyFactoryEnvironment())) | {"_factory"}
    problem = load_task(DOMAIN, P03).problem
    plan = _p03_plan(tmp_path)
    with PlanValidator(problem_kind=problem.kind) as validator:
        good = validator.validate(problem, PDDLReader().parse_plan_string(problem, "\n".join(plan)))
        bad = validator.validate(problem, PDDLReader().parse_plan_string(problem, "\n".join(plan[1:])))
    assert (good.status, bad.status) == (ValidationResultStatus.VALID, ValidationResultStatus.INVALID)


def test_a_problem_for_another_domain_is_a_warning(tmp_path):
    other = tmp_path / "other.pddl"
    text = (BLOCKSWORLD / "problems" / "p03.pddl").read_text()
    assert "(:domain blocksworld)" in text
    other.write_text(text.replace("(:domain blocksworld)", "(:domain logistics)"))
    plan = tmp_path / "plan.txt"
    plan.write_text("\n".join(_p03_plan(tmp_path)))
    r = tool("validate", DOMAIN, other, plan)
    assert r.returncode == 0
    assert f"warning: {other} names domain 'logistics', but {DOMAIN} defines 'blocksworld'" in r.stderr
    assert "warning" not in tool("validate", DOMAIN, P03, plan).stderr
