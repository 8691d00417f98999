"""Optimal plans for blocksworld (and bw_align) far beyond what A* with LM-cut reaches.

General optimal planners give out around 14 blocks; the paper's BW Hard needs
plans of 30-60 steps (about 15-30 blocks). Blocksworld has structure that a
domain-specific search can use without giving up optimality:

- In the four-operator domain every block *move* is two actions (pick-up or
  unstack, then put-down or stack), and ``rotate`` (bw_align) happens while a
  block is held, so an optimal plan is an optimal sequence of moves.
- Gupta & Nau (1992): if some block can be moved straight to its final
  position, some optimal plan does so now; and some optimal plan moves blocks
  only to their final position or to the table. So a search node either has
  one successor (a constructive move) or branches over which clear,
  misplaced block goes to the table.
- A* with an admissible heuristic: every block not in its final position
  moves at least once; a block that sits above a misplaced block of its own
  goal tower moves at least twice (it must leave before that block moves, and
  cannot be final before it is); each needed quarter turn costs one action.

A block is in its final position when it sits on its goal support, that
support is final (the table always is), and it needs no more rotation. For
bw_align a block with a wrong orientation counts as misplaced until it has been
moved once (and turned while held). Tests check the lengths against Fast
Downward's A* with LM-cut on instances small enough for it.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections import deque

from pipeline.errors import NotBlocksworld
from pipeline.pddl import PlanningTask
from pipeline.planners.types import SolveResult, SolveStatus

TABLE = -1


def _read_task(task: PlanningTask):
    s = task.strips
    need = {"pick-up", "put-down", "stack", "unstack"}
    if not need <= set(s.schemas):
        raise NotBlocksworld(f"needs actions {sorted(need)}; the domain has {sorted(s.schemas)}")
    rotate = "rotate" in s.schemas
    # In bw_align the orientations are objects too (constants of type orientation).
    blocks = sorted(o for o in s.objects if not rotate or s.objects[o] == "block")
    index = {b: i for i, b in enumerate(blocks)}

    def supports(atoms):
        below: dict[int, int] = {}
        for pred, args in atoms:
            if pred == "on":
                below[index[args[0]]] = index[args[1]]
            elif pred == "on-table":
                below[index[args[0]]] = TABLE
        return below

    init_below = supports(s.init_atoms)
    if len(init_below) != len(blocks) or any(p == "holding" for p, _ in s.init_atoms):
        raise NotBlocksworld("the initial state must place every block and leave the hand empty")
    goal_below = supports(s.goal_pos)
    if len(goal_below) != len(blocks) or s.goal_neg:
        raise NotBlocksworld("the goal must give every block its support (on / on-table) and no negative literal")
    allowed = {"on", "on-table", "facing", "clear", "arm-empty"}
    if any(p not in allowed for p, _ in s.goal_pos):
        raise NotBlocksworld("goal atoms other than on, on-table, facing, clear, arm-empty")

    turns = _goal_turns(s, index) if rotate else {}
    return blocks, init_below, goal_below, turns


def _goal_turns(s, index: dict[str, int]) -> dict[int, list[str]]:
    """bw_align: for each block the goal turns, the orientations it passes through while held (its own first)."""
    turns: dict[int, list[str]] = {}
    edges: dict[str, list[str]] = {}
    for pred, args in s.init_atoms:
        if pred == "quarter-turn":
            edges.setdefault(args[0], []).append(args[1])
    facing = {index[a[0]]: a[1] for p, a in s.init_atoms if p == "facing"}
    for pred, args in s.goal_pos:
        if pred == "facing":
            b, want = index[args[0]], args[1]
            path = _turn_path(edges, facing.get(b), want)
            if path is None:
                raise NotBlocksworld(f"block {args[0]} cannot be turned to {want}")
            if path:
                turns[b] = [facing[b], *path]
    return turns


def _turn_path(edges: dict[str, list[str]], start: str | None, goal: str) -> list[str] | None:
    """Orientations after each quarter turn on a shortest way from start to goal."""
    if start is None:
        return None
    prev: dict[str, str | None] = {start: None}
    queue = deque([start])
    while queue:
        cur = queue.popleft()
        if cur == goal:
            path = []
            while prev[cur] is not None:
                path.append(cur)
                cur = prev[cur]
            return path[::-1]
        for nxt in sorted(edges.get(cur, [])):
            if nxt not in prev:
                prev[nxt] = cur
                queue.append(nxt)
    return None


def optimal_moves(init_below, goal_below, turn_cost, max_nodes=500_000, deadline=None):
    """A* in move space. Returns (moves, expanded) with moves as (block, destination), or (None, expanded)."""
    n = len(init_below)
    goal = tuple(goal_below[i] for i in range(n))
    chain = _goal_chains(goal)
    rot = tuple(turn_cost.get(i, 0) for i in range(n))
    analyse = _analyser(goal, chain, rot)
    start = (tuple(init_below[i] for i in range(n)), sum(1 << i for i in rot_blocks(rot)))
    counter = itertools.count()
    _, _, h0 = analyse(*start)
    # Entries (f, -g, tie, g, state): among equal f, deeper nodes first.
    frontier = [(h0, 0, next(counter), 0, start)]
    best_g = {start: 0}
    parent: dict = {start: None}
    expanded = 0
    while frontier:
        _, _, _, g, node = heapq.heappop(frontier)
        if g > best_g.get(node, g):
            continue
        below, pending = node
        above, final, h = analyse(below, pending)
        if h == 0:
            return _moves_to(node, parent), expanded
        expanded += 1
        if expanded > max_nodes or (deadline is not None and expanded % 256 == 0 and time.monotonic() > deadline):
            return None, expanded
        for x, dest in _successor_moves(below, above, final, goal):
            nb = list(below)
            nb[x] = dest
            npend = pending & ~(1 << x)
            child = (tuple(nb), npend)
            cost = 2 + (rot[x] if pending >> x & 1 else 0)
            ng = g + cost
            if ng < best_g.get(child, 1 << 60):
                best_g[child] = ng
                parent[child] = (node, (x, dest))
                _, _, hc = analyse(*child)
                heapq.heappush(frontier, (ng + hc, -ng, next(counter), ng, child))
    return None, expanded


def _goal_chains(goal: tuple[int, ...]) -> list[set[int]]:
    """chain[x]: the blocks strictly below x in its goal tower."""
    chain = []
    for x in range(len(goal)):
        c, y = set(), goal[x]
        while y != TABLE:
            c.add(y)
            y = goal[y]
        chain.append(c)
    return chain


def _analyser(goal, chain, rot):
    """The search's node evaluation: analyse(below, pending) -> (above, final, h), with h the heuristic of
    the module docstring (a closure over the goal, so that each call pays for nothing but the node)."""
    n = len(goal)

    def analyse(below, pending):
        above = [None] * n
        for x in range(n):
            if below[x] != TABLE:
                above[below[x]] = x
        final = [False] * n
        h = 0
        for bottom in (x for x in range(n) if below[x] == TABLE):
            ok, x, stack_below = True, bottom, []
            while x is not None:
                ok = ok and below[x] == goal[x] and not pending >> x & 1
                final[x] = ok
                if not ok:
                    h += 2 + (rot[x] if pending >> x & 1 else 0)
                    # Above a misplaced block of its own goal tower: it must move twice.
                    if any(not final[y] and y in chain[x] for y in stack_below):
                        h += 2
                stack_below.append(x)
                x = above[x]
        return above, final, h

    return analyse


def _successor_moves(below, above, final, goal) -> list[tuple[int, int]]:
    """The moves to try from a node (Gupta & Nau): a constructive move if there is one, as it is all we
    need to try, else each clear misplaced block that is not on the table goes there."""
    clear = [x for x in range(len(below)) if above[x] is None]
    for x in clear:
        if final[x]:
            continue
        dest = goal[x]
        # x may already sit on its goal support and only need turning: it moves back onto it.
        if dest == TABLE or (above[dest] in (None, x) and final[dest]):
            return [(x, dest)]
    return [(x, TABLE) for x in clear if not final[x] and below[x] != TABLE]


def _moves_to(node, parent) -> list[tuple[int, int]]:
    """The moves from the start to ``node``, following the search's parent links."""
    moves = []
    while parent[node] is not None:
        node, move = parent[node]
        moves.append(move)
    return moves[::-1]


