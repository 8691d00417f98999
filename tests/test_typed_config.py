"""Stages and kinds read the typed config as it is: no casts, no restated defaults.

``ctx.cfg`` is built from the schema (pipeline.schema.build): ``ctx.cfg.solve.ff`` is a bool, a float field
a float, a required key is there. So ``int(cfg.x)``, ``float(...)``, ``bool(...)``, ``str(...)`` of a config
value, or ``cfg.x.get("k", default)``, would restate what the schema and ``conf/`` already say (a second home
for one value). This test reads the code of every stage and task kind and names each such read. A read
counts as a config read when its expression starts at ``cfg``, ``ctx.cfg``, ``self.cfg``, ``ctx.config`` or
``self.ctx.cfg``, at a kind's own group as its methods get it (``settings["grid"]``, ``self.scene``, a parameter
annotated with the group's schema class: ``grid: Grid``), or at a local name assigned from one of those in the
same function (``e = ctx.cfg.eval``, ``grid = settings["grid"]``). ``settings.get("grid")`` itself is counted:
the stages hand every used group over, so a fallback would be a second home for its defaults.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "pipeline"
CHECKED = sorted([*(PACKAGE / "stages").glob("*.py"), *(PACKAGE / "kinds").rglob("*.py")])
ROOTS = {"cfg", "ctx.cfg", "self.cfg", "ctx.config", "self.ctx.cfg", "self.config", "self.grid", "self.scene"}
CASTS = {"int", "float", "bool", "str"}
GROUPS = {"grid", "scene"}  # the built-in kinds' own config groups (settings[group])
# The schema classes of those groups and their blocks: a parameter annotated with one is the typed group.
SCHEMAS = {"Grid", "Board", "Rules", "Scene", "Rooms", "Mapping", "Eps"}


def _group_block(node: ast.AST) -> bool:
    """``settings["grid"]`` (or ``job.settings["scene"]``): a kind's group as the stages hand it over."""
    return (
        isinstance(node, ast.Subscript)
        and isinstance(node.slice, ast.Constant)
        and node.slice.value in GROUPS
        and (_dotted(node.value) or "").split(".")[-1] == "settings"
    )


def _dotted(node: ast.AST) -> str | None:
    """``a.b.c`` for an attribute chain over a name (subscripts and calls end it), else None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        return ".".join([node.id, *reversed(parts)])
    return None


def _rooted(node: ast.AST, roots: set[str]) -> bool:
    while isinstance(node, ast.Attribute | ast.Subscript):
        if _group_block(node):
            return True
        dotted = _dotted(node)
        if dotted is not None and any(dotted == r or dotted.startswith(r + ".") for r in roots):
            return True
        node = node.value
    return isinstance(node, ast.Name) and node.id in roots


def config_reads(source: str) -> list[tuple[int, str]]:
    """(line, code) of each cast or defaulted .get of a config value in ``source``."""
    tree = ast.parse(source)
    found = []
    scopes = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)]
    for scope in scopes:
        roots = set(ROOTS)
        for arg in [*scope.args.posonlyargs, *scope.args.args, *scope.args.kwonlyargs]:
            if arg.annotation is not None and ast.unparse(arg.annotation).split(".")[-1] in SCHEMAS:
                roots.add(arg.arg)
        for node in ast.walk(scope):  # aliases first: e = ctx.cfg.eval (order within a function is enough)
            if isinstance(node, ast.Assign) and _rooted(node.value, roots):
                roots |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        for node in ast.walk(scope):
            if not isinstance(node, ast.Call):
                continue
            func = node.func
            cast = isinstance(func, ast.Name) and func.id in CASTS and len(node.args) == 1
            if cast and _rooted(node.args[0], roots):
                found.append((node.lineno, ast.unparse(node)))
            defaulted = isinstance(func, ast.Attribute) and func.attr == "get" and len(node.args) == 2
            if defaulted and _rooted(func.value, roots):
                found.append((node.lineno, ast.unparse(node)))
            if isinstance(func, ast.Attribute) and func.attr == "get" and node.args:  # settings.get("grid")
                first = node.args[0]
                on_settings = (_dotted(func.value) or "").split(".")[-1] == "settings"
                if on_settings and isinstance(first, ast.Constant) and first.value in GROUPS:
                    found.append((node.lineno, ast.unparse(node)))
    return sorted(set(found))


def test_stages_and_kinds_read_the_typed_config_without_casts_or_defaults():
    problems = [
        f"{path.relative_to(PACKAGE.parent)}:{line}: {code}"
        for path in CHECKED
        for line, code in config_reads(path.read_text(encoding="utf-8"))
    ]
    assert problems == [], "config values cast or defaulted again (read ctx.cfg as it is):\n" + "\n".join(problems)


def test_the_check_sees_casts_gets_and_aliases():
    code = (
        "def f(ctx, cfg, settings):\n"
        "    e = ctx.cfg.eval\n"
        "    a = int(e.k)\n"
        "    b = cfg.train.get('rows', None)\n"
        "    c = float(ctx.cfg.planner.timeout)\n"
        "    d = int(settings['seed'])\n"  # a derived dict, not the config: not counted
        "    return e.k, str(len(e.models))\n"  # a value computed from the config: not a cast of it
    )
    assert [line for line, _ in config_reads(code)] == [3, 4, 5]


def test_the_check_sees_the_kinds_groups():
    code = (
        "def f(settings, job):\n"
        "    grid = settings['grid']\n"
        "    a = int(grid.rules.max_steps)\n"
        "    b = settings.get('scene') or {}\n"
        "    c = str(job.settings['scene'].labeler)\n"
        "    d = int(settings['seed'])\n"  # not a kind's group: not counted
        "def g(scene: Scene, rooms: schema.Rooms, n: int):\n"
        "    return float(scene.alpha), rooms.get('eps', 3.0), int(n)\n"
    )
    assert [line for line, _ in config_reads(code)] == [3, 4, 5, 8, 8]  # line 8: the cast and the get
