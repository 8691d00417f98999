"""The R2C low-level planning prompt and its Chain-of-Thought Decision answers, with a checker of every claim.

R2C §3.1.3 asks an LLM, one turn at a time, for the agent's next board cell given the game
rules, the chessboard, the current subgoal, the agent's cell and its last moves. §3.2.2 trains
it to answer in four linked parts before the move (CoT-D):

1. key information extraction: the agent's cell, the target and the cells it occupies;
2. direction judgment: where the target (or, unseen, the nearest frontier) lies from the agent;
3. target prediction: the cell the agent heads to (next to the target, or at the frontier);
4. selection analysis: each of the four neighbours, its direction, what is there, whether the
   move is legal, its shortest-path distance to the goal cells, and why it is taken or not;

then ``So the next position is [x, y].``. ``parts`` picks the parts (the paper's Table 2
ablations: ``()`` is coordinates only, without ``"selection"`` no selection analysis).

Every answer is written from :func:`facts`, computed on the turn's own board, and :func:`check_cotd` parses every claim
of an answer back and
compares it with those facts, so make_cot keeps only answers whose every statement is true
(and a flipped claim, a wrong direction word or distance, is caught). The goal cells and
distances are the oracle's (:func:`pipeline.kinds.grid.oracle.plan`): the cells the subgoal can
be done from once its object is seen and reachable ("target"), else the frontier, the known
free cells next to unexplored ones ("frontier").

Two formats: ``paper`` (the sentences above, for pretrained LLMs) and ``compact`` (the same
claims in a few tokens a line, for a tiny model trained from scratch)::

    at 4,6 target plate 5,3      the agent's cell, the target and its cells ("unseen": none yet)
    dir 5,3 leftdown             the nearest target cell (unseen: frontier cell) and its direction
    near 5,4                     the goal cell headed for ("explore 2,5" while exploring)
    up 3,6 free 4                each neighbour: cell, what is there, its distance ("-": no known
    left 4,5 table x             path) or "x" for an illegal move
    next 5,6                     the move, always last

The prompt lists the unexplored cells with the board (``unexplored=all``): the board text
leaves free and unexplored cells alike unlisted, and a move into an unexplored cell is a
failed move, so without them a model could not tell a legal move from an illegal one. It
costs tokens on large, little-explored boards (about 2x at 25x25 early on); ``unexplored=edge``
lists only those next to the known floor (a legal move and the distances to the frontier
depend on no other), a few dozen cells where a 14x14 house early on has over a hundred.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import numpy as np

from pipeline.kinds.grid.chessboard import board_text, cells_text
from pipeline.kinds.grid.oracle import plan, target_cells
from pipeline.kinds.grid.schema import Grid, Rules
from pipeline.kinds.grid.state import Turn
from pipeline.worlds.board import FREE, UNEXPLORED, Board, Cell, direction
from pipeline.worlds.moves import illegal_reason
from pipeline.worlds.paths import distance, distance_map, passable_mask

ALL_PARTS = ("extraction", "direction", "prediction", "selection")
FORMATS = ("paper", "compact")
COMPACT_SYSTEM = "Move."  # one token or two: every compact row carries it
# The checks check_cotd reports, in the order it runs them (record fields and stats use these names).
CHECKS = (
    "format",
    "position",
    "target",
    "target_cells",
    "mode",
    "direction",
    "prediction",
    "candidates",
    "occupancy",
    "legality",
    "distance",
    "decision",
    "move",
    "move_legal",
    "move_shortest",
)
REJECTED_KINDS = ("illegal", "longer")

# What a candidate cell holds, as an answer states it.
OFF, UNSEEN, OCCUPIED, FREE_CELL, PASSABLE = "off", "unexplored", "occupied", "free", "passable"


# ---- facts: what the answers say and the checker compares with -------------------------------------------
@dataclass(frozen=True)
class Candidate:
    """One of the four neighbours of the agent as the board has it."""

    move: str  # up / down / left / right (board.MOVES)
    cell: Cell
    status: str  # OFF | UNSEEN | OCCUPIED | FREE_CELL | PASSABLE
    name: str | None  # the class there (OCCUPIED: 'obstacle' or a class; PASSABLE: a door)
    legal: bool
    distance: int | None  # steps to the nearest goal cell; None when illegal or no known path


@dataclass(frozen=True)
class Facts:
    mode: str  # "target": heading to a cell next to the seen target; "frontier": exploring
    targets: tuple[Cell, ...]  # every cell of the target class on the board (row by row)
    goals: frozenset[Cell]  # the goal cells distances are counted to
    dist: np.ndarray  # distance_map(board, goals)
    candidates: tuple[Candidate, ...]  # the four neighbours, in MOVES order
    best: int | None  # the least distance of a legal neighbour; None when no neighbour leads to a goal

    @property
    def shortest(self) -> tuple[Cell, ...]:
        """The legal neighbours on a shortest path to the goal cells."""
        return tuple(c.cell for c in self.candidates if c.legal and c.distance is not None and c.distance == self.best)

    def candidate(self, cell: Cell) -> Candidate | None:
        return next((c for c in self.candidates if c.cell == cell), None)


def _candidate(board: Board, move: str, cell: Cell, dist: np.ndarray) -> Candidate:
    if not board.inside(cell):
        return Candidate(move, cell, OFF, None, False, None)
    code = board.code(cell)
    if code == UNEXPLORED:
        return Candidate(move, cell, UNSEEN, None, False, None)
    if code == FREE:
        return Candidate(move, cell, FREE_CELL, None, True, distance(dist, cell))
    name = board.name(cell)
    if board.passable(cell):
        return Candidate(move, cell, PASSABLE, name, True, distance(dist, cell))
    return Candidate(move, cell, OCCUPIED, name, False, None)


def facts(turn: Turn) -> Facts:
    """The turn's goal cells, distances and four candidate moves: exactly what the oracle decides on
    (:func:`pipeline.kinds.grid.oracle.plan`), so a record is checked against the computation that chose its move."""
    board, agent = turn.board, turn.agent
    mode, goals, dist = plan(turn)
    cands = tuple(_candidate(board, m, n, dist) for m, n in board.neighbours(agent))
    dists = [c.distance for c in cands if c.legal and c.distance is not None]
    return Facts(
        mode, tuple(target_cells(board, turn.target)), frozenset(goals), dist, cands, min(dists) if dists else None
    )


def _manhattan(a: Cell, b: Cell) -> int:
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def nearest_target(turn: Turn, f: Facts) -> Cell:
    """The target cell the direction judgment names: the nearest to the agent (Manhattan), first row by row."""
    return min(f.targets, key=lambda c: (_manhattan(turn.agent, c), c))


def predicted_cell(board: Board, f: Facts, move: Cell) -> Cell:
    """The goal cell a move heads to: the one nearest to it (fewest steps, then first row by row)."""
    dist = distance_map(board, {move})
    reach = [(d, g) for g in f.goals if (d := distance(dist, g)) is not None]
    if not reach:
        raise ValueError(f"no goal cell can be reached from {list(move)}")
    return min(reach)[1]


def _is_nearest_goal(board: Board, f: Facts, cell: Cell) -> bool:
    """Whether a cell is a goal cell that a shortest move reaches in ``best`` steps (what a prediction claims)."""
    if cell not in f.goals or f.best is None:
        return False
    dist = distance_map(board, {cell})
    return any(distance(dist, m) == f.best for m in f.shortest)


def direction_cell(turn: Turn, f: Facts) -> Cell:
    """The cell the direction judgment is about: the nearest target cell, or when the target is unseen the
    frontier cell the first shortest move heads to."""
    if f.targets:
        return nearest_target(turn, f)
    return predicted_cell(turn.board, f, f.shortest[0])


# ---- the prompt -------------------------------------------------------------------------------------------
def unexplored_listed(board: Board, unexplored: str) -> np.ndarray:
    """The unexplored cells the prompt lists (a mask): ``all`` of them; ``edge``, those 4-adjacent to a known passable
    cell (every unexplored neighbour of the agent is one, and the frontier is next to them: what a move and the
    distances to the frontier depend on; the unseen rest of the house lies beyond them); ``none``."""
    hidden = board.cells == UNEXPLORED
    if unexplored == "all" or unexplored == "none":
        return hidden if unexplored == "all" else np.zeros_like(hidden)
    known = passable_mask(board) & ~hidden
    near = np.zeros_like(hidden)
    near[1:] |= known[:-1]
    near[:-1] |= known[1:]
    near[:, 1:] |= known[:, :-1]
    near[:, :-1] |= known[:, 1:]
    return hidden & near


def _board_text(board: Board, fmt: str, unexplored: str) -> str:
    """The board's occupancy coordinate sets (chessboard.board_text) and the unexplored cells
    :func:`unexplored_listed` keeps as one more set: free and unexplored cells are both unlisted there, and a move
    into an unexplored cell is a failed move, so a model must be told which is which."""
    text = board_text(board, fmt=fmt)
    rows, cols = np.nonzero(unexplored_listed(board, unexplored))
    if len(rows):
        text += "\n" + cells_text(
            "unexplored", [(int(r) + 1, int(c) + 1) for r, c in zip(rows, cols, strict=False)], fmt
        )
    return text.strip("\n")


def _c(cell: Cell) -> str:
    return f"[{cell[0]}, {cell[1]}]"


def _cc(cell: Cell) -> str:
    return f"{cell[0]},{cell[1]}"


def _check_fmt(fmt: str, parts: tuple[str, ...]) -> tuple[str, ...]:
    if fmt not in FORMATS:
        raise ValueError(f"fmt={fmt!r}: expected one of {', '.join(FORMATS)}")
    unknown = [p for p in parts if p not in ALL_PARTS]
    if unknown:
        raise ValueError(f"parts: unknown {unknown}; expected some of {', '.join(ALL_PARTS)}")
    return tuple(p for p in ALL_PARTS if p in parts)  # the paper's order, whatever order was given


def parts_of(style: str, grid: Grid) -> tuple[str, ...]:
    """The CoT-D parts answers are written with and prompts ask for (conf/grid ``parts``): none for
    ``cot.style=plan``."""
    return () if style == "plan" else tuple(grid.parts or ALL_PARTS)  # an empty list: every part


_ANSWER_FORMS = {
    "extraction": 'key information extraction: "The current position of the agent is [x, y], and the target is '
    'OBJECT, which is located at {[x, y], ...}." (or "which has not been seen yet, so the agent '
    'explores.")',
    "direction": 'direction judgment: "The target is at [x, y], which is on the DIRECTION of the agent." (the '
    'nearest target cell; when the target has not been seen, "The nearest frontier is at [x, y], '
    '...")',
    "prediction": 'target prediction: "Based on the chessboard analysis, the target is likely located near '
    '[x, y]." (the cell to head for)',
    "selection": 'selection analysis, one line for each of the four adjacent positions: "[x, y]: This position is '
    "on the DIRECTION of the agent, <free / occupied by OBJECT / unexplored / off the board>, "
    '<legal / illegal>, <N steps from the target>, <taken / not taken> because ..."',
}


# What reaching a subgoal means, in the prompt: only moves are asked for; interactions happen once adjacent.
_SUBGOAL_AIMS = {
    "GOTO": "reach a position adjacent to the {obj}",
    "PICKUP": "reach a position adjacent to the {obj}; it is then picked up for you",
    "OPEN": "reach a position adjacent to the {obj}; it is then opened for you",
    "TOGGLE": "reach a position adjacent to the {obj}; it is then toggled for you",
    "PUT": "reach a position next to a free position beside the {obj}, where what the robot carries is put down",
}


def _rules_text(rows: int, cols: int, rules: Rules, unexplored: str) -> str:
    lines = (
        "You are playing a chess game: you move a robot across a chessboard that maps a house.",
        f"The chessboard has {rows} rows and {cols} columns (board size W = {rows}x{cols}).",
        (
            "Coordinate system: the top left grid is [1, 1]; a position is [x, y], 1-indexed, where x is the row, "
            f"counted downward (1 to {rows}), and y is the column, counted to the right (1 to {cols})."
        ),
        "Directions are described with: up, down, left, right, leftup, rightup, leftdown, rightdown.",
        (
            "Each turn the robot moves exactly one block, to one of its four adjacent positions: up [x-1, y], "
            "down [x+1, y], left [x, y-1] or right [x, y+1]. Diagonal moves and jumps are not allowed."
        ),
        (
            "A position occupied by an object or an obstacle (walls), an unexplored position, and a position off the "
            "board are illegal moves. Open and closed doors can be passed (a closed door is opened on the way); a "
            "locked door cannot."
        ),
        f"The game allows at most T = {rules.max_steps} steps and F = {rules.max_failures} failed moves.",
        "The chessboard lists each object with the set of positions it occupies.",
        {
            "all": (
                "Positions listed as unexplored have not been seen yet and cannot be entered; any other position "
                "listed under no object is free floor."
            ),
            "edge": (
                "Positions listed as unexplored have not been seen yet and cannot be entered: those next to the known "
                "floor are listed, the unseen rest of the house lies beyond them; any other position listed under no "
                "object and next to the known floor is free floor."
            ),
            "none": "A position listed under no object is free floor.",
        }[unexplored],
    )
    return "\n".join(lines)


def prompt(
    turn: Turn, rules: Rules, fmt: str = "paper", parts: tuple[str, ...] = ALL_PARTS, unexplored: str = "all"
) -> list[dict]:
    """System and user messages asking for the turn's next position (R2C §3.1.3), in ``fmt``; ``unexplored``
    says which unexplored cells the board lists (``all``, ``edge``, ``none``: see :func:`unexplored_listed`)."""
    parts = _check_fmt(fmt, parts)
    rows, cols = turn.board.size
    history = turn.history[-rules.history :] if rules.history > 0 else ()
    action, obj = turn.subgoal
    board = _board_text(turn.board, fmt, unexplored)
    if fmt == "compact":
        lines = [
            f"size {rows}x{cols} steps {turn.step}/{rules.max_steps} fails {turn.failures}/{rules.max_failures}",
            board,
            f"goal {action} {obj}",
            f"at {_cc(turn.agent)}",
            "hist " + (" ".join(_cc(c) for c in history) or "-"),
        ]
        if turn.carrying:
            lines.append(f"carry {turn.carrying}")
        return [{"role": "system", "content": COMPACT_SYSTEM}, {"role": "user", "content": "\n".join(lines)}]
    user = ["Chessboard state:", board, ""]
    if turn.subgoals:
        user.append("Task subgoals: " + "; ".join(f"{a} {o}" for a, o in turn.subgoals) + ".")
    user.append(
        f"Current subgoal: {action} {obj} ({_SUBGOAL_AIMS.get(action, _SUBGOAL_AIMS['GOTO']).format(obj=obj)})."
    )
    if turn.carrying:
        user.append(f"The robot is carrying the {turn.carrying}.")
    user.append(f"Your position is at {_c(turn.agent)}.")
    # R2C's GPT-4 prompt (§6.5): "the blocks immediately adjacent (up, down, left, right) to the current position,
    # ensuring no objects occupy these blocks"; an unexplored or off-board neighbour is not one either.
    free = [
        cell for _, cell in turn.board.neighbours(turn.agent) if illegal_reason(turn.board, turn.agent, cell) is None
    ]
    user.append("Available positions: " + (", ".join(_c(c) for c in free) or "none") + ".")
    user.append("Your last moves (oldest first): " + (", ".join(_c(c) for c in history) or "none") + ".")
    user.append(f"Steps used: {turn.step} of {rules.max_steps}. Failed moves: {turn.failures} of {rules.max_failures}.")
    if parts:
        user.append("")
        user.append("Think step by step, in this order:")
        user.extend(f"{i}. {_ANSWER_FORMS[p]}" for i, p in enumerate(parts, 1))
        user.append('Then end with the line "So the next position is [x, y]."')
    else:
        user.append('Answer with the line "So the next position is [x, y]." only.')
    return [
        {"role": "system", "content": _rules_text(rows, cols, rules, unexplored)},
        {"role": "user", "content": "\n".join(user)},
    ]


# ---- answers ------------------------------------------------------------------------------------------------
def _occupancy_words(c: Candidate, fmt: str) -> str:
    if fmt == "compact":
        return {OFF: "off", UNSEEN: "unexplored", FREE_CELL: "free"}.get(c.status) or c.name
    return {
        OFF: "off the board",
        UNSEEN: "unexplored",
        FREE_CELL: "free",
        OCCUPIED: f"occupied by {c.name}",
        PASSABLE: f"passable {c.name}",
    }[c.status]


def _steps(n: int) -> str:
    return f"{n} step" if n == 1 else f"{n} steps"


def _write(
    turn: Turn, f: Facts, move: Cell, fmt: str, parts: tuple[str, ...], claimed: dict[Cell, Candidate] | None = None
) -> str:
    """An answer choosing ``move``; ``claimed`` replaces what the selection analysis says of some candidates
    (a rejected answer written as if its move were good)."""
    board, agent, compact = turn.board, turn.agent, fmt == "compact"
    cands = [claimed.get(c.cell, c) if claimed else c for c in f.candidates]
    chosen = next((c for c in cands if c.cell == move), None)
    lines = []
    if "extraction" in parts:
        if compact:
            where = " ".join(_cc(c) for c in f.targets) or "unseen"
            lines.append(f"at {_cc(agent)} target {turn.target} {where}")
        elif f.targets:
            tail = ", but no known path leads to it, so the agent explores" if f.mode == "frontier" else ""
            lines.append(
                f"The current position of the agent is {_c(agent)}, and the target is {turn.target}, which "
                f"is located at {{{', '.join(_c(c) for c in f.targets)}}}{tail}."
            )
        else:
            lines.append(
                f"The current position of the agent is {_c(agent)}, and the target is {turn.target}, which "
                "has not been seen yet, so the agent explores."
            )
    if "direction" in parts:
        cell = direction_cell(turn, f)
        word = direction(agent, cell)
        if compact:
            lines.append(f"dir {_cc(cell)} {word}")
        else:
            what = "The target" if f.targets else "The nearest frontier"
            lines.append(f"{what} is at {_c(cell)}, which is on the {word} of the agent.")
    if "prediction" in parts:
        cell = predicted_cell(board, f, move if move in f.shortest else f.shortest[0])
        if compact:
            lines.append(f"{'near' if f.mode == 'target' else 'explore'} {_cc(cell)}")
        else:
            where = "located" if f.mode == "target" else "beyond the unexplored area"
            lines.append(f"Based on the chessboard analysis, the target is likely {where} near {_c(cell)}.")
    if "selection" in parts:
        for c in cands:
            occ = _occupancy_words(c, fmt)
            if compact:
                mark = "x" if not c.legal else "-" if c.distance is None else str(c.distance)
                lines.append(f"{c.move} {_cc(c.cell)} {occ} {mark}")
                continue
            head = f"{_c(c.cell)}: This position is on the {c.move} of the agent, {occ}"
            if not c.legal:
                lines.append(f"{head}, illegal.")
            elif c.distance is None:
                lines.append(f"{head}, legal, no known path to the {f.mode}, not taken.")
            else:
                lines.append(f"{head}, legal, {_steps(c.distance)} from the {f.mode}, {_reason(c, chosen)}.")
    lines.append(move_line(move, fmt))
    return "\n".join(lines)


def move_line(move: Cell, fmt: str = "paper") -> str:
    """The answer's last line, the move alone (what :func:`read_move` reads): any move, legal or not."""
    return f"next {_cc(move)}" if fmt == "compact" else f"So the next position is {_c(move)}."


