"""Generators that do what a generator must not: end the process, or never return (hostile/test_family_code.py)."""

import sys
import time
from pathlib import Path


def exits(rng, size, task_type, family):
    sys.exit(0)


def interrupts(rng, size, task_type, family):
    raise KeyboardInterrupt


def hangs(rng, size, task_type, family):
    while True:  # even a generator that swallows every Exception cannot keep the draw
        try:
            time.sleep(0.01)
        except Exception:  # noqa: BLE001, S112 -- the point: the time limit is not an Exception
            continue


def family(tmp_path: Path, generator: str) -> Path:
    """A one-example family folder whose problems come from ``support.misbehaving_family:<generator>``."""
    folder = tmp_path / generator
    (folder / "problems").mkdir(parents=True)
    (folder / "domain.pddl").write_text(
        "(define (domain d) (:predicates (p ?x) (q ?x))"
        " (:action a :parameters (?x) :precondition (p ?x) :effect (and (q ?x) (not (p ?x)))))"
    )
    (folder / "problems" / "p.pddl").write_text(
        "(define (problem s) (:domain d) (:objects o) (:init (p o)) (:goal (q o)))"
    )
    (folder / "description.md").write_text("p becomes q.\n")
    (folder / "family.yaml").write_text(
        f"generator: support.misbehaving_family:{generator}\nsizes: {{min: 1, max: 1}}\n"
    )
    return folder


def returns_dict(rng, size, task_type, family):
    return {"problem": "(define (problem s) (:domain d) (:objects o) (:init (p o)) (:goal (q o)))"}


def two_arguments(rng, size):
    raise AssertionError("never called: its signature is refused before any draw")
