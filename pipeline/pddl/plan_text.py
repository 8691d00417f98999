"""Read plans written by planners, people and language models.

Lenient (default) accepts what models actually write::

    (pick-up a)        pick-up a        pick-up(a, b)       1. (stack a b)
    Step 2: unstack b a                 0.000: (stack a b) [1]

plus blank lines, ``;`` comments and an optional ``<FINAL>...</FINAL>`` wrapper
(the last one wins, as in the paper's extraction; see ``extract_final`` for the
lenient and the paper's strict reading of it). Strict accepts only PDDL
action lines ``(name arg ...)``. A line that cannot be read is still a step: it
carries an ``error`` so the validator reports it as the first invalid step with
its index, instead of raising.

``read_answer`` is the lenient reader of a model's answer (what evaluate scores):
``parse_plan``'s lenient reading, plus it skips the lines around the plan that
cannot be actions and says which it skipped and why (``Skipped``). A line,
once its ``;`` comment and a trailing markdown line break (``\\``) are gone, is
skipped when it is

- a code fence: ```` ``` ```` or ``~~~``, with or without a language tag (```` ```pddl ````);
- a marker line: one bracketed tag, ``[PLAN]``, ``[PLAN_END]``, ``[QUERY PLAN]``,
  whose first word is no action of the domain;
- a plan wrapper: ``(plan`` (or ``(:plan``) alone, or a lone ``)``;
- prose: a line ending with ``:`` that is no action of the domain without it
  and has no ``(`` before an action name ("Here is the plan (in PDDL):"); a markdown heading (``# Plan``) without
  parentheses; or, before the first step or after the last, a sentence: a line
  without parentheses of at least three words, the first no action name of the
  domain (nor its first part: "pick" of ``pick-up``), fewer than half of them
  objects of the problem ("Note that p0 is already at l1-0.").

Anything else is a step, read or failed as ``parse_plan`` reads it. What could
be a step in the model's own words ("put a on b", "move a to b", a sentence
between two steps) stays a failed step: skipping drops only the text around
the plan, so it cannot take a bad step out of the middle of a wrong plan.
"""

from __future__ import annotations

import re
from collections.abc import Collection
from dataclasses import dataclass, field

from pipeline.errors import ConfigError

_FINAL = re.compile(r"<FINAL>(.*?)(?:</FINAL>|\Z)", re.IGNORECASE | re.DOTALL)
_COMPLETE_FINAL = re.compile(r"<FINAL>((?:(?!<FINAL>).)*?)</FINAL>", re.IGNORECASE | re.DOTALL)
# The paper's B.2.3 extractor, re.findall(r'<FINAL>((?:!<FINAL>.)*)</FINAL>', output, re.DOTALL), with the
# negative lookahead its comment describes ("no nested <FINAL> inside the capture"): as printed, "(?:!<FINAL>.)"
# matches the literal text "!<FINAL>" and would find no answer at all. Case-sensitive and greedy, as printed.
_PAPER_FINAL = re.compile(r"<FINAL>((?:(?!<FINAL>).)*)</FINAL>", re.DOTALL)
EXTRACTORS = ("lenient", "strict")  # the values of eval.extract
_TIMESTAMP = re.compile(r"^\d+(?:\.\d+)?\s*:\s*(?=\()")  # "0.000: (a b)" from temporal planners / VAL
_DURATION = re.compile(r"\s*\[\d+(?:\.\d+)?\]\s*$")
_NUMBERING = re.compile(r"^(?:step\s*)?\d+\s*[.):\-]\s*|^[-*\u2022]\s+", re.IGNORECASE)
_PAREN = re.compile(r"^\(\s*([^()\s]+)((?:\s+[^()\s]+)*)\s*\)$")
_CALL = re.compile(r"^([^()\s,]+)\s*\((.*)\)$")
_TOKEN = re.compile(r"^[A-Za-z_][\w\-]*$")
# Several PDDL actions on one line, "(a x)(b y)" or "(a x) (b y)": VAL reads them as separate steps.
_SEVERAL = re.compile(r"^\s*(?:\([^()]*\)\s*){2,}$")
_ONE = re.compile(r"\([^()]*\)")
# What read_answer skips (see the module docstring).
_FENCE = re.compile(r"^(?:```|~~~)[\w+.\-]*$")
_MARKER = re.compile(r"^\[[A-Za-z][\w \-]*\]$")
_WRAPPER = re.compile(r"^(?:\(\s*:?plan|\))$", re.IGNORECASE)
_HEADING = re.compile(r"^#{1,6}\s")
_OPENED = re.compile(r"\(\s*([^()\s]+)")  # the name after each "(": "(stack a b)" -> stack
_EMPHASIS = "*_`"  # markdown bold/italic/code around a line: "**Plan:**"
_PUNCTUATION = ".,;:!?\"'()*_`"