def _reason(c: Candidate, chosen: Candidate | None) -> str:
    """Why a legal, reachable candidate is taken or not, measured against the chosen move's (claimed) distance."""
    if chosen is None or c.cell == chosen.cell:
        return "taken because it is on a shortest path"
    if chosen.distance is None:  # unreachable choice: no distance to compare with
        return f"not taken because {_c(chosen.cell)} is taken"
    if c.distance == chosen.distance:
        return f"not taken because {_c(chosen.cell)} is as near and is taken"
    return f"not taken because {_c(chosen.cell)} is nearer ({_steps(chosen.distance)})"


def first_wrong_line(answer: str, reference: str) -> str | None:
    """The first word of the first line of ``reference`` that ``answer`` does not match ("up", "near", "next", ...:
    which CoT-D line goes wrong first); None when the answer is the reference."""
    got, ref = (answer or "").strip().split("\n"), reference.split("\n")
    bad = next((k for k in range(len(ref)) if k >= len(got) or got[k].strip() != ref[k]), None)
    return None if bad is None else (ref[bad].split() or ["?"])[0]


def cotd_answer(turn: Turn, move: Cell, fmt: str = "paper", parts: tuple[str, ...] = ALL_PARTS) -> str:
    """The CoT-D answer that chooses ``move``; ValueError when ``move`` is not on a shortest path (a rejected
    answer is :func:`rejected_answers`' job) or no move leads anywhere."""
    parts = _check_fmt(fmt, parts)
    f = facts(turn)
    if move is None or f.best is None:
        raise ValueError(f"no legal move from {list(turn.agent)} leads to the {turn.target} or to the frontier")
    move = (int(move[0]), int(move[1]))
    if move not in f.shortest:
        raise ValueError(f"move {list(move)} is not on a shortest path (shortest: {[list(c) for c in f.shortest]})")
    return _write(turn, f, move, fmt, parts)


