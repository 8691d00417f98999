"""The unseen task families (prepare_experiment, reorganize_room, machine_parts_assembly)
and their generators in pipeline.generators.household."""

from __future__ import annotations

import os
import random
import re

import pytest

from pipeline.families import Family, load_family
from pipeline.generators import household as hh
from pipeline.generators import pddl_name
from pipeline.pddl import parse_task
from pipeline.planners import solve

FAMILIES = {
    "prepare_experiment": hh.prepare_experiment,
    "reorganize_room": hh.reorganize_room,
    "machine_parts_assembly": hh.machine_parts_assembly,
}
SUFFIX = re.compile(r"-\d+$")


def _domain(name: str) -> str:
    return load_family(name).domain_file.read_text()


def _vocab_names(family: Family, key: str) -> set[str]:
    return {pddl_name(v) for v in family.vocabulary[key]}


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_family_loads_as_unseen_with_its_generator(name):
    fam = load_family(name)
    assert fam.family_split == "unseen" and fam.unseen
    assert fam.generator_fn() is FAMILIES[name]
    assert 1 <= fam.sizes["min"] < fam.sizes["max"]
    assert set(fam.vocabulary) == {"objects", "furniture"}
    for key in ("objects", "furniture"):
        names = fam.vocabulary[key]
        assert names and len(names) == len(set(names)), f"{name}: duplicates in vocabulary.{key}"
    assert len(fam.example_problems) >= 2
    assert fam.description_file.read_text().strip()


def test_vocabularies_reach_the_papers_counts():
    """B.2.2: over 300 objects and 50 furniture types across the three families."""
    fams = [load_family(n) for n in FAMILIES]
    assert sum(len(f.vocabulary["objects"]) for f in fams) >= 300
    assert len({v for f in fams for v in f.vocabulary["furniture"]}) >= 50
    # Spot checks that each family got the right lists, written as in the paper.
    by_name = {f.name: f.vocabulary for f in fams}
    assert "pipettes" in by_name["prepare_experiment"]["objects"]
    assert "fume table" in by_name["prepare_experiment"]["furniture"]
    assert "toothbrushes" in by_name["reorganize_room"]["objects"]
    assert "dining table" in by_name["reorganize_room"]["furniture"]
    assert "gearbox" in by_name["machine_parts_assembly"]["objects"]
    assert "assembly bench" in by_name["machine_parts_assembly"]["furniture"]


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_example_problems_parse_and_are_solved(name):
    fam = load_family(name)
    domain = _domain(name)
    for path in fam.example_problems:
        task = parse_task(domain, path.read_text(), str(fam.domain_file), str(path))
        assert not task.strips.is_goal(task.strips.init), path
        result = solve(task, mode="ff", timeout=20)
        assert result.status.found, (path, result.status, result.message)


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_generated_problems_parse_solve_and_use_vocabulary_names(name):
    fam = load_family(name)
    domain = _domain(name)
    furniture = _vocab_names(fam, "furniture")
    objects = _vocab_names(fam, "objects")
    task_types = list(fam.task_types) + [""]
    for i, (size, seed) in enumerate([(1, 0), (3, 1), (6, 2), (9, 3)]):
        tt = task_types[i % len(task_types)]
        d = FAMILIES[name](random.Random(seed), size, tt, fam)
        assert d.size == size
        task = parse_task(domain, d.problem)
        s = task.strips
        assert not s.is_goal(s.init), (name, size, seed)
        # The structured atoms (which spare the sampler a parse) match the text.
        assert d.objects == {o: t for o, t in s.objects.items()}
        assert set(d.init) == set(s.init_atoms)
        assert set(d.goal_pos) == set(s.goal_pos) and not s.goal_neg
        for obj, typ in s.objects.items():
            pool = furniture if typ == "furniture" else objects
            assert SUFFIX.sub("", obj) in pool or obj in pool, (name, obj)
        result = solve(task, mode="ff", timeout=20)
        assert result.status.found, (name, size, seed, tt, result.status)
        assert result.length >= 2


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_generation_is_deterministic_for_a_seed(name):
    fam = load_family(name)
    gen = FAMILIES[name]
    for tt in list(fam.task_types) + [""]:
        a = gen(random.Random(7), 10, tt, fam)
        b = gen(random.Random(7), 10, tt, fam)
        assert a.problem == b.problem and a.meta == b.meta
    assert gen(random.Random(7), 10, "", fam).problem != gen(random.Random(8), 10, "", fam).problem


def test_draw_names_adds_suffixes_when_the_vocabulary_runs_out():
    names = hh.draw_names(random.Random(0), ["rack", "vials"], 5)
    assert len(set(names)) == 5
    assert {SUFFIX.sub("", n) for n in names} == {"rack", "vials"}
    assert {"rack", "vials", "rack-2", "vials-2"} <= set(names)
    taken = {"rack"}
    assert "rack" not in hh.draw_names(random.Random(0), ["rack", "vials"], 2, taken)


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_tiny_vocabularies_still_give_valid_problems(name):
    """Two objects, a container word and one furniture: names repeat with suffixes."""
    real = load_family(name)
    fam = Family(name=name, path=real.path, vocabulary={"objects": ["Lab Box", "bolt"], "furniture": ["bench"]})
    d = FAMILIES[name](random.Random(1), 7, "", fam)
    task = parse_task(_domain(name), d.problem)
    assert len(task.strips.objects) >= 8
    assert all(SUFFIX.sub("", o) in {"lab-box", "bolt", "bench"} for o in task.strips.objects)
    assert solve(task, mode="ff", timeout=20).status.found


def test_vocabulary_names_drop_duplicates_after_conversion():
    assert hh.vocabulary_names(["Dining Table", "dining table", "tv stand"]) == ["dining-table", "tv-stand"]


def test_the_certified_plans_do_not_depend_on_the_hash_seed():
    """Set iteration order follows PYTHONHASHSEED: a plan built from a set's order would differ between runs."""
    import subprocess
    import sys

    code = (
        "import random\n"
        "from pipeline.families import load_family\n"
        "from pipeline.generators import household\n"
        "for name in ('prepare_experiment', 'reorganize_room', 'machine_parts_assembly'):\n"
        "    make, fam = getattr(household, name), load_family(name)\n"
        "    for seed in range(15):\n"
        "        print(make(random.Random(seed), 6, '', fam).meta.get('certified_plan'))\n"
    )
    runs = [
        subprocess.run(
            [sys.executable, "-c", code], env={**os.environ, "PYTHONHASHSEED": seed}, capture_output=True, text=True
        )
        for seed in ("1", "2")
    ]
    assert all(r.returncode == 0 for r in runs), runs[0].stderr
    assert runs[0].stdout == runs[1].stdout and runs[0].stdout.count("(") > 100
