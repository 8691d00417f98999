"""The running grid episode that solve and evaluate both drive: the env, the agent's map, the board and the subgoals.

R2C's loop (§3.1.3, Algorithm 1) on MiniGrid: every turn the model is shown the chessboard
of what the agent has seen (:func:`chessboard.m2c` of the :class:`SemanticMap`, rebuilt from
every observation, turns included) for the current subgoal's object, and answers its next
cell. A legal move (:func:`moves.illegal_reason`) is played as MiniGrid actions
(:func:`moves.actions_to`); an illegal one is a counted failure with its reason, never an
exception. Only moves are asked: once the agent stands where a subgoal can be done, the
session does it with the environment's own actions (face, then pickup / toggle / drop) and
checks the environment's state changed, several subgoals in a row if they can be.

An episode ends when every subgoal is done, after ``rules.max_steps`` asked moves (T, failed
ones included) or ``rules.max_failures`` failures (F), or at once when the oracle on the full
map finds no path (``unsolvable``). The same oracle run gives ``shortest``, the reference
length of SPL; it is computed once per episode spec in a process (a small cache), so
rebuilding a session for every evaluation problem stays cheap.

Arguments are data (a spec dict and the typed ``grid`` config, :class:`pipeline.kinds.grid.schema.Grid`): sessions
are built inside worker processes, never sent to them.
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter, deque
from dataclasses import asdict, replace

from pipeline.kinds.grid.chessboard import m2c
from pipeline.kinds.grid.goals import Condition, goal_conditions, start_cells
from pipeline.kinds.grid.oracle import oracle_move, same_object
from pipeline.kinds.grid.schema import Grid
from pipeline.kinds.grid.state import ACTIONS, Turn
from pipeline.worlds.board import MOVES, Board, Cell, board_of_grid, to_board, to_grid
from pipeline.worlds.houses import make_env
from pipeline.worlds.moves import actions_to, face, illegal_reason
from pipeline.worlds.perception import Perception
from pipeline.worlds.semantic_map import SemanticMap, full_map, object_name

OVER = "the episode is over"
_REFERENCES: dict[str, tuple[int | None, bool]] = {}  # spec + rules + filter -> (shortest, unsolvable)
_REFERENCES_KEPT = 512


def _cell(cell) -> Cell | None:
    """A move's cell as a pair of ints; None when it is not one."""
    try:
        x, y = cell
        if isinstance(x, bool) or isinstance(y, bool) or int(x) != x or int(y) != y:
            return None
        return int(x), int(y)
    except (TypeError, ValueError):
        return None


