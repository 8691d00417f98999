"""Legal PDDL that unified-planning's reader refuses, rewritten into PDDL it reads, with positions kept.

Fast Downward and VAL read all of these; unified-planning does not:

- ``(aircraft?a)``: no space before a variable. PDDL's lexer ends a name at ``?``; UP's reads ``aircraft?a``
  as one name. A space is inserted.
- ``(in ?x - (either storearea crate) ?p - place)`` in ``:predicates`` or ``:functions``: UP has no
  ``either``. In a declaration the type only says which arguments are well-formed, and every use is still
  checked against the actions' own parameter types, so the nearest common ancestor of the listed types reads
  the same domain. ``either`` in an action's parameters would widen what the action applies to, so it is
  refused there with the position and what to write instead.
- ``(in ?obj ?obj)`` (logistics00): one parameter name twice in a predicate's declaration. Only the arity
  matters there; the repeat is renamed and a warning names the declaration.
- ``area - object`` and later ``area crate - surface`` in ``:types`` (storage): one type declared twice, once
  under ``object``. Read under its other parent, as Fast Downward does; two parents other than ``object`` are
  multiple inheritance, an error at the second declaration.

Separate namespaces (a predicate and an action, or a type and an object, sharing a name: floortile's ``up``,
tidybot's ``cart``) are unified-planning's ``error_used_name`` flag, set by :func:`pipeline.pddl.parse._reader`.

Every rewrite is recorded, so an error unified-planning raises on the rewritten text is reported at the line
and column of the user's file (:meth:`Rewritten.original`).
"""

from __future__ import annotations

import bisect
import logging
import re
from dataclasses import dataclass, field

from pipeline.errors import PDDLError

log = logging.getLogger("pipeline.pddl")

_VAR_GLUED = re.compile(r"(?<=[a-z0-9_\-])\?")
_EITHER = re.compile(r"\(\s*either\s+([^()]*)\)")
_SECTION = re.compile(r"\(\s*(:predicates|:functions|:action|:types|:constants)\b")
_DECLARATION = re.compile(r"\(\s*([^\s()?]+)([^()]*)\)")
_VARIABLE = re.compile(r"\?[a-z0-9_\-]+")


@dataclass
class Rewritten:
    """Text after rewrites, and the rewrites' places, to map a position back to the original text."""

    original_text: str
    text: str
    # (start in text, end in text, start in original, end in original), in order
    edits: list[tuple[int, int, int, int]] = field(default_factory=list)

    def original_offset(self, offset: int) -> int:
        starts = [e[0] for e in self.edits]
        i = bisect.bisect_right(starts, offset) - 1
        if i < 0:
            return offset
        new_start, new_end, old_start, old_end = self.edits[i]
        if offset < new_end:  # inside a rewrite: its start in the original
            return old_start
        return offset - new_end + old_end

    def original(self, line: int, col: int) -> tuple[int, int]:
        """The original text's 1-based (line, col) of the rewritten text's (line, col)."""
        if not self.edits:
            return line, col
        starts = [0] + [m.end() for m in re.finditer("\n", self.text)]
        if not 1 <= line <= len(starts):
            return line, col
        offset = self.original_offset(starts[line - 1] + col - 1)
        return _line_col(self.original_text, offset)


