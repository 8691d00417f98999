from __future__ import annotations

import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
# tests/ on sys.path: support/ holds helpers and stages registered only by the tests (plugins=[support.stages]).
if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))

from support.paths import BLOCKSWORLD


@pytest.fixture
def bw_files() -> tuple[Path, Path]:
    return BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl"