@dataclass(frozen=True)
class PlanStep:
    index: int  # 0-based position in the plan
    line: int  # 1-based line in the text
    raw: str
    name: str | None
    args: tuple[str, ...]
    error: str | None = None

    @property
    def text(self) -> str:
        if self.name is None:
            return self.raw
        return f"({self.name}{''.join(' ' + a for a in self.args)})"


@dataclass(frozen=True)
class Skipped:
    """A line of an answer that read_answer did not read as a step: where, what, and why."""

    line: int  # 1-based line in the answer
    text: str
    why: str


@dataclass(frozen=True)
class Answer:
    """An answer's plan as read_answer reads it: its steps and the lines it skipped."""

    steps: list[PlanStep]
    skipped: list[Skipped] = field(default_factory=list)


def extract_final(text: str, mode: str = "lenient") -> str | None:
    """The plan text of an answer's last <FINAL> block, or None when it has none.

    ``mode="lenient"`` (the default): the last complete ``<FINAL>...</FINAL>``
    block (tags in any case); with no complete block, an unterminated one (a
    generation cut off at its token limit) counts up to the end of the text. A
    complete block wins over a later stray "<FINAL>", say one the model mentions
    in prose after its answer.

    ``mode="strict"``: the paper's extractor (B.2.3): the last match of
    ``<FINAL>((?:(?!<FINAL>).)*)</FINAL>``, case-sensitive and greedy, so an
    unterminated ``<FINAL>`` is no answer and a block runs to the last
    ``</FINAL>`` before the next ``<FINAL>``.
    """
    if mode == "strict":
        matches = _PAPER_FINAL.findall(text)
        return matches[-1] if matches else None
    if mode != "lenient":
        raise ConfigError([f"eval.extract: expected one of {', '.join(EXTRACTORS)}, got {mode!r}"])
    complete = _COMPLETE_FINAL.findall(text)
    if complete:
        return complete[-1]
    blocks = _FINAL.findall(text)
    return blocks[-1] if blocks else None


def final_blocks(text: str) -> list[str]:
    """The contents of every <FINAL> block, in order (an unterminated last one runs to the end)."""
    return _FINAL.findall(text)


def strip_final(text: str) -> str:
    """The text without its <FINAL> blocks."""
    return _FINAL.sub("", text)


def _read_lenient(line: str) -> tuple[str | None, tuple[str, ...], str | None]:
    m = _PAREN.match(line.strip())
    if m:  # fast path: already a PDDL action line ("(stack a, b)": commas separate arguments too)
        return m.group(1).lower(), _words(m.group(2)), None
    s = line.strip().strip("`").strip()
    s = _TIMESTAMP.sub("", s)
    s = _NUMBERING.sub("", s)
    s = _DURATION.sub("", s).strip().rstrip(".,;").strip()
    m = _PAREN.match(s)
    if m:
        return m.group(1).lower(), _words(m.group(2)), None
    m = _CALL.match(s)
    if m:
        args = tuple(a.strip().lower() for a in m.group(2).split(",") if a.strip())
        if all(_TOKEN.match(a) for a in args):
            return m.group(1).lower(), args, None
    tokens = s.replace(",", " ").split()
    if tokens and all(_TOKEN.match(t) for t in tokens):
        return tokens[0].lower(), tuple(t.lower() for t in tokens[1:]), None
    several = len(_ONE.findall(line))
    if several > 1:  # say why, rather than only that: "(a x)(b y)" reads; mixed with other text it does not
        return None, (), f"cannot read an action from {line.strip()!r}: {several} actions mixed with other text"
    return None, (), f"cannot read an action from {line.strip()!r}"


def _words(args: str) -> tuple[str, ...]:
    if "," not in args:  # the hot path (every plan the validator reads): str.split, no regex
        return tuple(args.lower().split())
    return tuple(a for a in re.split(r"[\s,]+", args.lower()) if a)


def _read_strict(line: str) -> tuple[str | None, tuple[str, ...], str | None]:
    m = _PAREN.match(line.strip())
    if m:
        return m.group(1).lower(), tuple(m.group(2).lower().split()), None
    return None, (), f"expected a PDDL action line '(name arg ...)', got {line.strip()!r}"


