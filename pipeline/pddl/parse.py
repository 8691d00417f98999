"""Read PDDL domains and problems with unified-planning.

Read: STRIPS with typing (type hierarchies included), constants, negative preconditions and equality; ADL
(quantified and disjunctive preconditions and goals, conditional effects: grounded by
:mod:`pipeline.pddl.ground` and :mod:`pipeline.pddl.formula`); derived predicates (unified-planning has no
``:derived``: :mod:`pipeline.pddl.derived` rewrites them first); action costs. Legal PDDL the library's reader
refuses (a glued ``name?var``, ``either`` in a declaration, repeated names) is rewritten first by
:mod:`pipeline.pddl.normalise`. Numeric fluents other than ``total-cost``, and durative actions, are refused
with an error that names the PDDL requirement and where the text uses it.

A problem in the plain subset (typed objects, ground atoms, a conjunctive goal) is read by
:mod:`pipeline.pddl.plain_problem` into the same Problem in linear time; unified-planning's reader is
quadratic in the objects. Any other problem, and any with an error, is read by unified-planning.

Errors carry FILE:LINE:COL. unified-planning reports syntax errors through
pyparsing (with line and column) and unknown names through SyntaxError with the
position in its message; both are turned into :class:`PDDLError`.
"""

from __future__ import annotations

import logging
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from pipeline.errors import InputFileError, PDDLError, UnsupportedRequirementError
from pipeline.pddl import normalise, plain_problem
from pipeline.pddl.derived import axioms_as_actions
from pipeline.pddl.normalise import Rewritten, strip_comments

if TYPE_CHECKING:  # unified-planning is imported lazily: it is slow to import.
    from unified_planning.model import Problem

    from pipeline.pddl.ground import StripsTask

log = logging.getLogger("pipeline.pddl")

SUPPORTED_REQUIREMENTS = frozenset(
    {
        ":strips",
        ":typing",
        ":negative-preconditions",
        ":equality",
        # ADL, all of it grounded by pipeline.pddl.ground / formula:
        ":adl",
        ":disjunctive-preconditions",
        ":existential-preconditions",
        ":universal-preconditions",
        ":quantified-preconditions",
        ":conditional-effects",
        ":derived-predicates",  # read by pipeline.pddl.derived
        ":action-costs",  # (increase (total-cost) N) with N a number or a function of :init
    }
)

# unified-planning ProblemKind features that the fragment allows.
ALLOWED_FEATURES = frozenset(
    {
        "ACTION_BASED",
        "FLAT_TYPING",
        "HIERARCHICAL_TYPING",
        "NEGATIVE_CONDITIONS",
        "EQUALITIES",
        "DISJUNCTIVE_CONDITIONS",
        "EXISTENTIAL_CONDITIONS",
        "UNIVERSAL_CONDITIONS",
        "CONDITIONAL_EFFECTS",
        "FORALL_EFFECTS",
        # A (:metric minimize (total-cost)) whose costs are numbers or static functions.
        "ACTIONS_COST",
        "INT_NUMBERS_IN_ACTIONS_COST",
        "REAL_NUMBERS_IN_ACTIONS_COST",
        "STATIC_FLUENTS_IN_ACTIONS_COST",
    }
)

# What unified-planning reports for (increase (total-cost) ...) when no :metric turns it into action costs
# (a domain read alone, a problem without a metric): allowed when total-cost is the only numeric fluent
# that changes and no condition reads a number (_costs_only).
COST_AS_NUMERIC_FEATURES = frozenset(
    {
        "INCREASE_EFFECTS",
        "INT_FLUENTS",
        "REAL_FLUENTS",
        "NUMERIC_FLUENTS",
        "FLUENTS_IN_NUMERIC_ASSIGNMENTS",
        "STATIC_FLUENTS_IN_NUMERIC_ASSIGNMENTS",
        "SIMPLE_NUMERIC_PLANNING",
        "GENERAL_NUMERIC_PLANNING",
        "UNDEFINED_INITIAL_NUMERIC",
    }
)

