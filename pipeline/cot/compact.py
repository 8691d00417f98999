"""The compact problem format (``cot.format=compact``): the same problem and plan in tens of tokens.

The paper's B.2.3 prompt spells out the domain's predicates and actions and
runs to thousands of tokens; a model trained from scratch on a CPU cannot
afford that, and needs none of it to learn one domain. The compact format
keeps what defines the problem, the initial state and the goal as PDDL atoms,
under a one-line system prompt::

    system: Plan.
    user:   init: (arm-empty) (clear a) (on a b) (on-table b)
            goal: (on b a) (on-table a)

The answer ends, as in the paper's format, with the plan in ``<FINAL>`` tags,
so the same extractors and validator score it. What comes before the plan is
the style's (``cot.style``):

- ``plan``: nothing; the answer is the plan (this style also answers the paper's prompt);
- ``symbolic``: a state trace, one line per action with what it changes:
  ``(unstack a b) +(clear b) +(holding a) -(arm-empty) -(clear a) -(on a b)``;
- ``template``: the same lines, each first naming the preconditions it checked:
  ``(unstack a b) if (arm-empty) (clear a) (on a b) then +(clear b) ...``
  (a template explanation in a small model's budget).

Both traces are computed from the domain, so they are true by construction;
make_cot still reads every answer's plan back and replays it.
"""

from __future__ import annotations

from pipeline.cot.template import assemble
from pipeline.pddl.ground import StripsTask, format_atom
from pipeline.pddl.plan_text import parse_plan
from pipeline.pddl.validate import simulate

SYSTEM = "Plan."  # a token or two: every row carries it, and a model trained from scratch needs no instruction
STYLES = ("plan", "symbolic", "template")  # the cot.style values with a compact answer
FORMATS = ("paper", "compact")  # the values of cot.format
# In make_cot's and evaluate's keys with the format: bump it when the prompt or answer text changes, so that
# records and answers cached for the old text are made again (no code is hashed).
VERSION = 2


def format_key(fmt: str) -> dict:
    """What a cache key says of the format: nothing for the paper's (keys made before cot.format existed stay
    the same), else the format and its VERSION."""
    return {} if fmt == "paper" else {"format": fmt, "format_version": VERSION}


def _by_object(atom) -> tuple:
    """Atoms grouped by the objects they are about, in name order: a block's facts sit together, at about the
    same place in every problem (a small model finds them by position more easily than by content)."""
    predicate, args = atom
    return (tuple(args), predicate)


def compact_chat(task: StripsTask) -> list[dict[str, str]]:
    """System and user messages of the compact prompt for one problem."""
    init = " ".join(format_atom(a) for a in sorted(task.init_atoms, key=_by_object))
    goal = [format_atom(a) for a in sorted(task.goal_pos, key=_by_object)]
    goal += [f"(not {format_atom(a)})" for a in sorted(task.goal_neg, key=_by_object)]
    return [{"role": "system", "content": SYSTEM}, {"role": "user", "content": f"init: {init}\ngoal: {' '.join(goal)}"}]


def plan_answer(plan: list[str]) -> str:
    """The answer with no reasoning: the plan in <FINAL> tags (``cot.style=plan`` in either format)."""
    return assemble("", plan).lstrip()


def compact_answer(task: StripsTask, plan: list[str], style: str) -> str:
    """The assistant answer for ``plan`` in a compact style. The traces replay the plan, so for them a plan that
    does not apply is a ValueError; the plan style writes the plan as it is (make_cot validates every answer)."""
    if style not in STYLES:
        raise ValueError(f"cot.style={style!r} has no compact answer; compact styles: {', '.join(STYLES)}")
    if style == "plan":
        return plan_answer(plan)
    states = simulate(task, plan)  # ValueError names the first step that does not apply
    lines = []
    for k, (text, step) in enumerate(zip(plan, parse_plan("\n".join(plan), strict=True), strict=False)):
        before, after = states[k], states[k + 1]
        changes = [f"+{a}" for a in task.state_strings(after & ~before)]
        changes += [f"-{a}" for a in task.state_strings(before & ~after)]
        if style == "template":
            checked = " ".join(task.state_strings(task.instantiate(step.name, step.args).pre))
            lines.append(f"{text} if {checked} then {' '.join(changes)}")
        else:
            lines.append(f"{text} {' '.join(changes)}")
    return assemble("\n".join(lines), plan)