class GridSession:
    """One episode: ``turn()`` for the model's question, ``move(cell)`` / ``fail(reason)`` for its answer.

    ``grid``: the run's ``grid`` config (conf/grid): the game's ``rules``, the filter (``board``: ``scale``,
    ``dilation``, ``keep``, ``map``: the agent's own map, or ``full``: the whole grid as if seen, ours: no row of the
    paper), ``view_size`` (MiniGrid's agent_view_size) and ``look_around``. ``reference``: run the
    full-map oracle for ``shortest`` and ``unsolvable`` (the reference run itself does not). ``task``: the subgoals
    whose goal conditions are the task's (GC), when the session plays others (a model's decomposition); by default
    its own.
    """

    def __init__(self, spec: dict, grid: Grid, *, reference: bool = True, task=None):
        self.spec, self.grid, self.rules = spec, grid, grid.rules
        self.scale, self.dilation = grid.board.scale, grid.board.dilation
        self.keep, self.map = grid.board.keep, grid.board.map
        self.view_size = grid.view_size
        self._with_reference = reference
        self.subgoals: tuple[tuple[str, str], ...] = tuple((str(a), str(o)) for a, o in spec.get("subgoals") or ())
        bad = [a for a, _ in self.subgoals if a not in ACTIONS]
        if bad or not self.subgoals:
            raise ValueError(
                f"episode spec subgoals {spec.get('subgoals')!r}: expected [ACTION, object] pairs with "
                f"ACTION in {', '.join(ACTIONS)}"
            )
        self.env = make_env(spec, agent_view_size=self.view_size)  # the one place that knows the layouts
        env = self.env.unwrapped
        if env.agent_pos is None or env.agent_dir is None or env.agent_dir < 0:
            seed = spec.get("seed")  # a level re-made from its seed needs it; a house's layout is the spec's anyway
            obs, _ = self.env.reset(seed=seed if isinstance(seed, int) and seed >= 0 else None)
        else:
            obs = env.gen_obs()
        self.grid_env = env
        # grid.perception=noisy: the map is written from a noisy detector's frames (pipeline.worlds.perception).
        seed = f"{spec.get('seed')}/{spec.get('size')}/{spec.get('instruction')}"
        self.perception = Perception(grid.noise, seed) if grid.perception == "noisy" else None
        self.task = tuple((str(a), str(o)) for a, o in task) if task else self.subgoals
        self.started = start_cells(env, self.task)  # where the task's objects are before the agent moves (GC)
        self.smap = SemanticMap(env.width, env.height, self.scale)
        self._see(obs)
        self.steps = 0  # moves asked (T counts them, failed ones included)
        self.failures = 0
        self.failure_reasons: Counter = Counter()
        self.interaction_failures: Counter = Counter()  # "PICKUP red ball": tried where it could not be done
        self.actions = 0  # MiniGrid actions executed
        self.moves = 0  # successful moves
        self.subgoals_done = 0
        self.history: deque[Cell] = deque(maxlen=max(0, self.rules.history))
        self.trajectory: list[Cell] = [self.agent]
        self._board: Board | None = None
        self._reference: tuple[int | None, bool] | None = None
        if grid.look_around:
            self._look_around()
        self._complete()

    # ---- what the agent knows --------------------------------------------------------------------------------
    @property
    def agent(self) -> Cell:
        return to_board(self.grid_env.agent_pos)

    @property
    def carrying(self) -> str | None:
        return object_name(self.grid_env.carrying)

    @property
    def subgoal(self) -> tuple[str, str] | None:
        return self.subgoals[self.subgoals_done] if self.subgoals_done < len(self.subgoals) else None

    def _look_around(self) -> None:
        """Turn a full circle in place before the first turn (as FILM-style agents, R2C's base, start), so the first
        board holds the cells beside and behind the agent too: facing a wall in a one-cell corridor, the agent
        would otherwise see no cell it may move to."""
        from minigrid.core.actions import Actions

        for _ in range(4):
            self._act(Actions.left)

    def _see(self, obs) -> None:
        if self.map == "explored":  # the full-map ablation reads the grid itself, every turn
            image = obs["image"] if self.perception is None else self.perception.observe(obs["image"])
            self.smap.update(image, self.grid_env.agent_pos, self.grid_env.agent_dir, self.view_size)
        self._board = None

    def _target_class(self, smap, obj: str) -> str:
        """The subgoal's object as the map names it now: a door by its current state ("red closed door" -> "red open
        door" once it was opened on the way; a class seen once stays in the map's list with no cells left)."""
        areas = dict(zip(smap.classes, smap.areas().tolist(), strict=False))
        if areas.get(obj):
            return obj
        return next((c for c, a in areas.items() if a and same_object(c, obj)), obj)

    def _m2c(self, smap, keep: str) -> Board:
        target = self._target_class(smap, self.subgoal[1]) if self.subgoal else None
        # M2C filters the whole grid; the board is the house inside its outer wall (board.py).
        return board_of_grid(m2c(smap, target, dilation=self.dilation, keep=keep))

    def _full_map(self):
        return full_map(self.grid_env, self.scale)

    def board(self) -> Board:
        """The board the model is shown now: the explored map through M2C (or the full map, grid.board.map=full)."""
        if self._board is None:
            self._board = self._m2c(self.smap if self.map == "explored" else self._full_map(), self.keep)
        return self._board

    def board_full(self) -> Board:
        """The whole house as the filter shows it with every class named (scoring and the report's drawings)."""
        return self._m2c(self._full_map(), "all")

    # ---- the episode's end -----------------------------------------------------------------------------------
    @property
    def success(self) -> bool:
        return self.subgoals_done == len(self.subgoals)

    @property
    def done(self) -> bool:
        return (
            self.success
            or self.steps >= self.rules.max_steps
            or self.failures >= self.rules.max_failures
            or self.unsolvable
        )

    @property
    def path_length(self) -> int:
        return self.moves

    def conditions(self) -> list[Condition]:
        """The task's goal conditions and whether each holds now (:mod:`pipeline.kinds.grid.goals`)."""
        own = self.task == self.subgoals
        done = self.subgoals_done if own else len(self.task) if self.success else 0
        return goal_conditions(self.grid_env, self.task, self.started, done)

    def reference(self) -> tuple[int | None, bool]:
        """``(shortest, unsolvable)`` from the oracle on the full map from the start (once per spec in a process)."""
        if self._reference is None:
            if not self._with_reference:
                self._reference = (None, False)
            else:
                self._reference = _reference(self.spec, self.grid)
        return self._reference

    @property
    def shortest(self) -> int | None:
        """The oracle's number of moves on the full map (None when it does not finish): SPL's reference length."""
        return self.reference()[0]

    @property
    def unsolvable(self) -> bool:
        """The oracle on the full map finds no path to a subgoal: the episode ends at once, reported, not looped on."""
        return self.reference()[1]

    # ---- a turn ----------------------------------------------------------------------------------------------
    def turn(self) -> Turn | None:
        """What the model is asked now; None once the episode is over."""
        if self.done:
            return None
        board = self.board()
        goal = self.subgoal
        return Turn(
            board=board,
            agent=self.agent,
            subgoal=(goal[0], self._board_name(board, goal[1])),
            history=tuple(self.history),
            step=self.steps,
            failures=self.failures,
            carrying=self.carrying,
            subgoals=self.subgoals,
        )

    def _board_name(self, board: Board, obj: str) -> str:
        if obj in board.classes:
            return obj
        return next((c for c in board.classes if same_object(c, obj)), obj)

    def fail(self, reason: str) -> str:
        """A counted failure that moves nothing (an unparsable answer); returns the reason."""
        if self.done:
            raise RuntimeError(f"GridSession.fail({reason!r}): {OVER}")
        self.steps += 1
        self._count_failure(reason)
        return reason

    def _count_failure(self, reason: str) -> None:
        self.failures += 1
        self.failure_reasons[reason] += 1

    def move(self, cell) -> str | None:
        """Play the model's next cell: None when the agent moved there; else the failure's reason (counted)."""
        if self.done:
            raise RuntimeError(f"GridSession.move({cell!r}): {OVER}")
        self.steps += 1
        to = _cell(cell)
        reason = "unparsable" if to is None else illegal_reason(self.board(), self.agent, to)
        if reason is None:
            reason = self._walk(to)
        if reason is not None:
            self._count_failure(reason)
            return reason
        self.moves += 1
        self.history.append(to)
        self.trajectory.append(to)
        self._complete()
        return None

    def _walk(self, to: Cell) -> str | None:
        """Execute a legal board move in the env; a reason when the env refuses it (the board was out of date)."""
        g = self.grid_env
        pos = to_grid(to)
        obj = g.grid.get(*pos)
        closed = obj is not None and obj.type == "door" and not obj.is_open and not obj.is_locked
        for action in actions_to(g.agent_dir, self.agent, to, closed_door=closed):
            self._act(action)
        if self.agent != to:
            return f"blocked by {object_name(g.grid.get(*pos)) or 'something'}"
        return None

    def _act(self, action) -> None:
        obs, *_ = self.env.step(action)  # terminated/truncated are MiniGrid's own ends: the session keeps its rules
        self.actions += 1
        self._see(obs)

    # ---- subgoals ----------------------------------------------------------------------------------------------
    def _complete(self) -> None:
        """Do every subgoal that can be done from here, in order."""
        while self.subgoal is not None:
            action, obj = self.subgoal
            if not self._interact(action, obj):
                return
            self.subgoals_done += 1
            self._board = None  # the next subgoal's object is named on the board

    def _adjacent(self, want) -> list[Cell]:
        """Neighbouring board cells whose env content passes ``want(obj)``, fewest turns to face first."""
        g = self.grid_env
        out = []
        for dx, dy in MOVES.values():
            cell = (self.agent[0] + dx, self.agent[1] + dy)
            col, row = to_grid(cell)
            if 0 <= col < g.width and 0 <= row < g.height and want(g.grid.get(col, row)):
                out.append(cell)
        return sorted(out, key=lambda c: len(face(g.agent_dir, self.agent, c)))

    def _face(self, cell: Cell) -> None:
        for action in face(self.grid_env.agent_dir, self.agent, cell):
            self._act(action)

    def _is(self, obj: str):
        return lambda o: o is not None and same_object(object_name(o) or "", obj)

    def _interact(self, action: str, obj: str) -> bool:
        from minigrid.core.actions import Actions

        g = self.grid_env
        if action == "PUT":
            return self._put(obj)
        cells = self._adjacent(self._is(obj))
        if not cells:
            return False
        cell = cells[0]
        self._face(cell)
        if action == "GOTO":
            return True
        pos = to_grid(cell)
        before = g.grid.get(*pos)
        if action == "PICKUP":
            self._act(Actions.pickup)
            ok = g.carrying is before
        elif action == "OPEN":
            if before.type == "door" and before.is_open:
                return True  # opened on the way already: toggling would close it
            self._act(Actions.toggle)
            ok = before.type == "door" and before.is_open
        else:  # TOGGLE: whatever the object does when toggled (a door opens or closes, a box gives its content)
            state = before.encode()
            self._act(Actions.toggle)
            ok = g.grid.get(*pos) is not before or before.encode() != state
        if not ok:
            self.interaction_failures[f"{action} {obj}"] += 1
        return ok

    def _put(self, obj: str) -> bool:
        """Drop what the agent carries on a free cell ahead that is 4-adjacent to ``obj`` (BabyAI's "next to")."""
        from minigrid.core.actions import Actions

        g = self.grid_env
        if g.carrying is None:
            return False
        is_obj = self._is(obj)

        def droppable(cell_obj) -> bool:
            return cell_obj is None

        for cell in self._adjacent(droppable):
            col, row = to_grid(cell)
            if any(
                0 <= col + dc < g.width and 0 <= row + dr < g.height and is_obj(g.grid.get(col + dc, row + dr))
                for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1))
            ):
                carried = g.carrying
                self._face(cell)
                self._act(Actions.drop)
                if g.grid.get(col, row) is carried:
                    return True
                self.interaction_failures[f"PUT {obj}"] += 1
                return False
        return False


