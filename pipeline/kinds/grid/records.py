"""make_cot for grid episodes: one checked record a step, a task-decomposition record, and preference pairs.

Each step of the oracle's episode (``Solution.data["steps"]``: its Turn and the move
chosen) becomes one SFT row: the R2C prompt of that turn and, for ``cot.style=template``,
the CoT-D answer with the parts in ``grid.parts``, or for ``plan`` the coordinates
alone. Every claim of an answer (position, target cells, direction, occupancy,
legality, distances, the move being on a shortest path) is checked against that
turn's board (:func:`pipeline.kinds.grid.cotd.check_cotd`) before the row is kept,
as the PDDL CoT is checked against the simulator; a row that fails is rejected with
the failed checks. Preference pairs: the same prompt, the kept answer chosen, and an
answer that moves into an illegal cell or onto a legal but longer path rejected.
"""

from __future__ import annotations

import random

from pipeline.io import content_hash
from pipeline.kinds.grid.cotd import check_cotd, cotd_answer, parts_of, prompt, rejected_answers
from pipeline.kinds.grid.decompose import td_answer, td_prompt
from pipeline.kinds.grid.solve import solve_episode
from pipeline.kinds.grid.state import Turn
from pipeline.records import PreferencePair, Reason, Rejection


def _steps(solution) -> list[tuple]:
    return [(Turn.from_data(s["turn"]), tuple(s["move"])) for s in (solution.data or {}).get("steps", [])]


def turn_records(problem, solution, style: str, settings: dict):
    """(turn, question, answer) for every step that passes its checks, and a rejection for each that does not."""
    grid = settings["grid"]
    fmt, parts = str(settings.get("format", "paper")), parts_of(style, grid)
    out, rejected = [], []
    if grid.decomposition and problem.data.get("subgoals"):
        out.append(
            (
                None,
                td_prompt(problem.data.get("instruction", ""), fmt),
                td_answer([tuple(s) for s in problem.data["subgoals"]], fmt),
            )
        )
    for i, (turn, move) in enumerate(_steps(solution)):
        try:
            answer = cotd_answer(turn, move, fmt, parts=parts)
        except ValueError as exc:  # the step's move is not on a shortest path of its own board
            answer, failed = None, {"move_shortest": str(exc)}
        else:
            failed = check_cotd(answer, turn, fmt)
        if failed:
            rejected.append(
                Rejection(
                    Reason.CLAIMS_CONTRADICT,
                    "; ".join(f"{k}: {v}" for k, v in failed.items()),
                    family=problem.family,
                    problem_id=problem.id,
                    info={"split": problem.split, "turn": i, "checks": failed},
                )
            )
            continue
        out.append((i, prompt(turn, grid.rules, fmt, parts=parts, unexplored=grid.unexplored), answer))
    return out, rejected


def preference_pairs(problem, records, settings: dict):
    """For each kept step record: its answer chosen, an illegal-move or longer-path answer rejected
    (``cot.preference.pairs_per_problem`` per step at most, the kind drawn from a seeded generator)."""
    grid = settings["grid"]
    fmt, style = str(settings.get("format", "paper")), str(settings.get("style", "template"))
    steps_records = [r for r in records if r.turn is not None]
    if not steps_records:
        return [], []
    # The turns are the solution's: replayed (the oracle is deterministic) rather than stored twice.
    outcome = solve_episode(problem, grid)
    if not outcome.records:
        return [], []
    steps = _steps(outcome.records[0])
    per_turn = int(settings.get("pairs_per_problem", 1))
    pairs = []
    for r in steps_records:
        if r.turn >= len(steps):
            continue
        turn, move = steps[r.turn]
        options = rejected_answers(turn, move, fmt, parts=parts_of(style, grid))
        rng = random.Random(content_hash(["grid pair", problem.id, r.turn, int(settings.get("seed", 0))]))
        rng.shuffle(options)
        for rejected_kind, text in options[:per_turn]:
            pairs.append(
                PreferencePair(
                    problem_id=problem.id,
                    family=problem.family,
                    split=problem.split,
                    length_bin=problem.length_bin,
                    style=r.style,
                    rejected_kind=rejected_kind,
                    prompt=r.messages[:-1],
                    chosen=[r.messages[-1]],
                    rejected=[{"role": "assistant", "content": text}],
                    detail={"turn": r.turn},
                )
            )
    return pairs, []