# ---- reading answers back ---------------------------------------------------------------------------------
_N = r"\s*(-?\d+)\s*"
_CELL = r"\[" + _N + "," + _N + r"\]"
_CCELL = r"(-?\d+),(-?\d+)"
_FINAL = {
    "paper": re.compile(r"next position(?: is)?\s*:?\s*\**\s*" + _CELL, re.IGNORECASE),
    "compact": re.compile(r"(?:^|\n)\s*next\s+" + _CCELL + r"\s*(?=\n|$)"),
}


def read_move(text: str, fmt: str = "paper") -> Cell | None:
    """The answer's chosen cell: its last "next position [x, y]" (compact: "next x,y"); None when there is none."""
    if fmt not in FORMATS:
        raise ValueError(f"fmt={fmt!r}: expected one of {', '.join(FORMATS)}")
    found = list(_FINAL[fmt].finditer(text or ""))
    if not found:
        return None
    m = found[-1]
    return int(m.group(1)), int(m.group(2))


@dataclass
class _Parsed:
    """The claims one answer makes (None: the part is absent)."""

    agent: Cell | None = None
    target: str | None = None
    target_cells: list[Cell] | None = None  # [] when the answer says the target has not been seen
    extraction_mode: str | None = None  # "target" / "frontier" as the extraction states it (paper only)
    dir_subject: str | None = None  # "target" / "frontier"
    dir_cell: Cell | None = None
    dir_word: str | None = None
    pred_mode: str | None = None
    pred_cell: Cell | None = None
    # (cell, direction word, occupancy (status, name), legal, distance, goal-mode word, decision, reason ref, ref n)
    cands: list[dict] | None = None
    move: Cell | None = None
    order: list[str] | None = None


