"""Find the PDDL domain in an LLM answer: a ```pddl fence, any fence with a domain, or a bare (define (domain ...)
block."""

from __future__ import annotations

import re

from pipeline.errors import ExtractionError

_FENCE = re.compile(r"```[ \t]*([A-Za-z]*)[ \t]*\n(.*?)(?:```|\Z)", re.DOTALL)
_DEFINE = re.compile(r"\(\s*define\s*\(\s*domain\b", re.IGNORECASE)


def _balanced_from(text: str, start: int) -> str | None:
    depth = 0
    in_comment = False
    for i in range(start, len(text)):
        c = text[i]
        if in_comment:
            in_comment = c != "\n"
            continue
        if c == ";":
            in_comment = True
        elif c == "(":
            depth += 1
        elif c == ")":
            depth -= 1
            if depth == 0:
                return text[start : i + 1]
    return None


def extract_domain(answer: str, finish_reason: str = "stop") -> str:
    """The last complete domain in the answer; ExtractionError says why there is none."""
    candidates = [body for lang, body in _FENCE.findall(answer) if _DEFINE.search(body)]
    candidates.append(answer)  # a bare block anywhere in the text
    for source in reversed(candidates):
        starts = [m.start() for m in _DEFINE.finditer(source)]
        for start in reversed(starts):
            block = _balanced_from(source, start)
            if block is not None:
                return block.strip() + "\n"
    if _DEFINE.search(answer):
        cut = " (the answer hit the token limit)" if finish_reason == "length" else ""
        raise ExtractionError(f"truncated domain: the (define (domain ...) block never closes{cut}")
    raise ExtractionError("no PDDL domain in the answer: expected a ```pddl block with (define (domain ...)")
