from __future__ import annotations

import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent
FIXTURES = TESTS / "fixtures"
BLOCKSWORLD = REPO / "domains" / "blocksworld"

# tests/support holds stages registered only by the tests (plugins=[support.stages]).
if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))


def fixture_pair(name: str, problem: str = "problem.pddl") -> tuple[Path, Path]:
    folder = FIXTURES / name
    path = folder / problem if (folder / problem).exists() else folder / "problems" / problem
    return folder / "domain.pddl", path


@pytest.fixture
def bw_files() -> tuple[Path, Path]:
    return BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl"