_P_EXTRACT = re.compile(
    r"The current position of the agent is " + _CELL + r", and the target is (.+?), which "
    r"(?:is located at \{(.*)\}(, but no known path leads to it, so the agent explores)?"
    r"|(has not been seen yet, so the agent explores))\."
)
_P_DIRECTION = re.compile(r"The (target|nearest frontier) is at " + _CELL + r", which is on the (\w+) of the agent\.")
_P_PREDICT = re.compile(
    r"Based on the chessboard analysis, the target is likely (located|beyond the unexplored area) "
    r"near " + _CELL + r"\."
)
_P_CAND = re.compile(_CELL + r": This position is on the (\w+) of the agent, (.+?), (legal|illegal)(?:, (.*))?\.")
_P_DIST = re.compile(
    r"(\d+) steps? from the (\w+), (taken because it is on a shortest path"
    r"|not taken because " + _CELL + r" is as near and is taken"
    r"|not taken because " + _CELL + r" is nearer \((\d+) steps?\)"
    r"|not taken because " + _CELL + r" is taken)"
)
_P_NOPATH = re.compile(r"no known path to the (\w+), not taken")
_P_FINAL = re.compile(r"So the next position is " + _CELL + r"\.")
_C_EXTRACT = re.compile(r"at " + _CCELL + r" target (.+?)((?: " + _CCELL + r")+| unseen)")
_C_DIRECTION = re.compile(r"dir " + _CCELL + r" (\w+)")
_C_PREDICT = re.compile(r"(near|explore) " + _CCELL)
_C_CAND = re.compile(r"(\w+) " + _CCELL + r" (.+) (x|-|\d+)")
_C_FINAL = re.compile(r"next " + _CCELL)
_CELL_RE = re.compile(_CELL)
_CCELL_RE = re.compile(_CCELL)


