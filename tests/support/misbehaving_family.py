"""Generators that do what a generator must not: end the process, or never return (hostile/test_family_code.py)."""

import sys
import time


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
