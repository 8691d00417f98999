"""The package has no import cycle: every import, at module level or inside a function, runs one way.

A cycle held together by a function-level import still ties the modules into one knot (neither can be
read, tested or replaced alone), so those count too; only ``if TYPE_CHECKING:`` imports (annotations)
do not. Dynamic imports (a registry's ``importlib.import_module`` of its built-in modules) are not
edges: a registry names what it loads, the loaded module does not import the registry's callers.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx

PACKAGE = Path(__file__).resolve().parents[1] / "pipeline"


def module_files() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return skip


def imported(module: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The package's modules that ``module`` imports (the deepest known module of each dotted name)."""

    def owner(name: str) -> str | None:
        while name and name not in known:
            name = name.rpartition(".")[0]
        return name or None

    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _type_checking_nodes(tree)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            out.update(filter(None, (owner(a.name) for a in node.names)))
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parts, *([node.module] if node.module else [])])
            for alias in node.names:
                target = owner(f"{base}.{alias.name}") if f"{base}.{alias.name}" in known else owner(base)
                if target:
                    out.add(target)
    out.discard(module)
    return out


def import_graph() -> nx.DiGraph:
    known = module_files()
    graph = nx.DiGraph()
    for module, path in known.items():
        graph.add_node(module)
        graph.add_edges_from((module, target) for target in imported(module, path, known))
    return graph


def test_the_package_has_no_import_cycle():
    cycles = [sorted(c) for c in nx.strongly_connected_components(import_graph()) if len(c) > 1]
    assert cycles == [], "import cycles (break each, e.g. by moving the shared part down a layer):\n" + "\n".join(
        " <-> ".join(c) for c in cycles
    )


def test_the_graph_sees_function_level_imports_and_skips_type_checking(tmp_path):
    known = {"pkg.a": tmp_path / "a.py", "pkg.b": tmp_path / "b.py", "pkg.c": tmp_path / "c.py"}
    known["pkg.a"].write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg import c\n"
        "def f():\n    from pkg.b import thing\n"
    )
    assert imported("pkg.a", known["pkg.a"], known) == {"pkg.b"}