def _cell(m: re.Match, i: int) -> Cell:
    return int(m.group(i)), int(m.group(i + 1))


def _occupancy(text: str, fmt: str) -> tuple[str, str | None]:
    """(status, name) from an answer's occupancy words."""
    if fmt == "compact":
        return {"off": (OFF, None), "unexplored": (UNSEEN, None), "free": (FREE_CELL, None)}.get(text, ("named", text))
    for prefix, status in (("occupied by ", OCCUPIED), ("passable ", PASSABLE)):
        if text.startswith(prefix):
            return status, text[len(prefix) :]
    return {"off the board": (OFF, None), "unexplored": (UNSEEN, None), "free": (FREE_CELL, None)}.get(
        text, ("?", text)
    )


def _read_extraction(p: _Parsed, m: re.Match, compact: bool, problems: list[str]) -> None:
    p.agent, p.target = _cell(m, 1), m.group(3)
    if compact:
        cells = m.group(4).strip()
        p.target_cells = [] if cells == "unseen" else [_cell(c, 1) for c in _CCELL_RE.finditer(cells)]
    elif m.group(6):
        p.target_cells, p.extraction_mode = [], "frontier"
    else:
        p.target_cells = [_cell(c, 1) for c in _CELL_RE.finditer(m.group(4))]
        p.extraction_mode = "frontier" if m.group(5) else "target"
        if len(p.target_cells) != m.group(4).count("["):
            problems.append(f"unreadable target cells: {m.group(4)!r}")