# For features used without being declared: the requirement a user would recognise.
FEATURE_TO_REQUIREMENT = {
    "CONDITIONAL_EFFECTS": ":conditional-effects",
    "FORALL_EFFECTS": ":conditional-effects",
    "DISJUNCTIVE_CONDITIONS": ":disjunctive-preconditions",
    "EXISTENTIAL_CONDITIONS": ":existential-preconditions",
    "UNIVERSAL_CONDITIONS": ":universal-preconditions",
    "INT_FLUENTS": ":numeric-fluents",
    "REAL_FLUENTS": ":numeric-fluents",
    "NUMERIC_FLUENTS": ":numeric-fluents",
    "OBJECT_FLUENTS": ":object-fluents",
    "CONTINUOUS_TIME": ":durative-actions",
    "DISCRETE_TIME": ":durative-actions",
    "TIMED_EFFECTS": ":timed-initial-literals",
    "TIMED_GOALS": ":timed-initial-literals",
    "ACTIONS_COST": ":action-costs",
    "FLUENTS_IN_ACTIONS_COST": ":numeric-fluents",  # a cost read from a function that actions change
    "UNDEFINED_INITIAL_NUMERIC": ":numeric-fluents",
    "TRAJECTORY_CONSTRAINTS": ":constraints",
    "STATE_INVARIANTS": ":constraints",
    "HIERARCHICAL": ":hierarchy (HDDL)",
}

_REQUIREMENTS = re.compile(r"\(\s*:requirements\b([^)]*)\)", re.IGNORECASE)
_UP_POSITION = re.compile(r"line:?\s*(\d+),?\s*col:?\s*(\d+)", re.IGNORECASE)


def domain_name_of(domain_text: str) -> str:
    """The name in ``(define (domain NAME) ...)``, lower case ("domain" when there is none)."""
    m = re.search(r"\(\s*domain\s+([^\s()]+)", strip_comments(domain_text), re.IGNORECASE)
    return m.group(1).lower() if m else "domain"


def problem_domain_of(problem_text: str) -> str | None:
    """The name in a problem's ``(:domain NAME)``, lower case (None when it has none)."""
    m = re.search(r"\(\s*:domain\s+([^\s()]+)", strip_comments(problem_text), re.IGNORECASE)
    return m.group(1).lower() if m else None


_warned_mismatch: set[tuple[str, str, str, str]] = set()


def warn_domain_mismatch(domain_text: str, problem_text: str, domain_file: str, problem_file: str) -> None:
    """Warn (once per pair of files and names) when a problem names another domain than the one given.

    unified-planning ignores ``(:domain NAME)``, and so do we (the planners are handed the problem
    with the domain's name), so a mismatch is no error; but it usually means the wrong file.
    """
    wanted, named = domain_name_of(domain_text), problem_domain_of(problem_text)
    key = (domain_file, problem_file, wanted, named or "")
    if named is None or named == wanted or key in _warned_mismatch:
        return
    _warned_mismatch.add(key)
    log.warning(
        "warning: %s names domain '%s', but %s defines '%s' (read as a problem of it anyway)",
        problem_file,
        named,
        domain_file,
        wanted,
    )


