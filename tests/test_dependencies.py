"""Every third-party import of the package is declared in pyproject.toml, where the module needing it can get it.

The modules are read (ast), not imported, so an extra that is not installed here is checked too. A module of
an extra's part of the package (EXTRA_OF) may import at module level what that extra or the core declares; any
other module only what the core declares. An import inside a function (made when a backend or planner is
chosen) may come from any extra. The console scripts name functions that exist.
"""

from __future__ import annotations

import ast
import importlib
import sys
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))

# The distributions whose import name is not their name with "-" as "_".
IMPORT_NAME = {
    "hydra-core": "hydra",
    "pyyaml": "yaml",
    "scikit-image": "skimage",
    "scikit-learn": "sklearn",
    "hydra-submitit-launcher": "hydra_plugins",
}
# The parts of the package that only an extra's users import (the grid kinds' worlds, training).
EXTRA_OF = {
    "pipeline/kinds/grid/": "grid",
    "pipeline/kinds/scene/": "grid",
    "pipeline/worlds/": "grid",
    "pipeline/train/": "train",
}


def import_names(requirements: list[str]) -> set[str]:
    names = set()
    for text in requirements:
        dist = canonicalize_name(Requirement(text).name)
        names.add(IMPORT_NAME.get(dist, dist.replace("-", "_")))
    return names


CORE = import_names(PYPROJECT["project"]["dependencies"])
EXTRAS = {name: import_names(reqs) for name, reqs in PYPROJECT["project"]["optional-dependencies"].items()}


def third_party(tree: ast.Module) -> tuple[set[str], set[str]]:
    """The top-level names of the third-party modules imported at module level, and inside functions."""
    own = set(sys.stdlib_module_names) | {"__future__", "pipeline"}
    top: set[str] = set()
    lazy: set[str] = set()

    def visit(node: ast.AST, in_function: bool) -> None:
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names = [node.module]
        (lazy if in_function else top).update(n.split(".")[0] for n in names if n.split(".")[0] not in own)
        inner = in_function or isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
        for child in ast.iter_child_nodes(node):
            visit(child, inner)

    visit(tree, False)
    return top, lazy


def modules():
    for path in sorted((ROOT / "pipeline").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        extra = next((e for prefix, e in EXTRA_OF.items() if rel.startswith(prefix)), None)
        yield rel, extra, *third_party(ast.parse(path.read_text(encoding="utf-8")))


def test_every_third_party_import_is_declared_where_its_module_gets_it():
    anywhere = CORE.union(*EXTRAS.values())
    missing = []
    for rel, extra, top, lazy in modules():
        allowed = CORE | (EXTRAS[extra] if extra else set())
        missing += [f"{rel}: {name} (module level; declare it in {extra or 'dependencies'})" for name in top - allowed]
        missing += [f"{rel}: {name} (in a function; declare it in an extra)" for name in lazy - anywhere]
    assert missing == []


def test_the_walk_sees_both_kinds_of_import():
    top, lazy = third_party(ast.parse("import numpy as np\nfrom scipy import stats\ndef f():\n    import torch.nn\n"))
    assert (top, lazy) == ({"numpy", "scipy"}, {"torch"})
    assert {"scipy", "pyperplan", "pyparsing"} <= CORE and "tokenizers" in EXTRAS["train"]


@pytest.mark.parametrize("script", sorted(PYPROJECT["project"]["scripts"]))
def test_each_console_script_names_a_function(script):
    module, _, name = PYPROJECT["project"]["scripts"][script].partition(":")
    assert callable(getattr(importlib.import_module(module), name))
