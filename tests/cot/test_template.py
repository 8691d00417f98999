"""Template CoT: every statement agrees with the simulator, on several domains and plan kinds."""

from __future__ import annotations

import random
import re
from dataclasses import replace

import pytest
from support.paths import BLOCKSWORLD, BW_ALIGN, LOGISTICS, REPO

from pipeline.cot.checks import check_reasoning
from pipeline.cot.template import check_claims, template_cot
from pipeline.pddl import load_task
from pipeline.planners import solve


def _cases():
    out = []
    for folder in (BLOCKSWORLD, BW_ALIGN, LOGISTICS):
        for prob in sorted((folder / "problems").glob("*.pddl"))[:2]:
            out.append((folder / "domain.pddl", prob))
    for fam in ("prepare_experiment", "machine_parts_assembly"):
        prob = min((REPO / "domains" / fam / "problems").glob("*.pddl"))
        out.append((REPO / "domains" / fam / "domain.pddl", prob))
    return out


@pytest.fixture(scope="module", params=_cases(), ids=lambda c: f"{c[0].parent.name}-{c[1].stem}")
def solved(request):
    domain, problem = request.param
    task = load_task(domain, problem)
    plans = {}
    for mode in ("optimal", "gbfs-add"):
        r = solve(task, mode, 30)
        assert r.status.found, (mode, r.message)
        plans[mode] = r.plan
    return task, plans


def test_every_claim_agrees_with_the_simulator(solved):
    task, plans = solved
    for mode, plan in plans.items():
        for seed in range(3):
            cot = template_cot(
                task.strips, plan, random.Random(seed), optimal=mode == "optimal", alternatives=2, backtrack=1.0
            )
            kinds = {c.kind for c in cot.claims}
            assert {"precondition", "effect"} <= kinds
            assert check_claims(task.strips, plan, cot.claims) == []
            assert check_reasoning(task.strips, plan, cot.text) == []
            # each step is in the text, in order, and the answer ends with the plan
            assert cot.text.rstrip().endswith("</FINAL>")
            positions = [cot.text.index(f"Step {k + 1}") for k in range(len(plan))]
            assert positions == sorted(positions)


def test_the_claim_checker_catches_a_false_statement(solved):
    task, plans = solved
    plan = plans["optimal"]
    cot = template_cot(task.strips, plan, random.Random(0))
    pre = next(c for c in cot.claims if c.kind == "precondition")
    flipped = [replace(pre, value=not pre.value)] + [c for c in cot.claims if c is not pre]
    assert check_claims(task.strips, plan, flipped)
    hyp = next((c for c in cot.claims if c.hypothetical), None)
    if hyp is not None:
        assert check_claims(task.strips, plan, [replace(hyp, value=not hyp.value)])


def test_phrasing_varies_with_the_seed_but_the_facts_do_not(solved):
    task, plans = solved
    plan = plans["optimal"]
    a = template_cot(task.strips, plan, random.Random(1), alternatives=0, backtrack=0)
    b = template_cot(task.strips, plan, random.Random(2), alternatives=0, backtrack=0)
    assert a.text != b.text

    def key(c):
        return (c.step, c.state, c.atom, c.value, c.kind)

    assert sorted(map(key, a.claims)) == sorted(map(key, b.claims))


def test_optimality_is_claimed_only_when_asked():
    task = load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p01.pddl")
    plan = solve(task, "optimal", 30).plan
    assert "fewest possible" in template_cot(task.strips, plan, random.Random(0), optimal=True).text
    assert "fewest possible" not in template_cot(task.strips, plan, random.Random(0), optimal=False).text


def test_a_plan_that_misses_the_goal_is_refused():
    task = load_task(BLOCKSWORLD / "domain.pddl", BLOCKSWORLD / "problems" / "p01.pddl")
    plan = solve(task, "optimal", 30).plan
    with pytest.raises(ValueError, match="goal"):
        template_cot(task.strips, plan[:-1], random.Random(0))
    with pytest.raises(ValueError):
        template_cot(task.strips, ["(no-such-action a)"], random.Random(0))


_ATOM_TEXT = re.compile(r"\([^()]*\)")


def _check_line_sets(line: str) -> dict[str, set[str]]:
    """The atoms a step's state-check line states, by what it says of them (every phrasing the writer has)."""
    out = {"pre": set(), "neg": set(), "add": set(), "del": set()}
    for sentence in re.split(r"(?<=[.)✓])\s+(?=[A-Z(])", line):
        atoms = set(_ATOM_TEXT.findall(sentence))
        if sentence.startswith(("Preconditions:", "Its precondition", "Check:")):
            out["pre"] |= atoms
        elif sentence.startswith("It also needs"):
            out["neg"] |= atoms
        elif sentence.startswith(("Now true:", "After it,", "It adds")):
            out["add"] |= atoms
        elif sentence.startswith(("No longer true:", "It removes")) or sentence.rstrip(".").endswith("false"):
            out["del"] |= atoms
    return out


def test_the_text_states_what_unified_planning_simulates(solved):
    """Read preconditions and effects back out of the text (not the claims) and check them with UP."""
    from unified_planning.engines.sequential_simulator import UPSequentialSimulator

    task, plans = solved
    problem = task.problem
    plan = plans["optimal"]
    cot = template_cot(task.strips, plan, random.Random(3), alternatives=1, backtrack=0.5)
    sim = UPSequentialSimulator(problem)
    state = sim.get_initial_state()

    def holds(st, atom: str) -> bool:
        name, *args = atom.strip("()").split()
        return st.get_value(problem.fluent(name)(*[problem.object(a) for a in args])).is_true()

    for k, action in enumerate(plan):
        name, *args = action.strip("()").split()
        nxt = sim.apply(state, problem.action(name), [problem.object(a) for a in args])
        assert nxt is not None, action
        check_line = cot.sections[k + 1].splitlines()[2]
        stated = _check_line_sets(check_line)
        assert stated["pre"] or stated["neg"] or check_line.startswith("It has no preconditions"), check_line
        assert all(holds(state, a) for a in stated["pre"]), (k, check_line)
        assert not any(holds(state, a) for a in stated["neg"]), (k, check_line)
        assert all(holds(nxt, a) and not holds(state, a) for a in stated["add"]), (k, check_line)
        assert all(not holds(nxt, a) and holds(state, a) for a in stated["del"]), (k, check_line)
        state = nxt
