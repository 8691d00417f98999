"""Problem fingerprints for deduplication: exact, and up to renaming objects.

Up to renaming uses colour refinement (1-dimensional Weisfeiler-Leman) on the
atoms of the initial state and goal: objects start coloured by type (constants
by name, since they cannot be renamed), and each round an object's colour
absorbs the colours of the atoms it occurs in. Renamed copies of a problem
always get the same fingerprint; different problems could in principle share
one (WL cannot tell some symmetric structures apart), which would only drop a
problem, never keep a duplicate.
"""

from __future__ import annotations

import hashlib
from collections import defaultdict

from pipeline.pddl.ground import StripsTask


def _h(obj) -> str:
    return hashlib.sha1(repr(obj).encode()).hexdigest()[:16]


def _parts(task: StripsTask) -> list[tuple[str, str, tuple[str, ...]]]:
    return (
        [("init", p, a) for p, a in task.init_atoms]
        + [("goal", p, a) for p, a in task.goal_pos]
        + [("not-goal", p, a) for p, a in task.goal_neg]
    )


def exact_key(task: StripsTask) -> str:
    """Same objects, same initial state, same goal (order does not matter)."""
    return _h((sorted(task.objects.items()), sorted(_parts(task))))


def renaming_key(task: StripsTask) -> str:
    """Equal for problems that differ only by a renaming of their (non-constant) objects."""
    parts = _parts(task)
    color = {o: ("const", o) if o in task.constants else ("type", t) for o, t in task.objects.items()}
    color = {o: _h(c) for o, c in color.items()}
    occurrences: dict[str, list[tuple[int, int]]] = defaultdict(list)
    for i, (_, _, args) in enumerate(parts):
        for pos, o in enumerate(args):
            occurrences[o].append((i, pos))
    for _ in range(len(color)):
        new = {}
        for o in color:
            sig = sorted(
                (parts[i][0], parts[i][1], pos, tuple(color[a] for a in parts[i][2])) for i, pos in occurrences[o]
            )
            new[o] = _h((color[o], sig))
        stable = len(set(new.values())) == len(set(color.values()))
        color = new
        if stable:
            break
    return _h(sorted((role, pred, tuple(color[a] for a in args)) for role, pred, args in parts))
