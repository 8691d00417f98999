"""Big problem files read in linear time: a plain problem's objects, :init and goal put into unified-planning's
Problem in bulk.

unified-planning's reader is slow on a big problem in two ways: its pyparsing grammar takes milliseconds an
:init atom, and it is quadratic in the objects (``Problem.add_object`` checks the name against every object
already added, and every object named in :init or the goal is looked up by a scan of them all). Issue 30: a
2-step plan on a 10,000-block problem took minutes to validate, nearly all of it reading the problem.

For a problem in the plain subset this module reads the problem's sections itself (a tokeniser and nested
lists, no grammar) and builds the same Problem through unified-planning's own expression manager:

- ``:objects``: typed lists of names (``a b - block c``);
- ``:init``: ground atoms ``(p o1 o2)``, and function values ``(= (f o1 ...) N)``;
- ``:goal``: a ground literal (an atom or ``(not atom)``), or an ``(and ...)`` of them;
- ``:requirements``, a ``:metric``, and the 0-ary function values (``(= (total-cost) 0)``) are handed to
  unified-planning itself, in a problem text with the same name and no objects, read with the domain
  (:func:`_skeleton`): so the domain, the problem's name and the reading of action costs (a :metric turns
  the ``total-cost`` effects into action costs) stay the library's.

Anything else (quantified or disjunctive goals, timed literals, :constraints, a malformed section) and any
problem the subset cannot vouch for (a name that is not declared, a wrong arity or type, an object declared
twice, an argument that is also a function's name) makes :func:`read` return None: the caller then reads the
file with unified-planning's reader, as before, so its result and error messages (with their positions) are
the library's. tests/pddl/test_plain_problem.py checks that both readers give equal Problems and grounded tasks
on every problem under tests/fixtures and domains/, and on a sample of IPC's.
"""

from __future__ import annotations

import re
from fractions import Fraction
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from unified_planning.io import PDDLReader
    from unified_planning.model import FNode, Problem

_TOKEN = re.compile(r"[()]|[^ \t\n\r()]+")  # pyparsing's whitespace is these four; any other is part of a name
# A name as unified-planning's grammar reads one (Word(alphas, alphanums + "_-"), after lower-casing).
_NAME = re.compile(r"[a-z][a-z0-9_\-]*\Z")
# Heads that unified-planning's expression reader takes for something other than a predicate (operators,
# quantifiers, trajectory constraints, contingent initial states): never read here as an atom.
_RESERVED = frozenset(
    ["and", "or", "not", "imply", ">=", "<=", ">", "<", "=", "+", "-", "/", "*", "exists", "forall"]
    + ["always", "sometime", "sometime-before", "sometime-after", "at-most-once", "oneof", "unknown"]
)
# The problem's sections in the order unified-planning's grammar takes them (each at most once).
_ORDER = (":requirements", ":objects", ":init", ":goal", ":metric")


class NotPlain(Exception):
    """The problem is outside the plain subset (or not valid): unified-planning's reader reads it."""


def read(reader: PDDLReader, domain_text: str, problem_text: str) -> Problem | None:
    """The Problem unified-planning's reader would make of the texts (as :func:`pipeline.pddl.parse.reader_text`
    gives them), or None when the problem is not in the plain subset."""
    try:
        sections = _sections(problem_text)
        problem = reader.parse_problem_string(domain_text, _skeleton(sections))
        _fill(problem, sections)
    # NotPlain, or whatever unified-planning refuses: its own reader, run next, says why, with positions
    except Exception:  # noqa: BLE001
        return None
    return problem


def _tree(text: str) -> list:
    """The text's parenthesised expressions as nested lists of tokens (no recursion: depth is no limit)."""
    stack: list[list] = [[]]
    for tok in _TOKEN.findall(text):
        if tok == "(":
            stack.append([])
        elif tok == ")":
            if len(stack) == 1:
                raise NotPlain("unbalanced ')'")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    if len(stack) != 1:
        raise NotPlain("unbalanced '('")
    return stack[0]


def _sections(text: str) -> dict:
    """``{"name": ..., "domain": ..., ":objects": [...], ...}`` of ``(define (problem N) (:domain D) ...)``."""
    top = _tree(text)
    if len(top) != 1 or not isinstance(top[0], list):
        raise NotPlain("not one expression")
    define = top[0]
    if len(define) < 3 or define[0] != "define" or not _is_pair(define[1], "problem"):
        raise NotPlain("no (define (problem NAME)")
    if not _is_pair(define[2], ":domain"):
        raise NotPlain("no (:domain NAME)")
    out = {"name": define[1][1], "domain": define[2][1]}
    at = 0
    for section in define[3:]:
        if not section or not isinstance(section, list) or section[0] not in _ORDER[at:]:
            raise NotPlain("a section out of the subset or out of order")
        at = _ORDER.index(section[0]) + 1
        out[section[0]] = section[1:]
    if ":init" not in out or ":goal" not in out or len(out[":goal"]) != 1:
        raise NotPlain("no :init or no single :goal")
    return out


def _is_pair(x, head: str) -> bool:
    return isinstance(x, list) and len(x) == 2 and x[0] == head and isinstance(x[1], str)


def _text(x) -> str:
    return x if isinstance(x, str) else "(" + " ".join(_text(e) for e in x) + ")"


