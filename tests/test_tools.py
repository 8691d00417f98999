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
        input=stdin, capture_output=True, text=True, check=False, timeout=120,
    )  # fmt: skip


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
    p.write_text("(define (problem u) (:domain blocksworld) (:objects a b) (:init (on-table a) (on-table b) "
                 "(clear a) (clear b) (arm-empty)) (:goal (and (on a b) (on b a))))")
    r = tool("solve", DOMAIN, p)
    assert r.returncode == 1 and "unsolvable" in r.stderr


@pytest.mark.parametrize("name", ["solve", "validate"])
def test_malformed_pddl_is_file_line_col_and_exit_2(tmp_path, name):
    bad = tmp_path / "domain.pddl"
    bad.write_text((BLOCKSWORLD / "domain.pddl").read_text().replace("(holding ?x)\n    :effect", "(holding ?x\n    :effect"))
    args = [bad, P03] + (["/dev/null"] if name == "validate" else [])
    r = tool(name, *args)
    assert r.returncode == 2
    assert r.stderr.startswith(f"error: {bad}:16:")
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("name", ["solve", "validate"])
def test_unsupported_requirement_exit_2(name):
    dom = FIXTURES / "unsupported" / "conditional.pddl"
    args = [dom, P03] + (["/dev/null"] if name == "validate" else [])
    r = tool(name, *args)
    assert r.returncode == 2 and ":conditional-effects" in r.stderr and "Traceback" not in r.stderr


def test_missing_plan_file_exit_2(tmp_path):
    r = tool("validate", DOMAIN, P03, tmp_path / "nope.txt")
    assert r.returncode == 2 and "no such file" in r.stderr


@pytest.mark.parametrize("name", ["logistics_typed", "gripper_upper", "keys_neg"])
def test_tools_on_other_domains(name):
    dom, prob = fixture_pair(name)
    solved = tool("solve", dom, prob)
    assert solved.returncode == 0
    assert tool("validate", dom, prob, "-", stdin=solved.stdout).returncode == 0