def parse_plan(text: str, strict: bool = False) -> list[PlanStep]:
    """Split plan text into steps; see the module docstring for the accepted forms."""
    body = text
    first_line = 1
    if not strict:
        final = extract_final(text)
        if final is not None:
            first_line = text[: text.rfind(final)].count("\n") + 1 if final else 1
            body = final
    body = body.removeprefix("\ufeff")  # a byte-order mark (Notepad's default) is not part of the plan
    steps: list[PlanStep] = []
    reader = _read_strict if strict else _read_lenient
    for offset, raw in enumerate(body.splitlines()):
        line = raw.split(";", 1)[0]
        if not line.strip():
            continue
        for part in _split_actions(line):
            name, args, error = reader(part)
            steps.append(PlanStep(len(steps), first_line + offset, part.strip(), name, args, error))
    return steps


def read_answer(text: str, actions: Collection[str], objects: Collection[str] = (), first_line: int = 1) -> Answer:
    """The plan of an answer's <FINAL> text, read leniently past the lines that cannot be actions.

    ``actions``/``objects``: the domain's action names and the problem's objects, which tell prose from a
    step (see the module docstring). ``first_line``: the answer's line number of the text's first line, so
    that steps and skipped lines point into the whole answer.
    """
    words = _Words(actions, objects)
    lines = []  # (line number, text, why skipped or None, skipped only outside the plan)
    for offset, raw in enumerate(text.removeprefix("\ufeff").splitlines()):
        line = raw.split(";", 1)[0].strip().removesuffix("\\").rstrip()
        if line:
            lines.append((first_line + offset, line, *_skip_reason(line, words)))
    kept = [k for k, (_, _, why, _) in enumerate(lines) if why is None]
    first, last = (kept[0], kept[-1]) if kept else (len(lines), -1)
    steps: list[PlanStep] = []
    skipped: list[Skipped] = []
    for k, (number, line, why, edges_only) in enumerate(lines):
        if why is not None and not (edges_only and first < k < last):
            skipped.append(Skipped(number, line, why))
            continue
        for part in _split_actions(line):
            name, args, error = _read_lenient(part)
            steps.append(PlanStep(len(steps), number, part.strip(), name, args, error))
    return Answer(steps, skipped)


class _Words:
    """What tells prose from a step: the domain's action names (and their first parts), the problem's objects."""

    def __init__(self, actions: Collection[str], objects: Collection[str]):
        self.actions = {a.lower() for a in actions}
        # "pick" of pick-up and "pickup": a sentence starting so may be a step in the model's own words.
        self.starts = self.actions | {re.split(r"[-_]", a)[0] for a in self.actions}
        self.starts |= {re.sub(r"[-_]", "", a) for a in self.actions}
        self.objects = {o.lower() for o in objects}


def _skip_reason(line: str, words: _Words) -> tuple[str | None, bool]:
    """Why read_answer skips a (stripped, comment-free) line, or None when it is a step; and whether it is
    skipped only before the first step and after the last (a sentence between two steps stays a step)."""
    if _FENCE.match(line):
        return "code fence", False
    if _MARKER.match(line) and line[1:].split()[0].strip("]").lower() not in words.starts:  # "[stack a b]" is read
        return "marker line", False
    if _WRAPPER.match(line):
        return "plan wrapper", False
    bare = line.strip(_EMPHASIS).strip()
    # A lead-in, unless it names an action: "(stack a b):", "1. (stack a b) frees a:" stay steps.
    if bare.endswith(":") and not any(n.lower() in words.actions for n in _OPENED.findall(bare)):
        name, _, error = _read_lenient(bare[:-1])
        if error is not None or name not in words.actions:
            return "prose: a line ending with ':'", False
    if "(" in line or ")" in line:  # could be an action: read it (and fail it) rather than guess
        return None, False
    if _HEADING.match(line):
        return "prose: a markdown heading", False
    tokens = [w.strip(_PUNCTUATION).lower() for w in _NUMBERING.sub("", bare).split()]
    tokens = [w for w in tokens if w]
    if len(tokens) < 3 or tokens[0] in words.starts:
        return None, False
    if 2 * sum(w in words.objects for w in tokens) >= len(tokens):
        return None, False  # mostly objects: an action in other words ("move a to b"), not prose
    return f"prose: {len(tokens)} words, the first ({tokens[0]!r}) no action of the domain", True


def _split_actions(line: str) -> list[str]:
    """A line's actions: one, or each of "(a x)(b y)" (both readers: it is plain PDDL)."""
    if _SEVERAL.match(line):
        return _ONE.findall(line)
    return [line]


def format_plan(actions) -> str:
    """One ``(action arg ...)`` per line, the format planners write and VAL reads."""
    return "".join(f"{a}\n" for a in actions)
