"""The obfuscation map: a bijection of names over every bundled domain, and plans valid exactly when mapped."""

from __future__ import annotations

import random
import re
from pathlib import Path

import pytest
from support.paths import REPO
from support.val_oracle import val_verdicts

from pipeline.families import load_family
from pipeline.generators.blocksworld import generate
from pipeline.pddl import load_task, parse_domain, parse_task, validate_actions
from pipeline.pddl.obfuscate import (
    MYSTERY_WORDS,
    OBJECT_PREFIX,
    RESERVED,
    UNMAPPED,
    ObfuscationError,
    ObfuscationMap,
    describe,
    domain_names,
)
from pipeline.planners import solve

DOMAINS = sorted(p for p in (REPO / "domains").iterdir() if (p / "domain.pddl").exists())
MAPS = [(d, style, seed) for d in DOMAINS for style, seed in (("mystery", 0), ("random", 3))]
_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")


def _map(folder: Path, style: str, seed: int) -> ObfuscationMap:
    return ObfuscationMap.for_domain((folder / "domain.pddl").read_text(), style, seed)


def _tokens(text: str) -> set[str]:
    return set(re.findall(r"[^\s()]+", re.sub(r";[^\n]*", "", text).lower()))


@pytest.mark.parametrize(("folder", "style", "seed"), MAPS, ids=[f"{d.name}@{s}" for d, s, _ in MAPS])
def test_the_domain_names_map_one_to_one_and_back(folder, style, seed):
    m = _map(folder, style, seed)
    images = list(m.symbols.values())
    assert sorted(m.symbols) == domain_names((folder / "domain.pddl").read_text()) and len(m.symbols) >= 3
    assert len(set(images)) == len(images)  # distinct
    assert all(_NAME.match(i) and i not in RESERVED and "-" not in i for i in images)  # valid, apart from objects
    if style == "mystery":
        assert set(images) <= set(MYSTERY_WORDS)
    back = m.inverse()
    assert all(back.name(image) == name for name, image in m.symbols.items())


@pytest.mark.parametrize(("folder", "style", "seed"), MAPS, ids=[f"{d.name}@{s}" for d, s, _ in MAPS])
def test_the_mapped_domain_parses_alike_and_names_nothing_of_the_original(folder, style, seed):
    text = (folder / "domain.pddl").read_text()
    m = _map(folder, style, seed)
    mapped = m.text(text)
    a, b = parse_domain(text), parse_domain(mapped)
    assert len(a.actions) == len(b.actions) and len(a.fluents) == len(b.fluents)
    assert len(a.user_types) == len(b.user_types) and len(a.all_objects) == len(b.all_objects)
    assert {m.name(x.name) for x in a.actions} == {x.name for x in b.actions}
    assert not _tokens(mapped) & set(domain_names(text))  # comments dropped, every name replaced
    assert _tokens(m.inverse().text(mapped)) == _tokens(text)  # the inverse gives the original back
    assert not set(domain_names(text)) & _tokens(describe(mapped))  # the twin's description leaks no name


def test_object_names_map_injectively_apart_from_the_domain_and_back():
    m = _map(REPO / "domains" / "reorganize_room", "mystery", 0)
    names = [f"b{i}" for i in range(40)] + ["cup", "cap", "red-cup", "red_cup", "kitchen", "o-x", "holding"]
    images = [m.name(n) for n in names]
    assert len(set(images)) == len(names)
    assert all(_NAME.match(i) for i in images)
    assert all(i.startswith(OBJECT_PREFIX) for n, i in zip(names, images, strict=True) if n not in m.symbols)
    assert m.name("holding") == m.symbols["holding"]  # one name, one image, whatever it names
    assert not set(images) & (set(m.symbols) - {"holding"})
    assert [m.inverse().name(i) for i in images] == names
    # A name no original maps to comes back marked: no PDDL name, so a plan holding it is invalid there.
    assert m.inverse().name("stack") == UNMAPPED + "stack"
    fake = OBJECT_PREFIX + m._encode("holding", back=False)  # the cipher's image of a name the table maps
    assert m.inverse().name(fake) == UNMAPPED + fake
    # Keywords, reserved words, variables' '?' and numbers are kept.
    assert m.text("(:action x :parameters (?a - object) :precondition (and (not (= ?a ?a))))").split()[0:2] == [
        "(:action",
        m.name("x"),
    ]
    assert m.name(":strips") == ":strips" and m.name("either") == "either" and m.name("12") == "12"
    assert m.name("?x").startswith("?") and m.inverse().name(m.name("?x")) == "?x"


