"""make_cot for scene queries: one checked record a planner call and a room label, and preference pairs.

Each of the expert's planner calls (``Solution.data["calls"]``, :mod:`pipeline.kinds.scene.solve`) becomes one
SFT row: the planner prompt of what it saw (the query, the scene graph, the history, the feedback) and, for
``cot.style=template``, its reasoning and command (:func:`pipeline.kinds.scene.answers.answer_text`), for ``plan``
the command line alone. Every claim of the reasoning about the graph is checked against that call's graph
(:func:`pipeline.kinds.scene.answers.check_answer`) before the row is kept; a row that fails is rejected with the
failed claim. Each room label question becomes a row of its own, answered with the label the labeller row gave
(the prior's). Preference pairs: the same prompt, the kept answer chosen, a worse command rejected (a room not yet
explored when the target's room is known, a room of the wrong label, ...:
:func:`pipeline.kinds.scene.answers.rejected_answers`).
"""

from __future__ import annotations

import random

from pipeline.io import content_hash
from pipeline.kinds.scene.answers import answer_text, check_answer, rejected_answers
from pipeline.kinds.scene.commands import parse_answer
from pipeline.kinds.scene.episode import candidate_rooms
from pipeline.kinds.scene.labels import label_answer, label_prompt
from pipeline.kinds.scene.policies import Decision
from pipeline.kinds.scene.prompts import view_prompt
from pipeline.kinds.scene.schema import Scene
from pipeline.kinds.scene.solve import solve_query, view_of
from pipeline.records import PreferencePair, Reason, Rejection

STYLES = ("template", "plan")  # reasoning and command, or the command alone


def _command_only(text: str) -> str:
    lines = [line for line in text.splitlines() if line.strip().lower().startswith("command:")]
    return lines[-1].strip() if lines else text


def _planner_row(call: dict, fmt: str, style: str, scene: Scene):
    """(prompt, answer, failed claims or None) of one expert call."""
    view = view_of(call["view"])
    _, command = parse_answer(f"Command: {call['command']}")
    answer = answer_text(Decision(command=command, facts=call["facts"]), fmt)
    failed = check_answer(answer, view)
    if style == "plan":
        answer = _command_only(answer)
    messages = view_prompt(view, fmt, scene.graph_style)
    return view, messages, answer, failed


def turn_records(problem, solution, style: str, settings: dict):
    """(call, question, answer) for every call that passes its checks, and a rejection for each that does not."""
    scene = settings["scene"]
    fmt = str(settings.get("format", "paper"))
    out, rejected = [], []
    for i, call in enumerate((solution.data or {}).get("calls", [])):
        if call["kind"] == "label":
            if call["label"] not in candidate_rooms():
                rejected.append(
                    Rejection(
                        Reason.CLAIMS_CONTRADICT,
                        f"room label {call['label']!r} is no candidate",
                        family=problem.family,
                        problem_id=problem.id,
                        info={"call": i},
                    )
                )
                continue
            out.append((i, [*label_prompt(call["classes"], candidate_rooms(), fmt)], label_answer(call["label"], fmt)))
            continue
        _, messages, answer, failed = _planner_row(call, fmt, style, scene)
        if failed:
            rejected.append(
                Rejection(
                    Reason.CLAIMS_CONTRADICT,
                    failed,
                    family=problem.family,
                    problem_id=problem.id,
                    info={"split": problem.split, "call": i},
                )
            )
            continue
        out.append((i, messages, answer))
    return out, rejected


def preference_pairs(problem, records, settings: dict):
    """For each kept planner record: its answer chosen, a worse command rejected (``cot.preference.pairs_per_problem``
    per call at most, drawn from a seeded generator). The calls are the solution's, replayed (the expert is
    deterministic) rather than stored twice."""
    scene = settings["scene"]
    kept = [r for r in records if r.turn is not None]
    if not kept:
        return [], []
    outcome = solve_query(problem, scene)
    if not outcome.records:
        return [], []
    calls = outcome.records[0].data["calls"]
    per_call = int(settings.get("pairs_per_problem", 1))
    pairs = []
    for r in kept:
        if r.turn >= len(calls) or calls[r.turn]["kind"] != "planner":
            continue
        call = calls[r.turn]
        rng = random.Random(content_hash(["scene pair", problem.id, r.turn, int(settings.get("seed", 0))]))
        options = rejected_answers(view_of(call["view"]), call["truth"], rng, fmt=str(settings.get("format", "paper")))
        for text, why in options[:per_call]:
            pairs.append(
                PreferencePair(
                    problem_id=problem.id,
                    family=problem.family,
                    split=problem.split,
                    length_bin=problem.length_bin,
                    style=r.style,
                    rejected_kind=why.split(":")[0],
                    prompt=r.messages[:-1],
                    chosen=[r.messages[-1]],
                    rejected=[{"role": "assistant", "content": text}],
                    detail={"call": r.turn, "why": why},
                )
            )
    return pairs, []
