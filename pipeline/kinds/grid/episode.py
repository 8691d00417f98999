"""Closed-loop evaluation of one grid episode: every turn the model sees the chessboard and answers its next position.

Each turn's prompt is the R2C prompt of the current :class:`~pipeline.kinds.grid.state.Turn`
(:func:`pipeline.kinds.grid.cotd.prompt`); the answer's final "next position [x, y]" is
read (:func:`pipeline.kinds.grid.cotd.read_move`) and played on the session. An
unparsable answer, a move off the board, into an obstacle or not to a neighbour is a
counted failure with its reason, never a crash; F failures or T steps end the episode.

With ``grid.subgoals=model`` the first turn asks the row to decompose the instruction
(:func:`pipeline.kinds.grid.decompose.td_prompt`); its subgoals are read and checked against
the episode's before they are used, and a wrong decomposition ends the episode as a failure
with the reason (``metrics["decomposition"]``). The reference rows answer it with the true
subgoals.

The score: ``success`` when every subgoal is done; the goal-condition success (subgoals
done / total) is the progress score; ``metrics`` holds SPL (success × shortest / max(shortest,
moves taken), the shortest being the oracle's on the full map), steps, failed moves by reason,
LLM calls, the trajectory and the boards the report draws.
"""

from __future__ import annotations

from collections import Counter

from pipeline.kinds import Episode, RowAnswer, Score
from pipeline.kinds.grid.achieve import decomposition_problem
from pipeline.kinds.grid.cotd import cotd_answer, first_wrong_line, move_line, parts_of, prompt, read_move
from pipeline.kinds.grid.decompose import read_subgoals, td_answer, td_prompt
from pipeline.kinds.grid.oracle import oracle_move, random_legal_move
from pipeline.kinds.grid.session import GridSession
from pipeline.worlds.board import encode

UNPARSABLE = "unparsable"


def cell_text(cell) -> str:
    return f"[{cell[0]}, {cell[1]}]"


