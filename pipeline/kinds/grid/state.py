"""One low-level planning turn (R2C §3.1.3) and the game's rules: what prompts, answers and checks are made of.

A :class:`Turn` is what the agent knows when it is asked for its next position:
the board (the explored map through the environment filter), its own cell, the
current subgoal ``(ACTION, object class)``, the last ``history`` cells it moved
to, and how many steps and failed moves it has used. It is built by the session
(:mod:`pipeline.kinds.grid.session`) from MiniGrid's partial views only, and kept
in every solution step, so make_cot builds and checks its records from it alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.worlds.board import Board, Cell, decode, encode

ACTIONS = ("GOTO", "PICKUP", "PUT", "OPEN", "TOGGLE")


@dataclass(frozen=True)
class Turn:
    board: Board
    agent: Cell
    subgoal: tuple[str, str]  # (ACTION, object class), the object as the board names it
    history: tuple[Cell, ...] = ()  # the last successful moves' cells, oldest first
    step: int = 0
    failures: int = 0
    carrying: str | None = None  # the class of what the agent holds
    subgoals: tuple[tuple[str, str], ...] = field(default=())  # the whole decomposition, for the prompt

    @property
    def target(self) -> str:
        return self.subgoal[1]

    def target_cells(self) -> list[Cell]:
        return self.board.cells_of(self.target)

    def to_data(self) -> dict:
        return {
            "board": encode(self.board),
            "agent": list(self.agent),
            "subgoal": list(self.subgoal),
            "history": [list(c) for c in self.history],
            "step": self.step,
            "failures": self.failures,
            "carrying": self.carrying,
            "subgoals": [list(s) for s in self.subgoals],
        }

    @classmethod
    def from_data(cls, data: dict) -> Turn:
        return cls(
            board=decode(data["board"]),
            agent=tuple(data["agent"]),
            subgoal=tuple(data["subgoal"]),
            history=tuple(tuple(c) for c in data.get("history", ())),
            step=int(data.get("step", 0)),
            failures=int(data.get("failures", 0)),
            carrying=data.get("carrying"),
            subgoals=tuple(tuple(s) for s in data.get("subgoals", ())),
        )
