"""VAL's verdict in detail (valid, first bad step, cost) and plan fuzzing, to check the pipeline's validator against.

`val_oracle` says only valid / goal / inapplicable; ADL and cost domains need more:
the step VAL stops at (its ``-v`` trace numbers steps as times 1, 2, ...) and the
metric value it reports for a valid plan. Used by tests/pddl/test_ground_adl.py and
benchmarks/validator_vs_val.py.
"""

from __future__ import annotations

import random
import re
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from support.val_oracle import VALIDATE

_BLOCK = re.compile(r"Checking plan: (\S+)\n(.*?)(?=Checking plan: |\Z)", re.DOTALL)
_HAPPENING = re.compile(r"Checking next happening \(time (\d+)\)")
_VALUE = re.compile(r"Final value: (\S+)")


BAD_PLAN = -1  # Detail.first_invalid_step when VAL refused the plan as a whole ("Bad plan description!")


@dataclass(frozen=True)
class Detail:
    valid: bool  # every step applicable (the goal may still fail)
    goal_reached: bool
    first_invalid_step: int | None  # 0-based
    cost: float | None  # VAL's "Final value" of a plan that reaches the goal


def val_details(domain: Path, problem: Path, plans: list[list[str]]) -> list[Detail]:
    """VAL's verdict on each plan (one Validate process for all of them)."""
    with tempfile.TemporaryDirectory(prefix="p2e-vald-") as tmp:
        files = []
        for i, plan in enumerate(plans):
            path = Path(tmp) / f"plan{i}.txt"
            path.write_text("".join(f"{step}\n" for step in plan))
            files.append(str(path))
        out = subprocess.run(
            [str(VALIDATE), "-v", str(domain), str(problem), *files],
            capture_output=True,
            text=True,
            timeout=600,
            check=False,
        ).stdout
    found = {}
    for path, text in _BLOCK.findall(out):
        if "Plan valid" in text:
            value = _VALUE.search(text)
            found[path] = Detail(True, True, None, float(value.group(1)) if value else None)
        elif "Goal not satisfied" in text:
            found[path] = Detail(True, False, None, None)
        elif "Bad plan description!" in text:
            # VAL's type check refused a step before running the plan (tidybot declares a type named object,
            # which VAL keeps apart from the root type, as Fast Downward and we do not): invalid, at no step.
            found[path] = Detail(False, False, BAD_PLAN, None)
        elif "Plan failed" in text or "Error occurred in validation attempt" in text:
            # The second: a step whose effect (its cost) reads an undefined function value.
            times = _HAPPENING.findall(text)
            found[path] = Detail(False, False, int(times[-1]) - 1 if times else 0, None)
        else:
            raise AssertionError(f"VAL said something this oracle does not know about {path}:\n{text[:800]}")
    missing = [f for f in files if f not in found]
    if missing:
        raise AssertionError(f"VAL gave no verdict for {missing[:3]}:\n{out[:1500]}")
    return [found[f] for f in files]


def fuzzed(plan: list[str], objects_by_type: dict[str, list[str]], types_of: dict[str, str], rng: random.Random):
    """Broken variants of a plan: a step dropped, two steps swapped, one argument replaced by another object
    of its type (so the step stays well-formed and only the semantics can reject it), the plan cut short."""
    out = []
    if len(plan) >= 1:
        i = rng.randrange(len(plan))
        out.append(plan[:i] + plan[i + 1 :])
        out.append(plan[: rng.randrange(len(plan))])
    if len(plan) >= 2:
        i, j = sorted(rng.sample(range(len(plan)), 2))
        swapped = list(plan)
        swapped[i], swapped[j] = swapped[j], swapped[i]
        out.append(swapped)
    for _ in range(3):
        if not plan:
            break
        i = rng.randrange(len(plan))
        name, *args = plan[i].strip("()").split()
        if not args:
            continue
        k = rng.randrange(len(args))
        others = [o for o in objects_by_type.get(types_of.get(args[k], ""), []) if o != args[k]]
        if others:
            args[k] = rng.choice(others)
            out.append(plan[:i] + [f"({name} {' '.join(args)})"] + plan[i + 1 :])
    return out
