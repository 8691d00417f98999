"""Shared, session-wide inputs for the pipeline.learn tests (demos and problems are made once)."""

from __future__ import annotations

import pytest
from learn_support import bw_problems
from support.paths import BW_ALIGN, BW_HARD, KEYS, LOGISTICS, REPO  # noqa: F401  (re-exported for fixtures)

from pipeline.learn import make_demos


@pytest.fixture(scope="session")
def bw_reference() -> str:
    return (BW_HARD / "domain.pddl").read_text()


@pytest.fixture(scope="session")
def bw_demos():
    # bw-optimal runs in-process: 40 demonstrations in well under a second.
    return make_demos("bw_hard", 40, seed=0, sizes=(3, 6), mode="bw-optimal")


@pytest.fixture(scope="session")
def bw_test_problems() -> list[str]:
    return bw_problems(100, seed=123, sizes=(3, 7))