def test_seeds_and_styles_give_other_maps_and_the_same_seed_the_same():
    text = (REPO / "domains" / "bw_classic" / "domain.pddl").read_text()
    a, b = ObfuscationMap.for_domain(text, "mystery", 0), ObfuscationMap.for_domain(text, "mystery", 0)
    assert a.symbols == b.symbols and a.name("b1") == b.name("b1")
    assert ObfuscationMap.for_domain(text, "mystery", 1).symbols != a.symbols
    assert ObfuscationMap.for_domain(text, "random", 0).symbols != a.symbols
    with pytest.raises(ObfuscationError, match="mystery, random"):
        ObfuscationMap.for_domain(text, "caesar", 0)


def _plans(task, rng: random.Random) -> list[list[str]]:
    """A planner's plan (reaches the goal), a random walk (applicable, goal not reached), and broken ones."""
    found = solve(task, "ff", timeout=20).plan
    walk = [a.text for a in task.strips.random_walk(task.strips.init, 4, rng)[0]]
    assert found and walk
    broken = [found[1:], found[:1] * 2 + found[1:], list(reversed(found))]
    return [found, walk, *[b for b in broken if b]]


def _verdict(task, plan):
    v = validate_actions(task.strips, plan)
    return v.valid, v.goal_reached, v.success, v.first_invalid_step, v.steps_applied


@pytest.mark.parametrize("folder", DOMAINS, ids=[d.name for d in DOMAINS])
def test_plans_are_valid_in_the_twin_exactly_when_in_the_original_by_ours_and_val(folder, tmp_path):
    m = _map(folder, "mystery", 7)
    domain_file, problem_file = folder / "domain.pddl", min((folder / "problems").glob("*.pddl"))
    task = load_task(domain_file, problem_file)
    twin_domain, twin_problem = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    twin_domain.write_text(m.text(domain_file.read_text()))
    twin_problem.write_text(m.text(problem_file.read_text()))
    twin = load_task(twin_domain, twin_problem)
    assert twin.strips.init_atoms == frozenset(m.atoms(task.strips.init_atoms))
    plans = _plans(task, random.Random(folder.name))
    mapped = [m.plan(p) for p in plans]
    verdicts = [_verdict(task, p) for p in plans]
    assert [_verdict(twin, p) for p in mapped] == verdicts
    assert verdicts[0][2] and verdicts[1][0] and not all(v[0] for v in verdicts[2:])  # each kind is there
    assert [m.inverse().plan(p) for p in mapped] == plans
    # Vice versa: plans found in the twin, mapped back, are valid in the original.
    back = _plans(twin, random.Random(folder.name + "twin"))
    assert [_verdict(task, m.inverse().plan(p)) for p in back] == [_verdict(twin, p) for p in back]
    # VAL, the validator of record, agrees on both sides.
    assert val_verdicts(twin_domain, twin_problem, mapped) == val_verdicts(domain_file, problem_file, plans)


def test_a_plan_with_an_original_name_is_invalid_in_the_twin():
    folder = REPO / "domains" / "bw_classic"
    m = _map(folder, "random", 1)
    task = load_task(folder / "domain.pddl", folder / "problems" / "p01-stack-3.pddl")
    twin = parse_task(m.text(task.domain_text), m.text(task.problem_text))
    plan = solve(task, "ff", timeout=20).plan
    assert validate_actions(twin.strips, m.plan(plan)).success
    assert not validate_actions(twin.strips, plan).valid  # the original names mean nothing there
    assert not validate_actions(task.strips, m.inverse().plan(plan)).valid


def test_a_generated_draft_maps_to_the_problem_its_mapped_text_parses_to():
    folder = REPO / "domains" / "bw_classic"
    text = (folder / "domain.pddl").read_text()
    m = ObfuscationMap.for_domain(text, "mystery", 2)
    draft = generate(random.Random(5), 5, "reorder", load_family("bw_classic"))
    twin = m.draft(draft)
    parsed = parse_task(m.text(text), twin.problem).strips
    built = parsed.instance(twin.objects, twin.init, twin.goal_pos, twin.goal_neg)
    assert parsed.init_atoms == built.init_atoms == frozenset(twin.init) == frozenset(m.atoms(draft.init))
    assert set(parsed.goal_pos) == set(twin.goal_pos) and twin.target == m.atoms(draft.target)
    assert twin.task_type == draft.task_type and twin.size == draft.size
    assert all(b.startswith(OBJECT_PREFIX) for tower in twin.meta["goal_towers"] for b in tower)
    assert not _tokens(twin.problem) & (set(domain_names(text)) | set(draft.objects) | {"bw_classic-reorder-5"})