def _read_direction(p: _Parsed, m: re.Match, compact: bool, problems: list[str]) -> None:
    if compact:
        p.dir_cell, p.dir_word = _cell(m, 1), m.group(3)
    else:
        p.dir_subject = "target" if m.group(1) == "target" else "frontier"
        p.dir_cell, p.dir_word = _cell(m, 2), m.group(4)


def _read_prediction(p: _Parsed, m: re.Match, compact: bool, problems: list[str]) -> None:
    p.pred_mode = "target" if m.group(1) in ("located", "near") else "frontier"
    p.pred_cell = _cell(m, 2)


def _read_candidate(p: _Parsed, m: re.Match, compact: bool, problems: list[str]) -> None:
    p.cands = p.cands if p.cands is not None else []
    if compact:
        status, name = _occupancy(m.group(4), "compact")
        mark = m.group(5)
        p.cands.append(
            {
                "cell": _cell(m, 2),
                "word": m.group(1),
                "status": status,
                "name": name,
                "legal": mark != "x",
                "distance": int(mark) if mark.isdigit() else None,
                "mode": None,
                "decision": None,
            }
        )
        return
    status, name = _occupancy(m.group(4), "paper")
    cand = {
        "cell": _cell(m, 1),
        "word": m.group(3),
        "status": status,
        "name": name,
        "legal": m.group(5) == "legal",
        "distance": None,
        "mode": None,
        "decision": None,
    }
    rest = m.group(6)
    if rest is not None:
        m_dist, m_none = _P_DIST.fullmatch(rest), _P_NOPATH.fullmatch(rest)
        if m_dist:
            cand["distance"], cand["mode"] = int(m_dist.group(1)), m_dist.group(2)
            if m_dist.group(3).startswith("taken"):
                cand["decision"] = ("taken", None, None)
            elif m_dist.group(4):
                cand["decision"] = ("same", _cell(m_dist, 4), None)
            elif m_dist.group(6):
                cand["decision"] = ("nearer", _cell(m_dist, 6), int(m_dist.group(8)))
            else:
                cand["decision"] = ("other", _cell(m_dist, 9), None)
        elif m_none:
            cand["mode"], cand["decision"] = m_none.group(1), ("nopath", None, None)
        else:
            problems.append(f"unreadable distance and decision: {rest!r}")
    p.cands.append(cand)


_READ = {
    "extraction": _read_extraction,
    "direction": _read_direction,
    "prediction": _read_prediction,
    "selection": _read_candidate,
}
# (part, pattern) in the order a line is tried: the candidate pattern is the loosest, so it comes last.
_PAPER = (
    ("extraction", _P_EXTRACT),
    ("direction", _P_DIRECTION),
    ("prediction", _P_PREDICT),
    ("final", _P_FINAL),
    ("selection", _P_CAND),
)
_COMPACT = (
    ("extraction", _C_EXTRACT),
    ("direction", _C_DIRECTION),
    ("prediction", _C_PREDICT),
    ("final", _C_FINAL),
    ("selection", _C_CAND),
)


def _parse(text: str, fmt: str) -> tuple[_Parsed, list[str]]:
    """The claims of an answer and its format problems (unrecognised or repeated lines, parts out of order)."""
    p, problems = _Parsed(order=[]), []
    compact = fmt == "compact"

    def once(part: str, line: str) -> bool:
        if part in p.order and part != "selection":
            problems.append(f"the {part} part is repeated: {line!r}")
            return False
        if p.order and p.order[-1] != part and part in p.order:
            problems.append(f"the {part} part is split: {line!r}")
            return False
        if part not in p.order:
            p.order.append(part)
        return True

    patterns = _COMPACT if compact else _PAPER
    for line in (s.strip() for s in (text or "").splitlines()):
        if not line:
            continue
        if p.move is not None:
            problems.append(f"text after the final move: {line!r}")
            break
        part, m = next(((k, m) for k, rx in patterns if (m := rx.fullmatch(line))), (None, None))
        if part is None:
            problems.append(f"unrecognised line: {line!r}")
        elif part == "final":
            p.move = _cell(m, 1)
        elif once(part, line):
            _READ[part](p, m, compact, problems)
    order = [x for x in p.order if x in ALL_PARTS]
    if order != [x for x in ALL_PARTS if x in order]:
        problems.append(f"parts out of order: {', '.join(order)}")
    return p, problems