def _zero_ary_value(item: list) -> bool:
    """Whether an :init item is ``(= (f) N)`` (or ``(= f N)``): read by unified-planning, in the skeleton."""
    return len(item) == 3 and item[0] == "=" and (isinstance(item[1], str) or len(item[1]) == 1)


def _skeleton(sections: dict) -> str:
    """The problem without its objects, atoms and goal: what unified-planning itself reads of it."""
    parts = [f"(define (problem {sections['name']}) (:domain {sections['domain']})"]
    if ":requirements" in sections:
        parts.append(_text([":requirements", *sections[":requirements"]]))
    values = [item for item in sections[":init"] if isinstance(item, list) and _zero_ary_value(item)]
    parts.append(_text([":init", *values]))
    parts.append("(:goal (and))")  # a true goal: unified-planning adds none
    if ":metric" in sections:
        parts.append(_text([":metric", *sections[":metric"]]))
    return " ".join(parts) + ")"


def _fill(problem: Problem, sections: dict) -> None:
    """Add the problem's objects, :init atoms and function values, and goal to the skeleton's Problem."""
    build = _Builder(problem)
    build.objects(sections.get(":objects", []))
    build.init(sections[":init"])
    build.goal(sections[":goal"][0])


class _Builder:
    """Objects, atoms and literals made through unified-planning's API, with the checks its reader makes."""

    def __init__(self, problem: Problem):
        self.problem = problem
        self.em = problem.environment.expression_manager
        self.fluents = {f.name: f for f in problem.fluents}
        self.declared = {o.name: o for o in problem.all_objects}  # the domain's constants
        self.exps: dict[str, FNode] = {}  # object name -> its ObjectExp

    def objects(self, tokens: list) -> None:
        import unified_planning.model as up_model

        env = self.problem.environment
        types = {t.name: t for t in self.problem.user_types}
        added = []
        for names, type_name in _typed_groups(tokens):
            t = types.get(type_name)
            if t is None:  # undeclared (or "object" where the domain has no use for it)
                raise NotPlain(f"type {type_name}")
            for name in names:
                if name in self.declared:
                    raise NotPlain(f"object {name} declared twice")
                self.declared[name] = obj = up_model.Object(name, t, env)
                added.append(obj)
        # Problem.add_object checks each name against every object added before it: quadratic. Its check (a
        # name declared twice) is made above, with a dict.
        self.problem._objects.extend(added)

    def atom(self, x) -> FNode:
        if not isinstance(x, list) or not x or not isinstance(x[0], str) or x[0] in _RESERVED:
            raise NotPlain("not an atom")
        f = self.fluents.get(x[0])
        if f is None:
            raise NotPlain(f"predicate {x[0]}")
        return self.em.FluentExp(f, [self.argument(name) for name in x[1:]])  # its type checks may raise

    def argument(self, name) -> FNode:
        e = self.exps.get(name) if isinstance(name, str) else None
        if e is None:
            # unified-planning reads a name as a function's before an object's; only declared objects here
            if not isinstance(name, str) or name in self.fluents or name not in self.declared:
                raise NotPlain(f"argument {name}")
            e = self.exps[name] = self.em.ObjectExp(self.declared[name])
        return e

    def init(self, items: list) -> None:
        true = self.em.TRUE()
        for item in items:
            if not isinstance(item, list) or not item:
                raise NotPlain("an :init item")
            if item[0] != "=":
                exp = self.atom(item)
                if not exp.type.is_bool_type():
                    raise NotPlain("a function in :init without a value")
                self.problem.set_initial_value(exp, true)
            elif not _zero_ary_value(item):  # those are in the skeleton
                value = item[2] if len(item) == 3 else None
                if not isinstance(value, str) or value in self.fluents or value in self.declared:
                    raise NotPlain("an :init value")
                self.problem.set_initial_value(self.atom(item[1]), _number(value, self.em))

    def literal(self, x) -> FNode:
        if isinstance(x, list) and x and x[0] == "not":
            if len(x) != 2:
                raise NotPlain("not")
            return self.em.Not(self.atom(x[1]))
        return self.atom(x)

    def goal(self, goal) -> None:
        if isinstance(goal, list) and goal and goal[0] == "and":
            self.problem.add_goal(self.em.And(*[self.literal(g) for g in goal[1:]]))
        else:
            self.problem.add_goal(self.literal(goal))


def _typed_groups(tokens: list) -> list[tuple[list[str], str]]:
    """``a b - t c`` as ``[(["a", "b"], "t"), (["c"], "object")]``, strictly as unified-planning's grammar reads it."""
    groups, names = [], []
    it = iter(tokens)
    for tok in it:
        if not isinstance(tok, str):
            raise NotPlain("a list in :objects")
        if tok == "-":
            type_name = next(it, None)
            if not names or not isinstance(type_name, str) or not _NAME.match(type_name):
                raise NotPlain("a '-' without names or a type")
            groups.append((names, type_name))
            names = []
        elif _NAME.match(tok):
            names.append(tok)
        else:
            raise NotPlain(f"object name {tok}")
    if names:
        groups.append((names, "object"))
    return groups


def _number(token: str, em) -> FNode:
    """A number as unified-planning reads one: an Int when it is whole, else a Real (a Fraction)."""
    try:
        n = Fraction(token)
    except (ValueError, ZeroDivisionError):
        raise NotPlain(f"number {token}") from None
    return em.Int(n.numerator) if n.denominator == 1 else em.Real(n)