class GridEpisode(Episode):
    def __init__(self, spec: dict, settings: dict):
        grid = settings["grid"]
        self.rules, self.fmt = grid.rules, str(settings.get("format", "paper"))
        # The prompt the models were trained on: the CoT-D parts of cot.style, the unexplored cells listed or not.
        self.parts = parts_of(str(settings.get("style", "template")), grid)
        self.unexplored, self.grid = grid.unexplored, grid
        self.session = GridSession(spec, grid)
        self.shortest: int | None = None  # the true task's reference length, kept when a decomposition replaces it
        # The whole house as it stands before the agent moves (a picked-up object is gone from the last one).
        self.full_board = encode(self.session.board_full())
        self.spec = spec
        self.calls = 0
        self.moves: list[str] = []
        self.first_failure: int | None = None
        self.wrong: Counter = Counter()  # first wrong line of each answered turn (or "right"), model rows only
        self.reference_row = False
        self._turn = None
        # grid.subgoals=model: the row decomposes the instruction first; decomposition: None (not asked),
        # "asked", "ok" or what is wrong with the answer.
        self.decomposing = grid.subgoals == "model"
        self.decomposition: str | None = "asked" if self.decomposing else None

    def turn(self):
        """The current turn (None once the episode is over)."""
        if self._turn is None:
            self._turn = self.session.turn()
        return self._turn

    def messages(self):
        if self.decomposing:
            return td_prompt(self.spec.get("instruction", ""), self.fmt)
        if self.decomposition not in (None, "ok"):
            return None  # a wrong decomposition ends the episode
        turn = self.turn()
        return (
            None if turn is None else prompt(turn, self.rules, self.fmt, parts=self.parts, unexplored=self.unexplored)
        )

    def feed(self, text: str) -> None:
        self.calls += 1
        if self.decomposing:
            self._decomposed(text or "")
            return
        self._judge(text or "")
        move = read_move(text or "", self.fmt)
        if move is None:
            self.moves.append("?")
            self.session.fail(UNPARSABLE)
            failed = True
        else:
            self.moves.append(cell_text(move))
            failed = self.session.move(move) is not None
        if failed and self.first_failure is None:
            self.first_failure = len(self.moves) - 1
        self._turn = None

    def _judge(self, text: str) -> None:
        """Where a model's answer first departs from the oracle's answer for the same turn (the report's "where it
        goes wrong", as benchmarks/r2c_step_errors.py counts it on the oracle's own states): its first wrong line's
        first word, or "right"."""
        if self.reference_row:
            return
        turn = self.turn()
        move = oracle_move(turn) if turn is not None else None
        if move is None:
            return
        try:
            reference = cotd_answer(turn, move, self.fmt, parts=self.parts)
        except ValueError:  # no shortest move to write an answer for
            return
        self.wrong[first_wrong_line(text, reference) or "right"] += 1

    def _decomposed(self, text: str) -> None:
        """The row's decomposition judged by what it does (:mod:`pipeline.kinds.grid.achieve`); a right one that
        differs from the episode's own is the one played, the task's goal conditions still the episode's."""
        self.decomposing = False
        subgoals = read_subgoals(text)
        problem = decomposition_problem(self.spec, subgoals, self.grid)
        self.decomposition = "ok" if problem is None else problem
        truth = [tuple(x) for x in self.spec.get("subgoals") or ()]
        if problem is None and subgoals != truth:
            self.shortest = self.session.shortest
            played = {**self.spec, "subgoals": [list(x) for x in subgoals]}
            self.session = GridSession(played, self.grid, task=truth)
            self._turn = None

    def reference_answer(self, row: str, rng):
        """The planner row's answer (the oracle on the agent's own map) or the random row's (a legal neighbour)."""
        self.reference_row = True  # its answers are no LLM calls
        if self.decomposing:  # the reference rows are given the true subgoals
            return RowAnswer(td_answer([tuple(x) for x in self.spec.get("subgoals") or ()], self.fmt), "stop")
        turn = self.turn()
        move = random_legal_move(turn, rng) if row == "random" else oracle_move(turn)
        if move is None:
            why = "no legal move" if row == "random" else "the oracle finds no path on the agent's map"
            return RowAnswer("", "stop", why)
        return RowAnswer(move_line(move, self.fmt), "stop")

    def score(self) -> Score:
        s = self.session
        total = max(1, len(self.spec.get("subgoals") or ()))
        done = int(s.subgoals_done)
        # GC: the share of the task's goal conditions that hold at the end (the env's state, not the subgoals
        # walked through); SR: the session's end, every subgoal done (the oracle's episodes have GC 1 there).
        conditions = s.conditions()
        gc = sum(c.holds for c in conditions) / len(conditions) if conditions else float(s.success)
        success = bool(s.success)
        moves = int(s.steps)  # moves asked, failed ones included (T counts them)
        shortest = self.shortest if self.shortest is not None else s.shortest
        # SPL: success weighted by shortest / max(shortest, path), the path being the moves executed (a failed
        # move goes nowhere); done without a move is a perfect score.
        longest = max(shortest, int(s.moves)) if shortest is not None else None
        spl = 0.0 if not success or longest is None else 1.0 if longest == 0 else shortest / longest
        reasons = dict(s.failure_reasons)
        if success:
            reason = None
        elif self.decomposition not in (None, "ok"):
            reason = f"decomposition: {self.decomposition}"
        elif s.unsolvable:
            reason = "unsolvable: no path to the target on the full map"
        elif s.failures >= self.rules.max_failures:
            reason = f"{s.failures} failed moves (F={self.rules.max_failures})"
        elif moves >= self.rules.max_steps:
            reason = f"out of steps (T={self.rules.max_steps})"
        else:
            reason = "the episode ended before every subgoal was done"
        metrics = {
            "goal_condition": round(gc, 4),
            "goal_conditions": [[c.text, c.holds] for c in conditions],
            "spl": round(spl, 4),
            "steps": moves,
            "moves": int(s.moves),  # executed (SPL's path)
            "actions": int(s.actions),
            "failed_moves": int(s.failures),
            "failure_reasons": reasons,
            **({"first_wrong": dict(self.wrong)} if self.wrong else {}),
            "calls": 0 if self.reference_row else self.calls,
            "subgoals_done": done,
            "subgoals": total,
            "unsolvable": bool(s.unsolvable),
            "shortest": shortest,
            "trajectory": [list(c) for c in s.trajectory],
            "start": list(s.trajectory[0]) if s.trajectory else None,
            "board": encode(s.board()) if s.trajectory else None,
            "full_board": self.full_board,
            "split": self.spec.get("layout_split"),
            "instruction": self.spec.get("instruction"),
            "targets": list(self.spec.get("target_classes") or []),
            **({"decomposition": self.decomposition} if self.decomposition is not None else {}),
        }
        return Score(
            plan=self.moves,
            valid=s.failures == 0,
            goal_reached=success,
            success=success,
            goal_fraction=gc,
            progress_score=gc,
            goal_progress_score=gc,
            scored_against="goal",
            first_invalid_step=self.first_failure,
            reason=reason,
            metrics=metrics,
        )