def check_cotd(text: str, turn: Turn, fmt: str = "paper", parts: tuple[str, ...] | None = None) -> dict[str, str]:
    """Every claim of a CoT-D answer compared with the turn's board: {} when all hold, else {check: first problem}.

    ``parts`` (optional) also requires exactly those parts to be present."""
    if fmt not in FORMATS:
        raise ValueError(f"fmt={fmt!r}: expected one of {', '.join(FORMATS)}")
    p, format_problems = _parse(text, fmt)
    found: dict[str, list[str]] = {name: [] for name in CHECKS}
    found["format"].extend(format_problems)
    if parts is not None:
        want = [x for x in ALL_PARTS if x in parts]
        if p.order != want:
            found["format"].append(f"parts {p.order} present, expected {want}")
    f = facts(turn)
    _check_extraction(p, f, turn, found)
    _check_direction(p, f, turn, found)
    if p.cands is not None:
        _check_candidates(p, f, turn.agent, found)
    _check_move(p, f, turn, found)
    return {
        name: problems[0] + (f" (and {len(problems) - 1} more)" if len(problems) > 1 else "")
        for name, problems in found.items()
        if problems
    }


def _check_extraction(p: _Parsed, f: Facts, turn: Turn, found: dict[str, list[str]]) -> None:
    """The agent's cell, the target and its cells, and the mode (target or frontier) every part heads for."""
    agent, targets = turn.agent, set(f.targets)
    if p.agent is not None and p.agent != agent:
        found["position"].append(f"the agent is said to be at {list(p.agent)}, but it is at {list(agent)}")
    if p.target is not None and p.target != turn.target:
        found["target"].append(f"the target is said to be {p.target!r}, but the subgoal's is {turn.target!r}")
    if p.target_cells is not None:
        wrong = [list(c) for c in p.target_cells if c not in targets]
        missing = [list(c) for c in f.targets if c not in set(p.target_cells)]
        if wrong:
            found["target_cells"].append(f"{wrong} said to be the {turn.target}'s, but are not")
        if missing:
            found["target_cells"].append(f"the {turn.target}'s cells {missing} are left out")
    modes = [("the extraction", p.extraction_mode), ("the prediction", p.pred_mode)]
    modes += [(f"candidate {list(c['cell'])}", c["mode"]) for c in p.cands or () if c["mode"] is not None]
    for where, mode in modes:
        if mode is not None and mode != f.mode:
            found["mode"].append(f"{where} says the agent heads for the {mode}, but it heads for the {f.mode}")


def _check_direction(p: _Parsed, f: Facts, turn: Turn, found: dict[str, list[str]]) -> None:
    """The direction judged (its cell and word) and the predicted cell."""
    board, agent, targets = turn.board, turn.agent, set(f.targets)
    if p.dir_cell is not None:
        subject = p.dir_subject or ("target" if f.targets else "frontier")
        if subject == "target" and p.dir_cell not in targets:
            found["direction"].append(f"{list(p.dir_cell)} is said to be the {turn.target}'s, but is not")
        elif subject == "frontier" and f.targets:
            found["direction"].append(f"the direction is judged to the frontier, but the {turn.target} is on the board")
        elif subject == "frontier" and not _is_nearest_goal(board, f, p.dir_cell):
            found["direction"].append(f"{list(p.dir_cell)} is not a nearest frontier cell")
        word = direction(agent, p.dir_cell)
        if p.dir_word != word:
            found["direction"].append(
                f"{list(p.dir_cell)} is said to be on the {p.dir_word} of the agent, but it is on the {word}"
            )
    if p.pred_cell is not None and not _is_nearest_goal(board, f, p.pred_cell):
        found["prediction"].append(f"{list(p.pred_cell)} is not a nearest {f.mode} cell a shortest move heads to")


def _check_candidates(p: _Parsed, f: Facts, agent: Cell, found: dict[str, list[str]]) -> None:
    listed = [c["cell"] for c in p.cands]
    truth = {c.cell: c for c in f.candidates}
    if sorted(listed) != sorted(truth):
        found["candidates"].append(
            f"the candidates listed are {[list(c) for c in listed]}, expected the four "
            f"neighbours {[list(c) for c in truth]}"
        )
    for c in p.cands:
        t = truth.get(c["cell"])
        if t is None:
            continue
        _check_candidate(c, t, f, found)
        if c["decision"] is not None:
            _check_decision(p, c, t, truth, f, found)


