"""No task kind is named outside pipeline/kinds/ in the runner, the config, the schema, the stages and the report.

A kind is a whole plugin (docs/adding-a-task-kind.md): its config group and schema, its report section and
pictures, its checks live with it, and the code that runs every kind reaches it through the registry
(``pipeline.kinds.kind``, ``kinds``, ``kind_groups``). So the scanned code must not import a built-in kind's
package (``pipeline.kinds.grid...``), nor name a kind or its config group in code: no string ``"grid"`` or
``"report.grid_episodes"``, no ``cfg.scene``, no identifier ``grid_section``. Docstrings and comments may
name a kind as an example; code may not.

What must stay is listed in ALLOWED, each entry with its reason, and an entry no longer needed fails too.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

from support.paths import REPO

from pipeline.kinds import kinds

PIPELINE = REPO / "pipeline"
SCANNED = [
    PIPELINE / "runner.py",
    PIPELINE / "config.py",
    PIPELINE / "cost.py",
    *sorted((PIPELINE / "stages").rglob("*.py")),
    *sorted((PIPELINE / "report").rglob("*.py")),
    *sorted((PIPELINE / "schema").rglob("*.py")),
]
# The built-in kinds' packages (pipeline/kinds/<name>/), and what the registry knows them by.
PACKAGES = sorted(p.name for p in (PIPELINE / "kinds").iterdir() if (p / "__init__.py").is_file())
BUILT_IN = {name: k for name, k in kinds().items() if type(k).__module__.startswith("pipeline.kinds.")}
NAMES = sorted(set(BUILT_IN) | set(PACKAGES))  # pddl, grid, scene
GROUPS = sorted({k.config_group for k in BUILT_IN.values() if k.config_group})  # grid, scene

# (file, finding) -> why it stays.
ALLOWED = {
    ("pipeline/stages/benchmark.py", "imports pipeline.kinds.pddl.sample"): (
        "the benchmark stage is the paper's fixed PDDL test sets (B.2.1): it draws PDDL families only, on their "
        "reference domains, with the PDDL kind's sampler; it is a PDDL stage, not one that runs every kind"
    ),
    ("pipeline/stages/benchmark.py", "names the kind 'pddl'"): (
        "the same stage refusing a family of another kind (benchmark.sets names PDDL families only)"
    ),
}
# Not findings: the string "pddl" as an output's name or file, and as the folder a stage fills. It is the
# folder of PDDL files (domains/<family>/domain.pddl, problems/...) that sample_problems, benchmark and
# gen_domains write: a file format named on disk, which every run's folders and eval.benchmark read.
OUTPUT_CALLS = ("Output", "output_path")


def _rel(path: Path) -> str:
    return path.relative_to(REPO).as_posix() if path.is_relative_to(REPO) else path.name


def _docstrings(tree: ast.AST) -> set[int]:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                out.add(id(first.value))
    return out


def _output_args(tree: ast.AST) -> set[int]:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            name = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", None)
            if name in OUTPUT_CALLS:
                out.update(id(a) for a in node.args)
    return out


def _imports(node: ast.AST) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if isinstance(node, ast.ImportFrom) and node.module:
        if node.module == "pipeline.kinds":
            return [f"pipeline.kinds.{a.name}" for a in node.names]
        return [node.module]
    return []


def _kind_import(module: str) -> bool:
    parts = module.split(".")
    return parts[:2] == ["pipeline", "kinds"] and len(parts) > 2 and parts[2] in PACKAGES


def _group_word(text: str) -> str | None:
    """The config group ``text`` names as a word or a prefix (``grid``, ``report.grid_episodes``, ``scene_x``)."""
    for word in re.split(r"[^A-Za-z0-9_]+", text):
        for g in GROUPS:
            if word == g or word.startswith(f"{g}_"):
                return g
    return None


def _identifiers(node: ast.AST, calls: set[int]) -> list[str]:
    if isinstance(node, ast.Name):
        return [node.id]
    if isinstance(node, ast.Attribute) and id(node) not in calls:  # a method's name is no group: Axes.grid()
        return [node.attr]
    if isinstance(node, ast.arg):
        return [node.arg]
    if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
        return [node.name]
    if isinstance(node, ast.keyword) and node.arg:
        return [node.arg]
    if isinstance(node, ast.alias):
        return [node.asname or node.name.rpartition(".")[2]]
    return []


def findings(path: Path) -> list[tuple[str, int, str]]:
    """(file, line, what) for each place ``path`` names a built-in kind or its config group in code."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _docstrings(tree) | _output_args(tree)
    calls = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
    out = []
    for node in ast.walk(tree):
        line = getattr(node, "lineno", 0)
        out += [(_rel(path), line, f"imports {m}") for m in _imports(node) if _kind_import(m)]
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in skip:
            if node.value in NAMES:
                out.append((_rel(path), line, f"names the kind {node.value!r}"))
            elif _group_word(node.value):
                out.append((_rel(path), line, f"names the config group {_group_word(node.value)!r}: {node.value!r}"))
        for name in _identifiers(node, calls):
            group = next((g for g in GROUPS if name == g or name.startswith(f"{g}_")), None)
            if group:
                out.append((_rel(path), line, f"identifier {name!r} names the config group {group!r}"))
    return out


def test_the_scan_knows_the_built_in_kinds():
    assert set(NAMES) >= {"pddl", "grid", "scene"} and set(GROUPS) >= {"grid", "scene"}
    assert all(p.is_file() for p in SCANNED) and len(SCANNED) > 30


def test_no_kind_is_named_outside_pipeline_kinds():
    found = [f for path in SCANNED for f in findings(path)]
    unexplained = [f"{file}:{line}: {what}" for file, line, what in found if (file, what) not in ALLOWED]
    assert unexplained == [], "name kinds through the registry (pipeline.kinds), not by name:\n" + "\n".join(
        unexplained
    )
    stale = sorted(set(ALLOWED) - {(file, what) for file, _, what in found})
    assert stale == [], f"allowed but no longer found (drop them from ALLOWED): {stale}"


def test_the_scan_finds_what_it_looks_for(tmp_path):
    """The rules catch each way a kind was named before the kinds became plugins."""
    probe = tmp_path / "probe.py"
    probe.write_text(
        "from pipeline.report import grid\n"
        "from pipeline.kinds import scene\n"
        "import pipeline.kinds.grid.report\n"
        "KEYS = ('solve', 'grid')\n"
        "def f(cfg, grid_section=()):\n"
        "    ax.grid(alpha=0.3)\n"  # a method named grid: not a finding
        "    return cfg.scene, cfg.report.scene_episodes, 'report.grid_episodes', kind == 'pddl'\n"
        "OUT = Output('pddl', 'pddl', format='folder')\n"  # the PDDL files' folder: not a finding
    )
    got = sorted(what for _, _, what in findings(probe))
    assert got == sorted(
        [
            "imports pipeline.kinds.scene",
            "imports pipeline.kinds.grid.report",
            "names the kind 'grid'",
            "names the config group 'grid': 'report.grid_episodes'",
            "names the kind 'pddl'",
            "identifier 'grid' names the config group 'grid'",  # from pipeline.report import grid
            "identifier 'grid_section' names the config group 'grid'",
            "identifier 'scene' names the config group 'scene'",  # from pipeline.kinds import scene (alias)
            "identifier 'scene' names the config group 'scene'",  # cfg.scene
            "identifier 'scene_episodes' names the config group 'scene'",
        ]
    ), got
