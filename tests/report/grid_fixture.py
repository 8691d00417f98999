"""Synthetic grid episodes for the report tests: 2 rows (sft, random) x 3 problems, metrics written by hand.

The numbers are chosen so the expected means are easy to count (see EXPECTED): sft solves p1 and p2, random
only p2; p1 and p2 are seen-family house episodes, p3 an unseen-family BabyAI one.
"""

from __future__ import annotations

import numpy as np

from pipeline.records import EvalAnswer
from pipeline.worlds.board import CLASS0, FREE, OBSTACLE, UNEXPLORED, Board, encode

CLASSES = ("mug", "table", "red closed door")
W, F, M, T, D = OBSTACLE, FREE, CLASS0, CLASS0 + 1, CLASS0 + 2
FULL = Board(
    np.array(
        [
            [W, W, W, W, W, W, W],
            [W, F, F, T, T, F, W],
            [W, F, M, F, F, F, D],
            [W, F, F, F, F, F, W],
            [W, W, W, W, W, W, W],
        ],
        dtype=np.int16,
    ),
    CLASSES,
)
EXPLORED = Board(np.where(np.arange(7)[None, :] >= 5, UNEXPLORED, FULL.cells).astype(np.int16), CLASSES)

PROBLEMS = {  # problem -> (family, family split, length bin, layout split, instruction)
    "p1": ("house", "seen", "1-8", "train-layouts", "pick up the mug"),
    "p2": ("house", "seen", "1-8", "eval-layouts", "go to the table"),
    "p3": ("babyai_goto", "unseen", "9-16", "eval-layouts", "open the red door"),
}
# row -> problem -> (success, goal_condition, spl, steps, failed moves, reasons, calls, completion, prompt tokens)
EPISODES = {
    "sft": {
        "p1": (True, 1.0, 0.8, 5, 1, {"unparsable": 1}, 6, 60, 600),
        "p2": (True, 1.0, 1.0, 3, 0, {}, 3, 30, 300),
        "p3": (False, 0.5, 0.0, 20, 10, {"occupied by table": 7, "unparsable": 3}, 30, 300, 3000),
    },
    "random": {
        "p1": (False, 0.0, 0.0, 12, 4, {"occupied by table": 3, "off the board": 1}, 0, 0, 0),
        "p2": (True, 1.0, 0.25, 12, 2, {"not a neighbour": 2}, 0, 0, 0),
        "p3": (False, 0.5, 0.0, 30, 10, {"occupied by table": 10}, 0, 0, 0),
    },
}
KINDS = {"sft": ("stage", "plain"), "random": ("planner", "random")}
TRAJECTORY = [[4, 2], [4, 3], [4, 4], [3, 4]]  # the cells visited: the start [4, 2], two moves right, one up


def answer(model: str, pid: str, **metrics_override) -> EvalAnswer:
    family, split, length_bin, layouts, instruction = PROBLEMS[pid]
    success, gc, spl, steps, failed, reasons, calls, tokens, prompt = EPISODES[model][pid]
    kind, baseline = KINDS[model]
    metrics = {
        "goal_condition": gc,
        "spl": spl,
        "steps": steps,
        "actions": steps * 2,
        "failed_moves": failed,
        "failure_reasons": dict(reasons),
        "calls": calls,
        "subgoals_done": int(gc * 2),
        "subgoals": 2,
        "unsolvable": False,
        "shortest": 4,
        "trajectory": [list(c) for c in TRAJECTORY],
        "start": [4, 2],
        "board": encode(EXPLORED),
        "full_board": encode(FULL),
        "split": layouts,
        "instruction": instruction,
    }
    metrics.update(metrics_override)
    return EvalAnswer(
        plan=[],
        valid=True,
        goal_reached=success,
        success=success,
        goal_fraction=gc,
        progress_score=gc,
        goal_progress_score=gc,
        scored_against="goal",
        first_invalid_step=None,
        reason=None,
        metrics=metrics,
        problem_id=pid,
        family=family,
        family_split=split,
        task_type="navigation",
        length_bin=length_bin,
        reference_length=4,
        model=model,
        model_kind=kind,
        baseline=baseline,
        sample=0,
        output="next position [3, 4]",
        tokens=tokens,
        prompt_tokens=prompt,
        finish_reason="stop",
    )


def answers() -> list[EvalAnswer]:
    return [answer(model, pid) for model in EPISODES for pid in PROBLEMS]


def pddl_answer(model: str = "sft", pid: str = "bw-1") -> EvalAnswer:
    """A PDDL answer: its metrics hold only the answer reader."""
    return EvalAnswer(
        plan=["(pick-up a)"],
        valid=True,
        goal_reached=True,
        success=True,
        goal_fraction=1.0,
        progress_score=1.0,
        goal_progress_score=1.0,
        scored_against="target",
        first_invalid_step=None,
        reason=None,
        metrics={"extract": "strict"},
        problem_id=pid,
        family="bw_classic",
        family_split="seen",
        task_type="stack",
        length_bin="0-10",
        reference_length=1,
        model=model,
        model_kind="stage",
        baseline="plain",
        sample=0,
        output="<FINAL>(pick-up a)</FINAL>",
        tokens=20,
        prompt_tokens=50,
        finish_reason="stop",
    )
