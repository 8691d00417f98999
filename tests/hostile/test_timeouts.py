"""Time limits are bounded (issue 30): a timeout past a week is a typo, refused naming its key, not an
OverflowError deep in a planner call (exit 1 read as "no plan") or an exit 3."""

from __future__ import annotations

import subprocess
import sys

import pytest
from hydra import compose, initialize_config_dir
from support.paths import BLOCKSWORLD, REPO

from pipeline.config import check_schema


def problems(*overrides: str) -> list[str]:
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        return check_schema(compose("config", overrides=list(overrides)))


SERVED = ["llm=openai", "llm.model=m", "llm.base_url=http://localhost:1"]  # llm.timeout is the served backend's


@pytest.mark.parametrize(
    "base, key, value",
    [
        ([], "planner.timeout", "1e9"),
        ([], "sample.optimal_timeout", "1e10"),
        ([], "sample.generator_timeout", "1e9"),
        (SERVED, "llm.timeout", "1e12"),
    ],
)
def test_a_timeout_past_a_week_is_a_config_problem_naming_the_key(base, key, value):
    found = problems(*base, f"{key}={value}")
    assert any(p.startswith(f"{key}=") and "at most a week" in p for p in found), found
    assert problems(*base, f"{key}=600000") == []  # a week less a bit is allowed


def test_solve_timeout_past_a_week_is_exit_2_in_one_line():
    domain, problem = BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p01.pddl"
    r = subprocess.run(
        [sys.executable, "-m", "pipeline.solve", str(domain), str(problem), "--timeout", "1e9"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "--timeout: expected a finite, positive number of seconds, at most 604800 (a week), got '1e9'" in r.stderr


def test_solve_timeout_covers_reading_the_problem(tmp_path, capsys):
    # Issue 30: `solve --timeout 20` took 30.5 s on 1,000 objects; reading such a problem takes seconds, and the
    # planner's own limit started only after it.
    import json
    import time

    from pipeline import solve as solve_tool
    from pipeline.generators.blocksworld import random_problem

    problem = tmp_path / "bw-1000.pddl"
    problem.write_text(random_problem(1000, seed=0))
    start = time.monotonic()
    # 0.05 s: the plain-problem reader reads 1,000 blocks in well under a second, but not in 0.05 s
    code = solve_tool.main([str(BLOCKSWORLD / "domain.pddl"), str(problem), "--timeout", "0.05", "--json"])
    elapsed = time.monotonic() - start
    assert code == 1 and elapsed < 0.05 + 3, elapsed  # not found in time, and returned close to the limit
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "timeout" and out["message"] == "reading the problem took all of --timeout 0.05s"


def test_a_translator_killed_at_its_time_limit_is_a_timeout_not_an_error():
    # Found when reading got fast: with 0.1 s left, Fast Downward's translator was killed by SIGXCPU (its CPU
    # limit) and the driver exited 232, which read as "error" (exit 2) instead of "no plan in time" (exit 1).
    from pipeline.planners.fast_downward import _result
    from pipeline.planners.types import SolveResult, SolveStatus

    for code in (232, -24, 21, 23):
        result = _result(SolveResult(status=SolveStatus.ERROR, mode="ff", planner="fd"), code, None, "", 0.5, 4096)
        assert result.status == SolveStatus.TIMEOUT, code
