"""Read PDDL domains and problems with unified-planning, inside the supported fragment.

The fragment is STRIPS with typing (type hierarchies included), constants,
negative preconditions and equality. Anything else is refused with an error
that names the PDDL requirement, because the grounded simulator, the CoT
writer and the validator all assume it.

Errors carry FILE:LINE:COL. unified-planning reports syntax errors through
pyparsing (with line and column) and unknown names through SyntaxError with the
position in its message; both are turned into :class:`PDDLError`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from pipeline.errors import InputFileError, PDDLError, UnsupportedRequirementError

if TYPE_CHECKING:  # unified-planning is imported lazily: it is slow to import.
    from unified_planning.model import Problem

    from pipeline.pddl.ground import StripsTask

SUPPORTED_REQUIREMENTS = frozenset({":strips", ":typing", ":negative-preconditions", ":equality"})

# unified-planning ProblemKind features that the fragment allows.
ALLOWED_FEATURES = frozenset(
    {"ACTION_BASED", "FLAT_TYPING", "HIERARCHICAL_TYPING", "NEGATIVE_CONDITIONS", "EQUALITIES"}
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
    "TRAJECTORY_CONSTRAINTS": ":constraints",
    "STATE_INVARIANTS": ":constraints",
    "HIERARCHICAL": ":hierarchy (HDDL)",
}

_COMMENT = re.compile(r";[^\n]*")
_REQUIREMENTS = re.compile(r"\(\s*:requirements\b([^)]*)\)", re.IGNORECASE)
_UP_POSITION = re.compile(r"line:?\s*(\d+),?\s*col:?\s*(\d+)", re.IGNORECASE)


def domain_name_of(domain_text: str) -> str:
    """The name in ``(define (domain NAME) ...)``, lower case ("domain" when there is none)."""
    m = re.search(r"\(\s*domain\s+([^\s()]+)", strip_comments(domain_text), re.IGNORECASE)
    return m.group(1).lower() if m else "domain"


def strip_comments(text: str) -> str:
    """Blank out `;` comments, keeping every other character where it was (positions stay valid)."""
    return _COMMENT.sub(lambda m: " " * len(m.group(0)), text)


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
            raise UnsupportedRequirementError(f"{file}:{line}:{col}", req, "declared in :requirements")


def _translate_up_error(exc: Exception, file: str, text: str) -> PDDLError:
    """Turn whatever unified-planning raised into FILE:LINE:COL: message."""
    try:
        import pyparsing
    except ImportError:  # pragma: no cover - pyparsing comes with unified-planning
        pyparsing = None
    if pyparsing is not None and isinstance(exc, pyparsing.ParseBaseException):
        msg = exc.msg
        found = text[exc.loc : exc.loc + 20].split("\n")[0].strip()
        if found and "found" not in msg:
            msg = f"{msg}, found '{found}'"
        return PDDLError(file, exc.lineno, exc.col, msg)
    message = str(exc).strip() or type(exc).__name__
    m = _UP_POSITION.search(message)
    if m:
        detail = _UP_POSITION.split(message)[0]
        detail = re.sub(r"\s*(found )?at\s*$", "", detail).strip().rstrip(",")
        detail = detail.replace("Not able to handle:", "cannot read (undeclared name or malformed expression):")
        return PDDLError(file, int(m.group(1)), int(m.group(2)), detail)
    # No position in the message: point at the first mention of a quoted name, if any.
    names = re.findall(r"'([^'\s]+)'|\b(?:type|object|fluent|action)\s+([\w-]+)", message)
    for quoted, bare in names:
        name = (quoted or bare).lower()
        pos = strip_comments(text).lower().find(name)
        if pos >= 0:
            line, col = _line_col(text, pos)
            return PDDLError(file, line, col, message)
    return PDDLError(file, 1, 1, message)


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


def _check_features(problem: Problem, file: str, text: str) -> None:
    for feature in sorted(problem.kind.features):
        if feature not in ALLOWED_FEATURES:
            req = _requirement_for(feature)
            where = _locate(text, req)
            place = f"{file}:{where[0]}:{where[1]}" if where else file
            raise UnsupportedRequirementError(place, req, f"the PDDL uses {feature.lower().replace('_', ' ')}")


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


def _declared_types(decl: str) -> list[str]:
    """The type names in a typed list 'a b - t c - u' (the token after each '-')."""
    toks = decl.split()
    return [toks[i + 1] for i, t in enumerate(toks[:-1]) if t == "-"]


def _reader():
    from unified_planning.io import PDDLReader

    return PDDLReader()


def parse_domain(domain_text: str, domain_file: str = "domain.pddl") -> Problem:
    """Parse a domain alone (a unified-planning Problem without objects or goals)."""
    check_declared_requirements(domain_text, domain_file)
    try:
        problem = _reader().parse_problem_string(domain_text.lower())
    except Exception as exc:  # noqa: BLE001 -- unified-planning raises many unrelated types; all mean bad input
        raise _translate_up_error(exc, domain_file, domain_text) from None
    _check_features(problem, domain_file, domain_text)
    return problem


def parse_task(
    domain_text: str,
    problem_text: str,
    domain_file: str = "domain.pddl",
    problem_file: str = "problem.pddl",
) -> PlanningTask:
    """Parse a domain and a problem from text. Names are case-insensitive, as in PDDL."""
    check_declared_requirements(domain_text, domain_file)
    try:
        problem = _reader().parse_problem_string(domain_text.lower(), problem_text.lower())
    except Exception as exc:  # noqa: BLE001 -- as in parse_domain
        # Blame the right file: if the domain alone fails, the error is the domain's.
        parse_domain(domain_text, domain_file)
        raise _translate_up_error(exc, problem_file, problem_text) from None
    try:
        _check_features(problem, problem_file, problem_text)
    except UnsupportedRequirementError:
        parse_domain(domain_text, domain_file)  # raises with the domain's position if it is the domain's
        raise
    return PlanningTask(domain_text, problem_text, domain_file, problem_file, problem)


def read_text(path: str | Path) -> str:
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputFileError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise InputFileError(f"{p}: is a directory, expected a PDDL file") from None
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def load_task(domain_file: str | Path, problem_file: str | Path) -> PlanningTask:
    """Parse a domain file and a problem file."""
    return parse_task(read_text(domain_file), read_text(problem_file), str(domain_file), str(problem_file))


def domain_task(domain_text: str, domain_file: str = "domain.pddl") -> StripsTask:
    """The grounded view of a domain alone: schemas, types, constants; new problems via ``instance``."""
    from pipeline.pddl.ground import StripsTask

    problem = parse_domain(domain_text, domain_file)
    return StripsTask.from_up(problem, frozenset(o.name for o in problem.all_objects))
