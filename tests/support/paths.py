"""Paths and fixture helpers shared by the tests (import from here, not from conftest)."""

from __future__ import annotations

from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
REPO = TESTS.parent
FIXTURES = TESTS / "fixtures"
BLOCKSWORLD = REPO / "domains" / "blocksworld"


def fixture_pair(name: str, problem: str = "problem.pddl") -> tuple[Path, Path]:
    folder = FIXTURES / name
    path = folder / problem if (folder / problem).exists() else folder / "problems" / problem
    return folder / "domain.pddl", path


BW_HARD = REPO / "domains" / "bw_hard"
BW_ALIGN = REPO / "domains" / "bw_align"
LOGISTICS = FIXTURES / "logistics_typed"
KEYS = FIXTURES / "keys_neg"


def depot_folder(tmp_path: Path) -> Path:
    """A family folder with only domain.pddl, description.md and one example: unified-planning's depot benchmark."""
    import shutil

    import unified_planning

    src = Path(unified_planning.__file__).parent / "test" / "pddl" / "depot"
    folder = tmp_path / "depot"
    (folder / "problems").mkdir(parents=True)
    shutil.copy(src / "domain.pddl", folder / "domain.pddl")
    shutil.copy(src / "problem.pddl", folder / "problems" / "p1.pddl")
    (folder / "description.md").write_text("Depot: trucks and hoists move crates between depots.\n")
    return folder


def load_benchmark(name: str):
    """benchmarks/<name>.py as a module: the scripts are not a package, so tests load them by path."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, REPO / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
