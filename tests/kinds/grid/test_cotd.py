"""The R2C prompt, CoT-D answers and their checker on hand-made boards: every claim of a written answer holds,
and every kind of flipped claim is caught."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from pipeline.kinds.grid import cotd
from pipeline.kinds.grid.oracle import oracle_move
from pipeline.kinds.grid.schema import Rules
from pipeline.kinds.grid.state import Turn
from pipeline.kinds.groups import group_config
from pipeline.worlds.board import OBSTACLE, Board, decode
from pipeline.worlds.moves import illegal_reason

RULES = group_config("grid").rules  # conf/grid's game rules

CLASSES = "table|mug|red closed door|blue locked door"
# A: table, B: mug, C: red closed door (passable), D: blue locked door (blocks), ?: unexplored
ROOM = ["########", "#......#", "#.AA...#", "#.AA..B#", "#......#", "#.....?#", "#....??#", "########"]
UNSEEN = ["########", "#....???", "#.AA.???", "#.AA.???", "#....???", "#....???", "#....???", "########"]
DOORS = ["#########", "#......##", "#......C?", "#.....D##", "#########"]
WALLED = ["########", "#....#B#", "#....###", "#......?", "########"]


def _turn(rows, agent, subgoal=("GOTO", "mug"), **kw) -> Turn:
    return Turn(board=decode([CLASSES, *rows]), agent=agent, subgoal=subgoal, **kw)


def _open_board() -> Board:
    """A 5x6 board of free floor, no walls, built from numpy directly: the agent at a corner has off-board
    neighbours."""
    cells = np.zeros((5, 6), dtype=np.int16)
    cells[3, 4] = 3  # the mug at [4, 5]
    cells[0, 3] = OBSTACLE
    return Board(cells, ("table", "mug"))


TURNS = {
    "seen": _turn(ROOM, (2, 2), history=((2, 4), (2, 3), (2, 2))),
    "unseen": _turn(UNSEEN, (4, 2)),
    "doors": _turn(DOORS, (3, 7), subgoal=("GOTO", "table")),
    "walled": _turn(WALLED, (4, 3)),
    "edge": Turn(board=_open_board(), agent=(1, 1), subgoal=("GOTO", "mug")),
    "put": _turn(ROOM, (6, 3), subgoal=("PUT", "table"), carrying="mug"),
}
PART_SETS = [cotd.ALL_PARTS, ("extraction", "direction", "prediction"), ()]


def _answer(name: str, fmt: str = "paper", parts=cotd.ALL_PARTS) -> tuple[Turn, str]:
    turn = TURNS[name]
    return turn, cotd.cotd_answer(turn, oracle_move(turn), fmt, parts)


# ---- answers are true ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(TURNS))
@pytest.mark.parametrize("fmt", cotd.FORMATS)
@pytest.mark.parametrize("parts", PART_SETS)
def test_every_claim_of_an_answer_holds(name, fmt, parts):
    turn, text = _answer(name, fmt, parts)
    assert cotd.check_cotd(text, turn, fmt, parts=parts) == {}
    assert cotd.read_move(text, fmt) == oracle_move(turn)


def test_facts_of_the_hand_made_boards():
    f = cotd.facts(TURNS["seen"])
    assert f.mode == "target" and f.targets == ((4, 7),) and f.goals == {(3, 7), (4, 6), (5, 7)}
    assert [(c.move, c.status, c.distance) for c in f.candidates] == [
        ("up", "occupied", None),
        ("down", "free", 7),
        ("left", "occupied", None),
        ("right", "free", 5),
    ]
    assert cotd.facts(TURNS["unseen"]).mode == "frontier"
    walled = cotd.facts(TURNS["walled"])  # the mug is seen but walled off: the agent explores
    assert walled.mode == "frontier" and walled.targets == ((2, 7),)
    doors = {c.move: c for c in cotd.facts(TURNS["doors"]).candidates}
    assert doors["right"].status == "passable" and doors["right"].legal
    edge = {c.move: c.status for c in cotd.facts(TURNS["edge"]).candidates}
    assert edge == {"up": "off", "down": "free", "left": "off", "right": "free"}


def test_paper_answer_reads_as_the_paper_writes_it():
    _, text = _answer("seen")
    lines = text.splitlines()
    assert lines[0] == (
        "The current position of the agent is [2, 2], and the target is mug, which is located at {[4, 7]}."
    )
    assert lines[1] == "The target is at [4, 7], which is on the rightdown of the agent."
    assert lines[2] == "Based on the chessboard analysis, the target is likely located near [3, 7]."
    assert lines[3] == "[1, 2]: This position is on the up of the agent, occupied by obstacle, illegal."
    assert lines[4] == (
        "[3, 2]: This position is on the down of the agent, free, legal, 7 steps from the target, "
        "not taken because [2, 3] is nearer (5 steps)."
    )
    assert lines[6].startswith("[2, 3]: This position is on the right of the agent, free, legal, 5 steps")
    assert lines[6].endswith("taken because it is on a shortest path.")
    assert lines[-1] == "So the next position is [2, 3]."


def test_unseen_and_unreachable_targets_are_explored():
    _, text = _answer("unseen")
    assert "which has not been seen yet, so the agent explores." in text
    assert "The nearest frontier is at" in text and "steps from the frontier" in text
    _, text = _answer("walled")
    assert "{[2, 7]}, but no known path leads to it, so the agent explores." in text
    assert "The target is at [2, 7]" in text and "beyond the unexplored area near" in text


def test_doors_and_off_board_cells_in_the_selection():
    _, text = _answer("doors")
    assert "[3, 8]: This position is on the right of the agent, passable red closed door, legal" in text
    _, text = _answer("doors", "compact")
    assert "right 3,8 red closed door" in text and "down 4,7 blue locked door x" in text
    _, text = _answer("edge")
    assert "[0, 1]: This position is on the up of the agent, off the board, illegal." in text
    _, text = _answer("edge", "compact")
    assert "left 1,0 off x" in text


def test_compact_answer_lines():
    _, text = _answer("seen", "compact")
    assert text.splitlines() == [
        "at 2,2 target mug 4,7",
        "dir 4,7 rightdown",
        "near 3,7",
        "up 1,2 obstacle x",
        "down 3,2 free 7",
        "left 2,1 obstacle x",
        "right 2,3 free 5",
        "next 2,3",
    ]
    _, text = _answer("unseen", "compact")
    assert text.splitlines()[0] == "at 4,2 target mug unseen" and text.splitlines()[2].startswith("explore ")


def test_ablations_shape():
    _, full = _answer("seen")
    _, none = _answer("seen", parts=())
    _, nosel = _answer("seen", parts=("extraction", "direction", "prediction"))
    assert none == "So the next position is [2, 3]."
    assert nosel.splitlines() == full.splitlines()[:3] + [full.splitlines()[-1]]
    assert "This position" not in nosel
    _, c_none = _answer("seen", "compact", ())
    assert c_none == "next 2,3"
    # parts order does not matter to the writer, and the checker can require the parts
    turn = TURNS["seen"]
    assert cotd.cotd_answer(turn, (2, 3), parts=("selection", "extraction", "direction", "prediction")) == full
    assert "format" in cotd.check_cotd(none, turn, parts=cotd.ALL_PARTS)
    with pytest.raises(ValueError, match="parts"):
        cotd.cotd_answer(turn, (2, 3), parts=("reasons",))


def test_answer_refuses_a_move_off_the_shortest_path():
    with pytest.raises(ValueError, match="not on a shortest path"):
        cotd.cotd_answer(TURNS["seen"], (3, 2))
    with pytest.raises(ValueError, match="fmt"):
        cotd.cotd_answer(TURNS["seen"], (2, 3), fmt="yaml")


# ---- flipped claims are caught ------------------------------------------------------------------------------
PAPER_FLIPS = [
    ("position", "agent is [2, 2]", "agent is [2, 3]"),
    ("target", "the target is mug,", "the target is table,"),
    ("target_cells", "located at {[4, 7]}", "located at {[4, 7], [3, 3]}"),
    ("target_cells", "located at {[4, 7]}", "located at {[4, 6]}"),
    ("mode", "from the target, taken", "from the frontier, taken"),
    ("mode", "likely located near", "likely beyond the unexplored area near"),
    ("direction", "on the rightdown of the agent", "on the leftdown of the agent"),
    ("direction", "The target is at [4, 7]", "The target is at [4, 6]"),
    ("prediction", "located near [3, 7]", "located near [2, 6]"),
    ("candidates", "[1, 2]: This position is on the up", "[1, 2]: This position is on the down"),
    ("candidates", "[1, 2]: This position", "[1, 3]: This position"),
    ("occupancy", "occupied by obstacle, illegal.\n[3, 2]", "occupied by table, illegal.\n[3, 2]"),
    (
        "occupancy",
        "[2, 1]: This position is on the left of the agent, occupied by obstacle",
        "[2, 1]: This position is on the left of the agent, unexplored",
    ),
    (
        "legality",
        "[2, 1]: This position is on the left of the agent, occupied by obstacle, illegal",
        "[2, 1]: This position is on the left of the agent, occupied by obstacle, legal",
    ),
    ("legality", "down of the agent, free, legal,", "down of the agent, free, illegal,"),
    ("distance", "free, legal, 7 steps from the target", "free, legal, 6 steps from the target"),
    ("distance", "is nearer (5 steps)", "is nearer (4 steps)"),
    ("decision", "not taken because [2, 3] is nearer (5 steps)", "taken because it is on a shortest path"),
    ("move", "So the next position is [2, 3].", "So the next position is [4, 4]."),
    ("move", "So the next position is [2, 3].", "So the position is [2, 3]."),
    ("format", "So the next position is [2, 3].", "So the next position is [2, 3].\nAnd then some."),
]


@pytest.mark.parametrize(("check", "old", "new"), PAPER_FLIPS)
def test_a_flipped_paper_claim_is_caught(check, old, new):
    turn, text = _answer("seen")
    assert old in text
    bad = text.replace(old, new, 1)
    assert check in cotd.check_cotd(bad, turn, "paper")


COMPACT_FLIPS = [
    ("position", "at 2,2 target", "at 3,2 target"),
    ("target_cells", "target mug 4,7", "target mug 4,7 2,2"),
    ("target_cells", "target mug 4,7", "target mug unseen"),
    ("direction", "dir 4,7 rightdown", "dir 4,7 rightup"),
    ("prediction", "near 3,7", "near 5,5"),
    ("mode", "near 3,7", "explore 3,7"),
    ("candidates", "up 1,2 obstacle x", "down 1,2 obstacle x"),
    ("occupancy", "up 1,2 obstacle x", "up 1,2 mug x"),
    ("legality", "up 1,2 obstacle x", "up 1,2 obstacle 5"),
    ("distance", "right 2,3 free 5", "right 2,3 free 4"),
    ("distance", "down 3,2 free 7", "down 3,2 free -"),
    ("move_shortest", "next 2,3", "next 3,2"),
    ("move_legal", "next 2,3", "next 2,1"),
    ("move", "next 2,3", "next 5,5"),
    ("format", "dir 4,7 rightdown", "dir 4,7 right down"),
]


@pytest.mark.parametrize(("check", "old", "new"), COMPACT_FLIPS)
def test_a_flipped_compact_claim_is_caught(check, old, new):
    turn, text = _answer("seen", "compact")
    assert old in text
    bad = text.replace(old, new, 1)
    assert check in cotd.check_cotd(bad, turn, "compact")


def test_flips_on_other_boards():
    turn, text = _answer("doors")
    bad = text.replace("passable red closed door, legal", "occupied by red closed door, illegal")
    assert {"occupancy", "legality"} <= set(cotd.check_cotd(bad, turn))
    turn, text = _answer("unseen")
    m = re.search(r"The nearest frontier is at \[(\d+), (\d+)\]", text)
    bad = text.replace(m.group(0), "The target is at [3, 3]")
    assert "direction" in cotd.check_cotd(bad, turn)
    bad = text.replace("so the agent explores", "so the agent heads to it", 1)
    assert "format" in cotd.check_cotd(bad, turn)
    turn, text = _answer("walled")
    bad = text.replace(", but no known path leads to it, so the agent explores", "")
    assert "mode" in cotd.check_cotd(bad, turn)


def test_parts_out_of_order_or_repeated():
    turn, text = _answer("seen")
    lines = text.splitlines()
    swapped = "\n".join([lines[1], lines[0], *lines[2:]])
    assert "format" in cotd.check_cotd(swapped, turn)
    repeated = "\n".join([lines[0], *lines])
    assert "format" in cotd.check_cotd(repeated, turn)
    missing_one = "\n".join(lines[:4] + lines[5:])  # a candidate left out
    assert "candidates" in cotd.check_cotd(missing_one, turn)


# ---- reading the move -----------------------------------------------------------------------------------------
def test_read_move():
    assert cotd.read_move("So the next position is [3, 4].") == (3, 4)
    assert cotd.read_move("next position [3,4] ... no wait, next position is [ 5 , 6 ]") == (5, 6)
    assert cotd.read_move('{"next position": [7, 2]}') is None  # a quote between: not the phrase
    assert cotd.read_move("Next position: **[7, 2]**") == (7, 2)
    assert cotd.read_move("") is None and cotd.read_move(None) is None
    assert cotd.read_move("So the next position is [3].") is None
    assert cotd.read_move("I go right.") is None
    assert cotd.read_move("So the next position is (3, 4).") is None
    assert cotd.read_move("dir 2,3 right\nnext 4,5", "compact") == (4, 5)
    assert cotd.read_move("next 4,5 please", "compact") is None
    assert cotd.read_move("next 4", "compact") is None
    with pytest.raises(ValueError, match="fmt"):
        cotd.read_move("next 4,5", "json")


# ---- rejected answers -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(TURNS))
@pytest.mark.parametrize("fmt", cotd.FORMATS)
@pytest.mark.parametrize("parts", PART_SETS)
def test_rejected_answers_are_worse(name, fmt, parts):
    turn = TURNS[name]
    best = oracle_move(turn)
    f = cotd.facts(turn)
    rejected = cotd.rejected_answers(turn, best, fmt, parts)
    assert rejected, "every board here has an illegal or a longer neighbour"
    moves = set()
    for kind, text in rejected:
        move = cotd.read_move(text, fmt)
        moves.add(move)
        verdict = cotd.check_cotd(text, turn, fmt)
        if kind == "illegal":
            assert illegal_reason(turn.board, turn.agent, move) is not None
            assert "move_legal" in verdict
        else:
            assert kind == "longer" and illegal_reason(turn.board, turn.agent, move) is None
            d = f.candidate(move).distance
            assert d is None or d > f.best
            assert "move_shortest" in verdict
    worse = {c.cell for c in f.candidates if not c.legal or c.distance is None or c.distance > f.best}
    assert moves == worse


def test_rejected_illegal_answer_is_written_as_if_chosen():
    turn = TURNS["seen"]
    kinds = dict(cotd.rejected_answers(turn, (2, 3)))
    assert set(kinds) == {"illegal", "longer"}
    rejected = next(t for _, t in cotd.rejected_answers(turn, (2, 3)) if t.endswith("[1, 2]."))
    assert "[1, 2]: This position is on the up of the agent, free, legal, 5 steps from the target, taken" in rejected
    assert (
        "[2, 3]: This position is on the right of the agent, free, legal, 5 steps from the target, not taken"
        in rejected
    )
    with pytest.raises(ValueError, match="shortest"):
        cotd.rejected_answers(turn, (3, 2))


# ---- the prompt ----------------------------------------------------------------------------------------------
def test_paper_prompt_states_the_rules_board_and_state():
    turn = TURNS["seen"]
    msgs = cotd.prompt(turn, Rules(max_steps=50, max_failures=7, history=2))
    assert [m["role"] for m in msgs] == ["system", "user"]
    system, user = msgs[0]["content"], msgs[1]["content"]
    assert "8 rows and 8 columns" in system and "T = 50" in system and "F = 7" in system
    assert "top left grid is [1, 1]" in system and "x is the row, counted downward" in system
    assert "y is the column, counted to the right" in system
    assert "up [x-1, y], down [x+1, y], left [x, y-1] or right [x, y+1]" in system
    assert "illegal" in system
    assert "obstacle: {[1, 1], [1, 2]" in user and "mug: {[4, 7]}" in user and "table: {[3, 3], [3, 4]" in user
    assert "unexplored: {[6, 7], [7, 6], [7, 7]}" in user
    assert "Current subgoal: GOTO mug" in user and "Your position is at [2, 2]." in user
    assert "Available positions: [3, 2], [2, 3]." in user  # the paper's GPT-4 prompt: free neighbours, walls not
    assert "Your last moves (oldest first): [2, 3], [2, 2]." in user  # only the last Rules.history
    assert "Steps used: 0 of 50. Failed moves: 0 of 7." in user
    assert "So the next position is [x, y]." in user and "selection analysis" in user
    bare = cotd.prompt(turn, RULES, parts=())[1]["content"]
    assert "selection analysis" not in bare and "So the next position is [x, y]." in bare
    nosel = cotd.prompt(turn, RULES, parts=("extraction", "direction", "prediction"))[1]["content"]
    assert "target prediction" in nosel and "selection analysis" not in nosel
    hidden = cotd.prompt(turn, RULES, unexplored="none")
    assert "unexplored: {" not in hidden[1]["content"]


def test_compact_prompt():
    turn = TURNS["put"]
    msgs = cotd.prompt(turn, replace(RULES, max_steps=40), "compact")
    assert msgs[0] == {"role": "system", "content": cotd.COMPACT_SYSTEM}
    lines = msgs[1]["content"].splitlines()
    assert lines[0] == "size 8x8 steps 0/40 fails 0/10"
    assert lines[1].startswith("obstacle: 1,1 1,2 1,3") and "mug: 4,7" in msgs[1]["content"]
    assert lines[-4:] == ["goal PUT table", "at 6,3", "hist -", "carry mug"]
    assert len(msgs[1]["content"]) < len(cotd.prompt(turn, RULES)[1]["content"]) / 2


def test_prompt_refuses_unknown_format():
    with pytest.raises(ValueError, match="fmt"):
        cotd.prompt(TURNS["seen"], RULES, "yaml")


# ---- real episodes --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("seed", "size", "task"), [(1, 8, "pickup"), (2, 12, "put")])
def test_every_oracle_step_of_a_house_episode_gives_a_checked_answer(seed, size, task):
    from pipeline.kinds.grid.session import run_oracle
    from pipeline.worlds.houses import generate_house

    out = run_oracle(generate_house(seed, size, task), group_config("grid"), reference=False)
    assert out["success"] and out["steps"]
    modes = set()
    for step in out["steps"]:
        turn, move = Turn.from_data(step["turn"]), tuple(step["move"])
        modes.add(cotd.facts(turn).mode)
        for fmt in cotd.FORMATS:
            text = cotd.cotd_answer(turn, move, fmt)
            assert cotd.check_cotd(text, turn, fmt) == {}
            assert cotd.read_move(text, fmt) == move
            assert all(cotd.check_cotd(r, turn, fmt) for _, r in cotd.rejected_answers(turn, move, fmt))
    assert "target" in modes


def test_unexplored_edge_lists_the_cells_next_to_known_floor_only_and_keeps_every_move_and_distance():
    turn = TURNS["unseen"]  # columns 6-8 of rows 2-7 unexplored: column 6 touches the known floor
    full = cotd.prompt(turn, RULES, "compact", unexplored="all")[1]["content"]
    edge = cotd.prompt(turn, RULES, "compact", unexplored="edge")[1]["content"]
    listed = {line.split(":")[0]: line for line in edge.splitlines()}["unexplored"]
    assert listed == "unexplored: 2,6 3,6 4,6 5,6 6,6 7,6"
    assert len(edge) < len(full) and "2,8" in full and "2,8" not in edge
    system = cotd.prompt(turn, RULES, "compact", unexplored="edge")[0]["content"]
    assert system == cotd.prompt(turn, RULES, "compact", unexplored="all")[0]["content"] == "Move."
    # The answer is the same text either way: the neighbours and the distances to the frontier need no other cell.
    assert cotd.check_cotd(cotd.cotd_answer(turn, oracle_move(turn), "compact"), turn, "compact") == {}