def _reference(spec: dict, grid: Grid) -> tuple[int | None, bool]:
    # The whole house as if seen: what the agent has looked at (look_around, the map kept) does not change it.
    full = replace(grid, look_around=True, board=replace(grid.board, map="full"))
    key = hashlib.sha256(json.dumps([spec, asdict(full)], sort_keys=True, default=str).encode()).hexdigest()
    if key not in _REFERENCES:
        s = GridSession(spec, full, reference=False)
        unsolvable = False
        while not s.done:
            move = oracle_move(s.turn())
            if move is None:
                unsolvable = True
                break
            s.move(move)
        if len(_REFERENCES) >= _REFERENCES_KEPT:
            _REFERENCES.pop(next(iter(_REFERENCES)))
        _REFERENCES[key] = (s.moves if s.success else None, unsolvable)
    return _REFERENCES[key]


def run_oracle(spec: dict, grid: Grid, *, reference: bool = True) -> dict:
    """The oracle's whole episode on the agent's own map: what solve stores per problem.

    ``steps``: every turn's :meth:`Turn.to_data` and the move chosen; ``moves``: the cells moved to;
    ``success``, ``unsolvable`` (the full-map oracle finds no path: no step is taken), ``stuck`` (the
    oracle found no path on the agent's own map), ``shortest`` (the full-map oracle's moves), and the
    counts (``actions``, ``subgoals_done``, ``failures``).
    """
    s = GridSession(spec, grid, reference=reference)
    steps, moves, stuck = [], [], False
    while (turn := s.turn()) is not None:
        move = oracle_move(turn)
        if move is None:
            stuck = True
            break
        steps.append({"turn": turn.to_data(), "move": list(move)})
        reason = s.move(move)
        if reason is None:
            moves.append(list(move))
    return {
        "success": s.success,
        "unsolvable": s.unsolvable,
        "stuck": stuck,
        "moves": moves,
        "steps": steps,
        "shortest": s.shortest,
        "actions": s.actions,
        "subgoals_done": s.subgoals_done,
        "subgoals": len(s.subgoals),
        "failures": s.failures,
        "failure_reasons": dict(s.failure_reasons),
        "trajectory": [list(c) for c in s.trajectory],
    }
