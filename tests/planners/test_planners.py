from __future__ import annotations

import importlib.util
import os
import sys
import time

import psutil
import pytest
from support.paths import BLOCKSWORLD, fixture_pair

from pipeline.generators.blocksworld import random_problem
from pipeline.pddl import load_task, parse_task, validate_actions
from pipeline.planners import MODES, SolveStatus, fast_downward, solve
from pipeline.planners.procgroup import run_in_group

BW_DOMAIN = (BLOCKSWORLD / "domain.pddl").read_text()


@pytest.fixture(scope="module")
def p03():
    return load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl")


GENERAL_MODES = [m for m in MODES if m != "bw-optimal"]  # bw-optimal has tests of its own


@pytest.mark.parametrize("mode", GENERAL_MODES)
def test_every_mode_solves_and_traces(p03, mode):
    r = solve(p03, mode=mode, timeout=30)
    assert r.status is SolveStatus.SOLVED, r.message
    assert validate_actions(p03.strips, r.plan).success
    assert len(r.states) == len(r.plan) + 1
    assert r.states[0] == p03.strips.state_strings(p03.strips.init)
    assert r.optimal == MODES[mode].optimal
    if r.optimal:
        assert r.length == 12


@pytest.mark.parametrize("name", ["logistics_typed", "gripper_upper", "keys_neg"])
@pytest.mark.parametrize("mode", ["ff", "optimal"])
def test_fast_downward_on_other_domains(name, mode):
    task = load_task(*fixture_pair(name))
    r = solve(task, mode=mode, timeout=30)
    assert r.status is SolveStatus.SOLVED and validate_actions(task.strips, r.plan).success


def test_optimal_lengths_agree_between_planners():
    for seed in range(3):
        task = parse_task(BW_DOMAIN, random_problem(6, seed))
        fd = solve(task, "optimal", timeout=30)
        py = solve(task, "pyperplan-optimal", timeout=60)
        assert fd.length == py.length, seed


def test_unsolvable_is_reported():
    problem = (
        "(define (problem u) (:domain blocksworld) (:objects a b) "
        "(:init (on-table a) (on-table b) (clear a) (clear b) (arm-empty)) (:goal (and (on a b) (on b a))))"
    )
    task = parse_task(BW_DOMAIN, problem)
    for mode in ("ff", "optimal", "pyperplan"):
        r = solve(task, mode=mode, timeout=30)
        assert r.status is SolveStatus.UNSOLVABLE, (mode, r.status, r.message)
        assert r.plan == [] and r.length is None


def test_pyperplan_refuses_what_it_cannot_read_without_crashing():
    task = load_task(*fixture_pair("keys_neg"))  # negative preconditions: beyond pyperplan
    r = solve(task, mode="pyperplan", timeout=30)
    assert r.status in (SolveStatus.ERROR, SolveStatus.SOLVED)
    if r.status is SolveStatus.SOLVED:  # if it ever learns them, its plan must still be right
        assert validate_actions(task.strips, r.plan).success


def _group_alive(pgid: int) -> bool:
    """A live process is left in the group (killed ones may linger as zombies until init reaps them)."""
    for proc in psutil.process_iter(["status"]):
        try:
            if os.getpgid(proc.pid) == pgid and proc.info["status"] != psutil.STATUS_ZOMBIE:
                return True
        except (ProcessLookupError, psutil.Error):
            continue
    return False


def _group_gone(pgid: int, seconds: float = 2.0) -> bool:
    """The group is gone within a moment: SIGKILL is sent at once, but a loaded machine may take a while to act on
    it."""
    deadline = time.monotonic() + seconds
    while _group_alive(pgid):
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def test_timeout_kills_the_whole_group(monkeypatch):
    seen = []
    real = fast_downward.run_in_group

    def spy(*args, **kwargs):
        result = real(*args, **kwargs)
        seen.append(result.pgid)
        return result

    monkeypatch.setattr(fast_downward, "run_in_group", spy)
    task = parse_task(BW_DOMAIN, random_problem(40, 1))
    t0 = time.monotonic()
    r = solve(task, mode="optimal", timeout=1.5)
    assert r.status is SolveStatus.TIMEOUT
    assert time.monotonic() - t0 < 1.5 + fast_downward.GRACE_SECONDS + 3
    assert seen and all(_group_gone(g) for g in seen)


def test_backstop_kills_planner_children_when_its_own_limit_is_too_late(tmp_path):
    """Fast Downward told to run 100 s, killed by us after 1.5 s: no search process survives."""
    (tmp_path / "domain.pddl").write_text(BW_DOMAIN)
    (tmp_path / "problem.pddl").write_text(random_problem(40, 2))
    cmd = [
        sys.executable,
        str(fast_downward.driver_path()),
        "--overall-time-limit",
        "100s",
        "domain.pddl",
        "problem.pddl",
        "--search",
        "astar(lmcut())",
    ]
    r = run_in_group(cmd, timeout=1.5, cwd=str(tmp_path))
    assert r.timed_out and r.returncode is None
    time.sleep(0.2)
    assert _group_gone(r.pgid)
    leftovers = [
        p
        for p in psutil.process_iter(["cmdline", "status"])
        if p.info["status"] != psutil.STATUS_ZOMBIE and str(tmp_path) in " ".join(p.info["cmdline"] or [])
    ]
    assert not leftovers


def test_run_in_group_kills_grandchildren():
    r = run_in_group(["bash", "-c", "sleep 60 & sleep 60 & wait"], timeout=0.5)
    assert r.timed_out and _group_gone(r.pgid)


def test_lama_returns_its_best_plan_at_the_time_limit():
    # LAMA 2011 is anytime: on a 12-block problem it is still improving when time runs out.
    task = parse_task(BW_DOMAIN, random_problem(12, 0))
    r = solve(task, mode="lama", timeout=3)
    assert r.status is SolveStatus.SOLVED and validate_actions(task.strips, r.plan).success


def test_every_failed_status_has_a_rejection_reason():
    from pipeline.records import Reason

    assert {s: s.reason for s in SolveStatus if not s.found} == {
        SolveStatus.UNSOLVABLE: Reason.UNSOLVABLE,
        SolveStatus.NOT_FOUND: Reason.NOT_FOUND,
        SolveStatus.TIMEOUT: Reason.TIMEOUT,
        SolveStatus.MEMOUT: Reason.MEMOUT,
        SolveStatus.ERROR: Reason.PLANNER_ERROR,
    }
    with pytest.raises(ValueError):
        _ = SolveStatus.SOLVED.reason


def test_lama_first_is_fast_downwards_own_alias():
    """The installed driver's lama-first, loaded from its aliases.py (a package of its own, hence the spec)."""
    driver = fast_downward.driver_path().parent / "driver"
    spec = importlib.util.spec_from_file_location("p2e_fd_driver", driver / "__init__.py")
    package = importlib.util.module_from_spec(spec)
    package.__path__ = [str(driver)]
    sys.modules["p2e_fd_driver"] = package
    try:
        spec.loader.exec_module(package)
        aliases = importlib.import_module("p2e_fd_driver.aliases")
    finally:
        for name in [m for m in sys.modules if m.startswith("p2e_fd_driver")]:
            del sys.modules[name]
    assert fast_downward.CONFIGS["lama-first"] == aliases.ALIASES["lama-first"]