def _check_candidate(c: dict, t: Candidate, f: Facts, found: dict[str, list[str]]) -> None:
    """One listed neighbour's direction word, occupancy, legality and distance against the true candidate ``t``."""
    cell = c["cell"]
    if c["word"] != t.move:
        found["candidates"].append(f"{list(cell)} is said to be on the {c['word']} of the agent, but is {t.move}")
    said = (c["status"], c["name"])
    if c["status"] == "named":  # compact: a class name; legality tells occupied from passable
        said = (PASSABLE if c["legal"] else OCCUPIED, c["name"])
    if said != (t.status, t.name):
        what = t.name if t.status in (OCCUPIED, PASSABLE) else t.status
        found["occupancy"].append(f"{list(cell)} is said to be {c['name'] or c['status']}, but is {what}")
    if c["legal"] != t.legal:
        found["legality"].append(
            f"the move to {list(cell)} is said to be {'legal' if c['legal'] else 'illegal'}, "
            f"but is {'legal' if t.legal else 'illegal'}"
        )
    if c["legal"] and t.legal and c["distance"] != t.distance:
        said_d = "no known path" if c["distance"] is None else f"{c['distance']} steps"
        true_d = "no known path" if t.distance is None else f"{t.distance} steps"
        found["distance"].append(f"{list(cell)} is said to be {said_d} from the {f.mode}, but is {true_d}")
    elif c["legal"] and not t.legal and c["distance"] is not None:
        found["distance"].append(f"{list(cell)} is given a distance ({c['distance']}), but cannot be entered")


def _check_decision(
    p: _Parsed, c: dict, t: Candidate, truth: dict[Cell, Candidate], f: Facts, found: dict[str, list[str]]
) -> None:
    """One listed neighbour's decision (taken, as near as / nearer than another, or another taken) against the
    answer's move and the true distances."""
    cell = c["cell"]
    kind, ref, n = c["decision"]
    d_ref = truth[ref].distance if ref in truth else None
    if kind == "taken" and p.move is not None and cell != p.move:
        found["decision"].append(f"{list(cell)} is said to be taken, but the answer moves to {list(p.move)}")
    if kind == "taken" and (t.distance is None or t.distance != f.best):
        found["decision"].append(f"{list(cell)} is said to be on a shortest path, but is not")
    if kind in ("same", "nearer", "other") and p.move is not None and ref != p.move:
        found["decision"].append(
            f"{list(cell)}: {list(ref)} is said to be taken, but the answer moves to {list(p.move)}"
        )
    if kind in ("same", "nearer", "other") and cell == p.move:
        found["decision"].append(f"{list(cell)} is said not to be taken, but the answer moves there")
    if kind == "same" and (d_ref is None or t.distance != d_ref):
        found["decision"].append(f"{list(ref)} is said to be as near as {list(cell)}, but is not")
    if kind == "nearer" and (d_ref is None or t.distance is None or not d_ref < t.distance):
        found["decision"].append(f"{list(ref)} is said to be nearer than {list(cell)}, but is not")
    if kind == "nearer" and n != d_ref:
        found["distance"].append(
            f"{list(ref)} is said to be {n} steps from the {f.mode}, but is {'unreachable' if d_ref is None else d_ref}"
        )


def _check_move(p: _Parsed, f: Facts, turn: Turn, found: dict[str, list[str]]) -> None:
    if p.move is None:
        found["move"].append('no final move line ("So the next position is [x, y]." / "next x,y")')
        return
    t = f.candidate(p.move)
    if t is None:
        found["move"].append(f"{list(p.move)} is not a neighbour of the agent at {list(turn.agent)}")
        return
    if not t.legal:
        what = {OFF: "off the board", UNSEEN: "unexplored", OCCUPIED: f"occupied by {t.name}"}[t.status]
        found["move_legal"].append(f"the move to {list(p.move)} is illegal: {what}")
    elif p.move not in f.shortest:
        best = "no neighbour leads anywhere" if f.best is None else f"the shortest is {f.best}"
        dist = "no known path" if t.distance is None else f"{t.distance} steps"
        found["move_shortest"].append(f"{list(p.move)} is {dist} from the {f.mode}; {best}")


# ---- rejected answers for preference pairs ----------------------------------------------------------------
def rejected_answers(
    turn: Turn, move: Cell, fmt: str = "paper", parts: tuple[str, ...] = ALL_PARTS
) -> list[tuple[str, str]]:
    """(kind, answer) for every worse neighbour: ``illegal`` (occupied, unexplored or off the board) and
    ``longer`` (legal, not on a shortest path). Each is written as if its move were the right one (an illegal
    cell claimed free and as near as the best; a longer move claimed on a shortest path), so every one is
    flagged by :func:`check_cotd`; ``move`` is the chosen (shortest) move the pair is made with."""
    parts = _check_fmt(fmt, parts)
    move = (int(move[0]), int(move[1]))
    f = facts(turn)
    if f.best is None or move not in f.shortest:
        raise ValueError(f"move {list(move)} is not on a shortest path, so it cannot be the chosen answer")
    out = []
    for c in f.candidates:
        if not c.legal:
            kind = "illegal"
            claimed = {c.cell: replace(c, status=FREE_CELL, name=None, legal=True, distance=f.best)}
        elif c.distance is None or c.distance > f.best:
            kind, claimed = "longer", None
        else:
            continue
        text = _write(turn, f, c.cell, fmt, parts, claimed)
        verdict = check_cotd(text, turn, fmt)
        bad = "move_legal" if kind == "illegal" else "move_shortest"
        if bad not in verdict:  # cannot happen for a correct checker; never ship an unflagged rejected answer
            raise AssertionError(f"rejected {kind} answer to {list(c.cell)} is not flagged: {verdict}")
        out.append((kind, text))
    return out