def rot_blocks(rot):
    return [i for i, r in enumerate(rot) if r]


def moves_to_actions(moves, blocks, init_below, turns) -> list[str]:
    below = dict(init_below)
    turned: set[int] = set()
    actions = []
    for x, dest in moves:
        src = below[x]
        actions.append(f"(pick-up {blocks[x]})" if src == TABLE else f"(unstack {blocks[x]} {blocks[src]})")
        if x in turns and x not in turned:
            path = turns[x]
            actions += [f"(rotate {blocks[x]} {a} {b})" for a, b in itertools.pairwise(path)]
            turned.add(x)
        actions.append(f"(put-down {blocks[x]})" if dest == TABLE else f"(stack {blocks[x]} {blocks[dest]})")
        below[x] = dest
    return actions


def run_blocksworld_optimal(task: PlanningTask, mode: str, timeout: float, memory_mb: int) -> SolveResult:
    start = time.monotonic()
    result = SolveResult(status=SolveStatus.ERROR, mode=mode, planner="blocksworld-optimal")
    try:
        blocks, init_below, goal_below, turns = _read_task(task)
    except NotBlocksworld as exc:
        result.message = f"not a blocksworld task this solver handles: {exc}"
        return result
    turn_cost = {b: len(p) - 1 for b, p in turns.items()}
    moves, expanded = optimal_moves(init_below, goal_below, turn_cost, deadline=start + timeout)
    result.seconds = time.monotonic() - start
    result.stats = {"expanded": expanded}
    if moves is None:
        result.status, result.message = SolveStatus.TIMEOUT, f"no optimal plan within {timeout:g}s or the node limit"
        return result
    result.status = SolveStatus.SOLVED
    result.plan = moves_to_actions(moves, blocks, init_below, turns)
    return result