def _line_col(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    col = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return line, col


def declared_requirements(text: str, file: str) -> list[tuple[str, int, int]]:
    """The requirement flags a domain declares, each with its line and column."""
    clean = strip_comments(text)
    found = []
    for m in _REQUIREMENTS.finditer(clean):
        for tok in re.finditer(r"\S+", m.group(1)):
            line, col = _line_col(clean, m.start(1) + tok.start())
            found.append((tok.group(0).lower(), line, col))
    return found


def check_declared_requirements(text: str, file: str) -> None:
    for req, line, col in declared_requirements(text, file):
        if req not in SUPPORTED_REQUIREMENTS:
            raise UnsupportedRequirementError(
                f"{file}:{line}:{col}", req, "declared in :requirements", SUPPORTED_REQUIREMENTS
            )
    # Fast Downward and VAL read a :derived rule whatever :requirements says (IPC's optical-telegraphs and
    # philosophers declare only :equality), and so do we; the warning names what the domain should declare.
    derived = _DERIVED.search(strip_comments(text))
    declared = {req for req, _, _ in declared_requirements(text, file)}
    if derived is not None and ":derived-predicates" not in declared:
        line, col = _line_col(text, derived.start())
        log.warning("warning: %s:%d:%d: a :derived rule, but :requirements has no :derived-predicates", file, line, col)


_DERIVED = re.compile(r"\(\s*:derived\b", re.IGNORECASE)


def _translate_up_error(exc: Exception, file: str, text: str, rewritten: Rewritten | None = None) -> PDDLError:
    """Turn whatever unified-planning raised into FILE:LINE:COL: what is wrong, in words.

    ``rewritten`` is the text unified-planning read (:func:`reader_text`): its positions are mapped back to
    ``text``, the user's.
    """
    at = rewritten.original if rewritten is not None else (lambda line, col: (line, col))
    non_ascii = _first_non_ascii(text, file)
    if non_ascii is not None:  # pyparsing's names are ASCII: its own message would only blame what follows
        return non_ascii
    if isinstance(exc, RecursionError):
        line, col = _deepest(text)
        return PDDLError(file, line, col, "expressions nested too deeply to read; write them with fewer levels")
    if isinstance(exc, KeyError) and exc.args:  # a problem's object of a type the domain does not declare
        undeclared = _undeclared_type(str(exc.args[0]), file, text)
        if undeclared is not None:
            return undeclared
    try:
        import pyparsing
    except ImportError:  # pragma: no cover - pyparsing comes with unified-planning
        pyparsing = None
    if pyparsing is not None and isinstance(exc, pyparsing.ParseBaseException):
        msg = exc.msg
        line, col = at(exc.lineno, exc.col)
        offset = _offset(text, line, col)
        found = text[offset : offset + 20].split("\n")[0].strip()
        if found and "found" not in msg:
            msg = f"{msg}, found '{found}'"
        return PDDLError(file, line, col, msg)
    message = str(exc).strip() or type(exc).__name__
    duplicate = _DUPLICATE.search(message)
    if duplicate:
        return _duplicate_name(duplicate.group(1), file, text)
    m = _UP_POSITION.search(message)
    if m:
        line, col = at(int(m.group(1)), int(m.group(2)))
        return PDDLError(file, line, col, _in_words(_UP_POSITION.split(message)[0]))
    # No position in the message: point at the first mention of a quoted name, if any.
    names = re.findall(r"'([^'\s]+)'|\b(?:type|object|fluent|action)\s+([\w-]+)", message)
    for quoted, bare in names:
        name = (quoted or bare).lower()
        pos = strip_comments(text).lower().find(name)
        if pos >= 0:
            line, col = _line_col(text, pos)
            return PDDLError(file, line, col, message)
    return PDDLError(file, 1, 1, message)


def _offset(text: str, line: int, col: int) -> int:
    starts = [0] + [m.end() for m in re.finditer("\n", text)]
    return starts[min(max(line, 1), len(starts)) - 1] + col - 1


# With error_used_name off (PDDL's separate namespaces), unified-planning still refuses one name declared twice
# as the same kind of thing; its message names the flag, which is ours to set, not the user's.
_DUPLICATE = re.compile(r"Name (\S+) already defined!")
_DECLARING = re.compile(r"\(\s*(:predicates|:types|:constants|:objects|:functions)\b")


def _duplicate_name(name: str, file: str, text: str) -> PDDLError:
    """The error for a name declared twice in one of PDDL's namespaces, at its second declaration."""
    clean = strip_comments(text).lower()
    word = re.compile(r"(?<![\w?\-])" + re.escape(name) + r"(?![\w\-])")
    for section in _DECLARING.finditer(clean):
        end = normalise.closing(clean, section.start()) or len(clean)
        hits = [m.start() for m in word.finditer(clean, section.end(), end)]
        if len(hits) > 1:
            line, col = _line_col(text, hits[1])
            what = section.group(1).removeprefix(":").rstrip("s")
            return PDDLError(file, line, col, f"{name} is declared twice in :{what}s")
    actions = [m.start() for m in re.finditer(r"\(\s*:action\s+" + re.escape(name) + r"(?![\w\-])", clean)]
    if len(actions) > 1:
        line, col = _line_col(text, actions[1])
        return PDDLError(file, line, col, f"action {name} is declared twice")
    first = word.search(clean)
    line, col = _line_col(text, first.start() if first else 0)
    return PDDLError(
        file,
        line,
        col,
        f"{name} is declared twice as the same kind of name (PDDL keeps predicates, actions, types and objects "
        "apart, but not two of one kind)",
    )


# unified-planning's messages (before their position), and what they mean in words.
_UP_MESSAGES = (
    (re.compile(r"Undefined parameter's type: ([^\s.]+)"), "type {0} is not declared in the domain's :types"),
    (
        re.compile(r"Found invalid expression: (\?[^\s.]+)"),
        "parameter {0} is not declared in the action's :parameters",
    ),
    (
        re.compile(r"Found invalid expression: ([^\s]+?)\.?\s+From"),
        "object {0} is not declared (not in the problem's :objects nor the domain's :constants)",
    ),
    (
        re.compile(r"fluent: (\S+) has arity (\d+) but (\d+) parameters were passed"),
        "predicate {0} takes {1} argument(s), got {2}",
    ),
    (
        re.compile(r"Not able to handle: (.*?)\s+found(?:\s+at)?\s*$", re.DOTALL),
        "cannot read {0}: an undeclared predicate or a malformed expression",
    ),
)


def _in_words(detail: str) -> str:
    """unified-planning's message text, said in words (or tidied: no stray "Error from" tail)."""
    for pattern, words in _UP_MESSAGES:
        m = pattern.search(detail)
        if m:
            return words.format(*m.groups())
    return re.sub(r"\s*(Error from|From|found at|at)\s*$", "", detail.strip(), flags=re.IGNORECASE).rstrip(",. ")


def _undeclared_type(name: str, file: str, text: str) -> PDDLError | None:
    """The error for a KeyError of unified-planning's type table, if ``name`` is used as a type ("- name")."""
    m = re.search(r"-\s+(" + re.escape(name) + r")(?![\w-])", strip_comments(text).lower())
    if m is None:
        return None
    line, col = _line_col(text, m.start(1))
    return PDDLError(file, line, col, f"type {name} is not declared in the domain's :types")


def _first_non_ascii(text: str, file: str) -> PDDLError | None:
    m = re.search(r"[^\x00-\x7f]", strip_comments(text))
    if m is None:
        return None
    before = re.search(r"[^\s()]*$", text[: m.start()]).group(0)
    word = before + re.match(r"[^\s()]*", text[m.start() :]).group(0)
    line, col = _line_col(text, m.start() - len(before))
    why = "PDDL names are ASCII letters, digits, '-' and '_'"
    return PDDLError(file, line, col, f"name {word!r} holds the non-ASCII character {m.group(0)!r}: {why}")


def _deepest(text: str) -> tuple[int, int]:
    """Line and column of the first parenthesis at the deepest nesting (no recursion: that is the problem)."""
    depth = best = best_pos = 0
    for m in re.finditer(r"[()]", strip_comments(text)):
        depth += 1 if m.group(0) == "(" else -1
        if depth > best:
            best, best_pos = depth, m.start()
    return _line_col(text, best_pos)


def flatten_nested_and(text: str) -> str:
    """Blank out each ``(and`` that sits directly inside another ``(and``, with its ``)``.

    Conjunction is associative, so the meaning is the same; pyparsing recurses
    a few frames per level and overflows Python's stack near 60 levels. Blanks
    keep every other character where it was, so error positions stay right.
    """
    clean = strip_comments(text).lower()
    chars = list(text)
    stack: list[tuple[bool, bool]] = []  # per open parenthesis: (is an and, blanked)
    for m in re.finditer(r"[()]", clean):
        pos = m.start()
        if m.group(0) == "(":
            head = _AND.match(clean, pos)
            blank = head is not None and bool(stack) and stack[-1][0]
            if blank:
                chars[pos : head.end()] = " " * (head.end() - pos)
            stack.append((head is not None, blank))
        elif stack and stack.pop()[1]:
            chars[pos] = " "
    return "".join(chars)


_AND = re.compile(r"\(\s*and(?=[\s()])")


# Where an undeclared feature shows in the text, to point at its line.
REQUIREMENT_KEYWORDS = {
    ":conditional-effects": ("(when", "(forall"),
    ":disjunctive-preconditions": ("(or", "(imply"),
    ":existential-preconditions": ("(exists",),
    ":universal-preconditions": ("(forall",),
    ":numeric-fluents": ("(:functions", "(increase", "(decrease", "(assign"),
    ":object-fluents": ("(:functions",),
    ":durative-actions": ("(:durative-action",),
    ":action-costs": ("(:metric", "(increase"),
}


def _requirement_for(feature: str) -> str:
    if feature in FEATURE_TO_REQUIREMENT:
        return FEATURE_TO_REQUIREMENT[feature]
    if "NUMERIC" in feature or feature.startswith(("INCREASE", "DECREASE")) or feature.endswith("_NUMBERS"):
        return ":numeric-fluents"
    return feature.lower()


def _locate(text: str, requirement: str) -> tuple[int, int] | None:
    lowered = strip_comments(text).lower()
    hits = []
    for kw in REQUIREMENT_KEYWORDS.get(requirement, ()):
        m = re.search(re.escape(kw[0]) + r"\s*" + re.escape(kw[1:]) + r"\b", lowered)
        if m:
            hits.append(m.start())
    return _line_col(text, min(hits)) if hits else None


def _costs_only(problem: Problem) -> bool:
    """Whether every numeric effect is an increase of total-cost and no condition or value reads a changing number."""
    from pipeline.pddl.ground import TOTAL_COST

    fluents_of = problem.environment.free_vars_extractor.get
    for action in problem.actions:
        for eff in action.effects:
            if eff.value.is_bool_constant() and eff.fluent.type.is_bool_type():
                continue
            if not (eff.is_increase() and eff.fluent.fluent().name == TOTAL_COST):
                return False
            if any(f.fluent().name == TOTAL_COST for f in fluents_of(eff.value)):
                return False
        if any(not f.type.is_bool_type() for c in action.preconditions for f in fluents_of(c)):
            return False
    return not any(not f.type.is_bool_type() for g in problem.goals for f in fluents_of(g))


def _minimises_total_cost(problem: Problem) -> bool:
    """Whether the problem's only metric is ``minimize (total-cost)`` read as an expression on the final state."""
    from pipeline.pddl.ground import TOTAL_COST

    metrics = problem.quality_metrics
    if len(metrics) != 1 or not metrics[0].is_minimize_expression_on_final_state():
        return False
    expr = metrics[0].expression
    return expr.is_fluent_exp() and expr.fluent().name == TOTAL_COST


def _check_features(problem: Problem, file: str, text: str) -> None:
    features = set(problem.kind.features)
    allowed = ALLOWED_FEATURES
    if features & COST_AS_NUMERIC_FEATURES and _costs_only(problem):
        allowed = ALLOWED_FEATURES | COST_AS_NUMERIC_FEATURES
        if _minimises_total_cost(problem):
            # unified-planning reads (:metric minimize (total-cost)) as a final-state metric, not action
            # costs, when a cost reads a function (agricola's (group_worker_cost ?w)): the same costs
            allowed = allowed | {"FINAL_VALUE"}
    for feature in sorted(features):
        if feature not in allowed:
            req = _requirement_for(feature)
            where = _locate(text, req)
            place = f"{file}:{where[0]}:{where[1]}" if where else file
            raise UnsupportedRequirementError(
                place, req, f"the PDDL uses {feature.lower().replace('_', ' ')}", SUPPORTED_REQUIREMENTS
            )


@dataclass
class PlanningTask:
    """A parsed domain and problem, and (on first use) its grounded STRIPS form."""

    domain_text: str
    problem_text: str
    domain_file: str
    problem_file: str
    problem: Problem
    _strips: StripsTask | None = field(default=None, repr=False)

    @property
    def strips(self) -> StripsTask:
        if self._strips is None:
            from pipeline.pddl.ground import StripsTask

            self._strips = StripsTask.from_up(self.problem, self.constants)
        return self._strips

    @property
    def constants(self) -> frozenset[str]:
        """Objects declared by the domain (its :constants), as opposed to the problem's :objects."""
        m = re.search(r"\(\s*:constants\b([^)]*)\)", strip_comments(self.domain_text).lower())
        if not m:
            return frozenset()
        return frozenset(t for t in m.group(1).split() if t != "-") - set(_declared_types(m.group(1)))

    @property
    def domain_name(self) -> str:
        return domain_name_of(self.domain_text)

    def without_costs(self) -> PlanningTask:
        """The same task with unit costs (``solve.unit_costs``): its ``(increase (total-cost) ...)`` effects,
        ``(= (total-cost) N)`` and ``:metric`` gone from the texts, so every planner and the validator see a
        step as costing 1 (the optimal mode then minimises length)."""
        if not self.strips.has_costs:
            return self
        return parse_task(
            unit_cost_text(self.domain_text), unit_cost_text(self.problem_text), self.domain_file, self.problem_file
        )


# (increase (total-cost) 5), (increase (total-cost) (road-length ?a ?b)), (= (total-cost) 0), (:metric ...): what
# action costs add to a text. A cost read from a function keeps the function's declaration and values (unused).
_COST_PARTS = re.compile(
    r"\(\s*increase\s+\(\s*total-cost\s*\)\s+(?:[^()\s]+|\([^()]*\))\s*\)"
    r"|\(\s*=\s*\(\s*total-cost\s*\)\s*[^()\s]+\s*\)"
    r"|\(\s*:metric\s+\w+\s+(?:\(\s*total-cost\s*\)|total-cost)\s*\)",
    re.IGNORECASE,
)


def unit_cost_text(text: str) -> str:
    """``text`` without its action-cost parts (blanked, so every other position stays where it was)."""
    clean = strip_comments(text)
    chars = list(text)
    for m in _COST_PARTS.finditer(clean):
        # an increase may be an action's whole :effect: an empty conjunction keeps the action well-formed
        keep = "(and)" if m.group(0).lstrip("( \t\n").lower().startswith("increase") else ""
        chars[m.start() : m.end()] = keep + " " * (m.end() - m.start() - len(keep))
    return "".join(chars)


def _declared_types(decl: str) -> list[str]:
    """The type names in a typed list 'a b - t c - u' (the token after each '-')."""
    toks = decl.split()
    return [toks[i + 1] for i, t in enumerate(toks[:-1]) if t == "-"]


def _reader():
    from unified_planning.io import PDDLReader

    from pipeline.pddl.up_env import environment

    env = environment()
    # PDDL keeps predicates, actions, types and objects in separate namespaces (floortile's predicate and
    # action "up", tidybot's type and object "cart"); unified-planning refuses a shared name unless this is off.
    env.error_used_name = False
    return PDDLReader(env)


def reader_text(text: str, file: str) -> Rewritten:
    """What unified-planning is given for ``text``: lower case (PDDL is case-insensitive), comments blanked,
    nested ``and`` flattened, and the legal PDDL it refuses rewritten (:mod:`pipeline.pddl.normalise`)."""
    # derived rules first, as actions the reader parses (pipeline.pddl.derived; a no-op on a problem)
    return normalise.normalise(flatten_nested_and(strip_comments(axioms_as_actions(text))).lower(), file)


def _read(reader, domain: Rewritten, problem: Rewritten | None = None) -> Problem:
    with warnings.catch_warnings():
        # error_used_name off: unified-planning warns of each shared name, which PDDL allows
        warnings.filterwarnings("ignore", message=r"Name \S+ already defined", category=UserWarning)
        if problem is None:
            return reader.parse_problem_string(domain.text)
        # A plain problem (every big one we know of) is read in linear time, into the Problem the library's
        # reader makes; any other, and any with an error, by the library's reader, which says where it is.
        # The reader is reused: what it keeps between reads comes from the domain, the same text both times.
        plain = plain_problem.read(reader, domain.text, problem.text)
        return plain if plain is not None else reader.parse_problem_string(domain.text, problem.text)


def parse_domain(domain_text: str, domain_file: str = "domain.pddl") -> Problem:
    """Parse a domain alone (a unified-planning Problem without objects or goals)."""
    domain_text = domain_text.removeprefix(BOM)  # text read by other code may still carry one
    check_declared_requirements(domain_text, domain_file)
    domain = reader_text(domain_text, domain_file)
    try:
        problem = _read(_reader(), domain)
    except Exception as exc:  # noqa: BLE001 -- unified-planning raises many unrelated types; all mean bad input
        raise _translate_up_error(exc, domain_file, domain_text, domain) from None
    _check_features(problem, domain_file, domain_text)
    return problem


def parse_task(
    domain_text: str,
    problem_text: str,
    domain_file: str = "domain.pddl",
    problem_file: str = "problem.pddl",
) -> PlanningTask:
    """Parse a domain and a problem from text. Names are case-insensitive, as in PDDL."""
    domain_text, problem_text = domain_text.removeprefix(BOM), problem_text.removeprefix(BOM)
    check_declared_requirements(domain_text, domain_file)
    domain, problem_rw = reader_text(domain_text, domain_file), reader_text(problem_text, problem_file)
    try:
        problem = _read(_reader(), domain, problem_rw)
    except Exception as exc:  # noqa: BLE001 -- as in parse_domain
        # Blame the right file: if the domain alone fails, the error is the domain's.
        parse_domain(domain_text, domain_file)
        raise _translate_up_error(exc, problem_file, problem_text, problem_rw) from None
    try:
        _check_features(problem, problem_file, problem_text)
    except UnsupportedRequirementError:
        parse_domain(domain_text, domain_file)  # raises with the domain's position if it is the domain's
        raise
    warn_domain_mismatch(domain_text, problem_text, domain_file, problem_file)
    return PlanningTask(domain_text, problem_text, domain_file, problem_file, problem)


# A cap on what the tools read: PDDL and plan files are kilobytes, so anything this large is a
# wrong path (say /dev/zero, or a model checkpoint) and reading it whole would only exhaust memory.
MAX_INPUT_BYTES = 64 * 2**20
BOM = "\ufeff"  # Notepad and some editors start UTF-8 files with it; it is not part of the text


def decode_text(data: bytes, name: str) -> str:
    """Bytes read from ``name`` as text: UTF-8, with or without a byte-order mark."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{name}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def read_capped(stream, name: str) -> str:
    """The whole of a binary stream as text, refusing more than MAX_INPUT_BYTES."""
    data = stream.read(MAX_INPUT_BYTES + 1)
    if len(data) > MAX_INPUT_BYTES:
        raise InputFileError(
            f"{name}: more than {MAX_INPUT_BYTES // 2**20} MiB, expected a PDDL or plan file (stopped reading there)"
        )
    return decode_text(data, name)


def read_text(path: str | Path) -> str:
    p = Path(path)
    try:
        with open(p, "rb") as f:
            return read_capped(f, str(p))
    except FileNotFoundError:
        raise InputFileError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise InputFileError(f"{p}: is a directory, expected a PDDL file") from None
    except PermissionError:
        raise InputFileError(f"{p}: permission denied") from None


def load_task(domain_file: str | Path, problem_file: str | Path) -> PlanningTask:
    """Parse a domain file and a problem file."""
    return parse_task(read_text(domain_file), read_text(problem_file), str(domain_file), str(problem_file))


def domain_task(domain_text: str, domain_file: str = "domain.pddl") -> StripsTask:
    """The grounded view of a domain alone: schemas, types, constants; new problems via ``instance``."""
    from pipeline.pddl.ground import StripsTask

    problem = parse_domain(domain_text, domain_file)
    return StripsTask.from_up(problem, frozenset(o.name for o in problem.all_objects))