def _line_col(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


def _apply(text: str, edits: list[tuple[int, int, str]]) -> Rewritten:
    """``text`` with each (start, end, replacement) applied; edits must not overlap."""
    out, kept, at, shift = [], [], 0, 0
    for start, end, new in sorted(edits):
        out.append(text[at:start])
        out.append(new)
        kept.append((start + shift, start + shift + len(new), start, end))
        shift += len(new) - (end - start)
        at = end
    out.append(text[at:])
    return Rewritten(text, "".join(out), kept)


_COMMENT = re.compile(r";[^\n]*")


def strip_comments(text: str) -> str:
    """Blank out `;` comments, keeping every other character where it was (positions stay valid)."""
    return _COMMENT.sub(lambda m: " " * len(m.group(0)), text)


def closing(text: str, open_at: int) -> int | None:
    """The offset just past the parenthesis that closes the one at ``open_at`` (None if none does)."""
    depth = 0
    for m in re.finditer(r"[()]", text[open_at:]):
        depth += 1 if m.group(0) == "(" else -1
        if depth == 0:
            return open_at + m.end()
    return None


def _sections(text: str):
    """(keyword, start, end) of each top-level-ish section of a domain: predicates, functions, actions, types."""
    for m in _SECTION.finditer(text):
        end = closing(text, m.start())
        yield m.group(1), m.end(), len(text) if end is None else end


# (type, parent, offset of the type's name, span of its group's "- parent") of each name in :types
Declarations = list[tuple[str, str, int, tuple[int, int] | None]]


def _type_declarations(text: str) -> Declarations:
    """(type, parent, offset of the type's name, span of its group's ``- parent``) of each name in
    ``(:types a b - t c - u d)``, in order (the span None for the names under ``object`` by default)."""
    out = []
    for keyword, start, end in _sections(text):
        if keyword != ":types":
            continue
        pending: list[tuple[str, int]] = []
        tokens = [(m.group(0), m.start(), m.end()) for m in re.finditer(r"[^\s()]+", text[start : end - 1])]
        i = 0
        while i < len(tokens):
            if tokens[i][0] == "-" and i + 1 < len(tokens):
                dash = (start + tokens[i][1], start + tokens[i + 1][2])
                out += [(t, tokens[i + 1][0], start + at, dash) for t, at in pending]
                pending, i = [], i + 2
                continue
            pending.append(tokens[i][:2])
            i += 1
        out += [(t, "object", start + at, None) for t, at in pending]
    return out


def type_parents(text: str, declared: Declarations | None = None) -> dict[str, str]:
    """Each declared type's parent (``object`` where none is given; a type given twice: its other parent);
    ``declared``: the text's :func:`_type_declarations`, when the caller has read them already."""
    parents: dict[str, str] = {}
    for name, parent, _, _ in _type_declarations(text) if declared is None else declared:
        if parents.get(name, "object") == "object":
            parents[name] = parent
    return parents


def common_ancestor(types: list[str], parents: dict[str, str]) -> str:
    """The nearest type every one of ``types`` descends from (``object`` at the top)."""

    def chain(t: str) -> list[str]:
        seen = [t]
        while t in parents and parents[t] not in seen:
            t = parents[t]
            seen.append(t)
        return seen

    first, *rest = [chain(t) for t in types]
    for candidate in first:
        if all(candidate in other for other in rest):
            return candidate
    return "object"


def _glued_variables(text: str) -> list[tuple[int, int, str]]:
    return [(m.start(), m.start(), " ") for m in _VAR_GLUED.finditer(text)]


def _either_types(text: str, file: str, parents: dict[str, str]) -> list[tuple[int, int, str]]:
    edits = []
    for keyword, start, end in _sections(text):
        for m in _EITHER.finditer(text, start, end):
            if keyword == ":action":
                line, col = _line_col(text, m.start())
                raise PDDLError(
                    file,
                    line,
                    col,
                    "an (either ...) type in an action's :parameters is not read here (PDDL allows it; Fast "
                    "Downward and VAL read it): write one action per type, or a common supertype with a "
                    "precondition that tells the types apart",
                )
            if keyword not in (":predicates", ":functions"):
                continue
            edits.append((m.start(), m.end(), common_ancestor(m.group(1).split(), parents)))
    return edits


def _repeated_parameters(text: str, file: str) -> list[tuple[int, int, str]]:
    edits = []
    for keyword, start, end in _sections(text):
        if keyword not in (":predicates", ":functions"):
            continue
        for decl in _DECLARATION.finditer(text, start, end - 1):
            names = [(v.group(0), decl.start(2) + v.start()) for v in _VARIABLE.finditer(decl.group(2))]
            used = {n for n, _ in names}
            seen: set[str] = set()
            for name, at in names:
                if name not in seen:
                    seen.add(name)
                    continue
                fresh = next(f"{name}{k}" for k in range(2, len(names) + 3) if f"{name}{k}" not in used)
                used.add(fresh)
                line, col = _line_col(text, at)
                log.warning(
                    "warning: %s:%d:%d: %s declares parameter %s twice (read as %s: a declaration only gives "
                    "the arity)",
                    file,
                    line,
                    col,
                    decl.group(1),
                    name,
                    fresh,
                )
                edits.append((at, at + len(name), fresh))
    return edits


def _repeated_types(text: str, file: str, declared: Declarations) -> list[tuple[int, int, str]]:
    """Blank the extra declarations of a type declared twice, once under ``object`` and once under another
    parent (storage's ``area - object`` then ``area crate - surface``): read as the one parent, as Fast
    Downward does. Two parents other than ``object`` are multiple inheritance, which the reader has not."""
    by_name: dict[str, list[tuple[str, int]]] = {}
    for name, parent, at, _ in declared:
        by_name.setdefault(name, []).append((parent, at))
    blanked: set[int] = set()
    for name, declarations in by_name.items():
        if len(declarations) < 2:
            continue
        specific = {p for p, _ in declarations} - {"object"}
        if len(specific) > 1:
            line, col = _line_col(text, declarations[1][1])
            raise PDDLError(
                file, line, col, f"type {name} is declared under {' and '.join(sorted(specific))}: one parent a type"
            )
        keep = next((at for p, at in declarations if p != "object"), declarations[0][1])
        blanked |= {at for _, at in declarations if at != keep}
        line, col = _line_col(text, declarations[1][1])
        log.warning("warning: %s:%d:%d: type %s is declared twice (read as one type)", file, line, col, name)
    edits = [(at, at + len(name), " " * len(name)) for name, _, at, _ in declared if at in blanked]
    # A group left with no name ("area - object" when area goes) loses its "- object" too.
    groups: dict[tuple[int, int], list[int]] = {}
    for _, _, at, dash in declared:
        if dash is not None:
            groups.setdefault(dash, []).append(at)
    for (start, end), members in groups.items():
        if all(at in blanked for at in members):
            edits.append((start, end, " " * (end - start)))
    return edits


def _check_type_cycle(text: str, file: str, declared: Declarations, parents: dict[str, str]) -> None:
    """A type that is its own ancestor (``a - b b - a``): unified-planning recurses on it until Python's stack
    is gone, which reads as "nested too deeply"; say what it is, at the type's declaration."""
    where = {name: at for name, _, at, _ in declared}
    for start in parents:
        chain, t = [start], start
        while t in parents and parents[t] != "object":
            t = parents[t]
            if t == start:
                line, col = _line_col(text, where[start])
                path = " - ".join([*chain, start])
                raise PDDLError(file, line, col, f"type {start} is its own ancestor ({path}): types form a tree")
            if t in chain:
                break  # a cycle further up: reported from its own types
            chain.append(t)


def normalise(text: str, file: str) -> Rewritten:
    """``text`` (lower case, comments blanked) rewritten into what unified-planning reads; see the module."""
    declared = _type_declarations(text)  # read once, for the three checks that need the :types
    parents = type_parents(text, declared)
    _check_type_cycle(text, file, declared, parents)
    edits = (
        _glued_variables(text)
        + _either_types(text, file, parents)
        + _repeated_parameters(text, file)
        + _repeated_types(text, file, declared)
    )
    return _apply(text, edits)
