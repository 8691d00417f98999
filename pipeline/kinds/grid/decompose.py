"""Task decomposition (R2C §3.2.1, the TD task): an instruction into subgoals ``(ACTION, object)``.

R2C trains one LLM on both TD and CoT-D records. A TD record's question is the household
instruction ("put the mug next to the table"), its answer the subgoals, one a line::

    1. GOTO mug
    2. PICKUP mug
    3. GOTO table
    4. PUT table

with ACTION one of :data:`pipeline.kinds.grid.state.ACTIONS` (PUT names where the carried
object goes). An LLM's subgoals are read back with :func:`read_subgoals` and judged by what they
do (:func:`pipeline.kinds.grid.achieve.decomposition_problem`) before they are used. The compact format
(``fmt="compact"``) drops the numbers and the explanation for a model trained from scratch.
"""

from __future__ import annotations

import re

from pipeline.kinds.grid.state import ACTIONS

FORMATS = ("paper", "compact")
COMPACT_SYSTEM = "Decompose."

_MEANINGS = {
    "GOTO": "go to a position adjacent to the object",
    "PICKUP": "pick the object up (the robot must be next to it and hold nothing)",
    "PUT": "put what the robot carries down next to the object",
    "OPEN": "open a door (a locked door needs its key carried)",
    "TOGGLE": "toggle the object (open or close a door)",
}


def _check_fmt(fmt: str) -> None:
    if fmt not in FORMATS:
        raise ValueError(f"fmt={fmt!r}: expected one of {', '.join(FORMATS)}")


def td_prompt(instruction: str, fmt: str = "paper", objects: list[str] | None = None) -> list[dict]:
    """System and user messages asking for the subgoals of ``instruction``; ``objects`` (optional) are the
    object names the subgoals may use (the paper restricts them to the task's objects)."""
    _check_fmt(fmt)
    if fmt == "compact":
        user = instruction if not objects else f"{instruction}\nobjects {', '.join(objects)}"
        return [{"role": "system", "content": COMPACT_SYSTEM}, {"role": "user", "content": user}]
    system = "\n".join(
        [
            "You decompose a household instruction for a robot into a sequence of subgoals.",
            "Each subgoal is one action and one object: ACTION object. The actions are:",
            *(f"- {a}: {_MEANINGS[a]}" for a in ACTIONS),
            "A robot must GOTO an object before it can PICKUP, PUT next to, OPEN or TOGGLE it.",
            'Answer with the subgoals in order, one a line, numbered: "1. GOTO mug", "2. PICKUP mug", ...',
        ]
    )
    user = [f"Instruction: {instruction}"]
    if objects:
        user.append(f"Objects you may use: {', '.join(objects)}.")
    return [{"role": "system", "content": system}, {"role": "user", "content": "\n".join(user)}]


def td_answer(subgoals: list, fmt: str = "paper") -> str:
    """The answer listing ``subgoals`` (pairs ACTION, object); ValueError for an unknown action or empty object."""
    _check_fmt(fmt)
    lines = []
    for k, sub in enumerate(subgoals, 1):
        action, obj = sub
        if action not in ACTIONS or not str(obj).strip():
            raise ValueError(f"subgoal {k} {list(sub)}: expected [ACTION, object] with ACTION one of {ACTIONS}")
        lines.append(f"{action} {obj}" if fmt == "compact" else f"{k}. {action} {obj}")
    return "\n".join(lines)


_LINE = re.compile(r"^\s*(?:(\d+)\s*[.)]\s*)?([A-Za-z]+)\s+(.+?)\s*$")


def read_subgoals(text: str) -> list[tuple[str, str]] | None:
    """The subgoals an answer lists, ``[(ACTION, object), ...]``; None when it lists none, a line is not
    ``[k.] ACTION object`` with ACTION in ACTIONS, or the numbers (when given) are not 1, 2, 3, ..."""
    out, numbers = [], []
    for line in (text or "").splitlines():
        if not line.strip():
            continue
        m = _LINE.match(line)
        if not m or m.group(2).upper() not in ACTIONS:
            return None
        numbers.append(m.group(1))
        out.append((m.group(2).upper(), m.group(3).rstrip(".")))
    if not out:
        return None
    given = [n for n in numbers if n is not None]
    if given and [int(n) for n in numbers if n is not None] != list(range(1, len(out) + 1)):
        return None  # numbered, but not every line or not 1..n in order
    return out
