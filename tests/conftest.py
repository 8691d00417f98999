from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

# Under pytest-xdist (`make test` runs `-n auto`) every worker is a process of its own on a core of its own: torch's
# intra-op threads would spin against the other workers (on 2 cores a run then slows several times over), so each
# worker and the pipelines it starts use one thread. Set before anything imports torch.
if os.environ.get("PYTEST_XDIST_WORKER"):
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")

TESTS = Path(__file__).resolve().parent
# tests/ on sys.path: support/ holds helpers and stages registered only by the tests (plugins=[support.stages]).
if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))

from support.paths import BLOCKSWORLD  # noqa: E402 (needs tests/ on sys.path, set just above)


@pytest.fixture
def bw_files() -> tuple[Path, Path]:
    return BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p03.pddl"


@pytest.fixture(autouse=True)
def _stage_registry_as_it_was():
    """A test that runs plugins=[support.stages] in this process registers its stages for good: unregister
    them afterwards (and forget the module, so a later import registers them again), so no other test
    sees stages it did not ask for."""
    from pipeline.stages import registry, unregister

    before = set(registry())
    modules = set(sys.modules)
    yield
    for name in set(registry()) - before:
        unregister(name)
    for module in set(sys.modules) - modules:
        if module.startswith("support.") and module not in ("support.paths", "support.pipeline_run"):
            sys.modules.pop(module, None)
