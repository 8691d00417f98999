"""Stages registered only by the tests (imported with plugins=[support.stages]).

They use the same contract as the production stages: declared outputs, items
with content keys, a pure per-item function, and a finish step.
"""

from __future__ import annotations

import errno
import os
from dataclasses import dataclass

from omegaconf import DictConfig

from pipeline.errors import StageFailed
from pipeline.outputs import Output
from pipeline.records import Reason, Record, Rejection
from pipeline.stages import Stage, register, registry
from pipeline.work import Item, Outcome


@dataclass
class Square(Record):
    value: int
    result: int


def square(payload: tuple[int, int]) -> Outcome:
    i, power = payload
    if i == int(os.environ.get("COUNT_CRASH_AT", "-1")):
        raise KeyboardInterrupt
    with open(os.environ["COUNT_LOG"], "a") if os.environ.get("COUNT_LOG") else open(os.devnull, "w") as f:
        f.write(f"{i} ")
    if i % 2:
        return Outcome.reject(Rejection(Reason.OTHER, "odd number", info={"value": i}))
    return Outcome.keep(Square(i, i**power))


@register
class CountStage(Stage):
    """Squares the numbers 0..n-1; odd ones are rejected. Can crash part way for resume tests."""

    name = "count"
    config_keys = ("count",)
    squares = Output("squares", "squares.jsonl", Square)
    work = square

    def validate_config(self, cfg: DictConfig) -> list[str]:
        problems = []
        c = cfg.get("count") or {}
        if not isinstance(c.get("n"), int) or c.get("n") < 0:
            problems.append(f"count.n={c.get('n')!r}: expected a whole number >= 0")
        if not isinstance(c.get("power"), int):
            problems.append(f"count.power={c.get('power')!r}: expected a whole number")
        return problems

    def items(self, ctx):
        power = int(ctx.cfg.count.power)
        return [Item(ctx.key("count", i, power), (i, power)) for i in range(ctx.cfg.count.n)]

    def finish(self, ctx, items, outcomes):
        ctx.write("squares", [r for o in outcomes for r in o.records])
        return {"items": len(items)}


@register
class AfterCountStage(Stage):
    name = "after_count"
    requires = ("count",)
    config_keys = ()
    summary = Output("summary", "summary.json", format="json")

    def run(self, ctx):
        n = len(ctx.read(CountStage.squares))
        if os.environ.get("AFTER_COUNT_FAIL"):
            raise StageFailed("every input failed")
        if os.environ.get("AFTER_COUNT_DISK_FULL"):  # what a write on a full disk raises
            raise OSError(errno.ENOSPC, "No space left on device", str(ctx.dir / "summary.json"))
        ctx.write("summary", {"upstream_records": n})
        return {"upstream_records": n}


@register
class PeekStage(Stage):
    """Reads what it may not: another stage's undeclared output, and a stage it does not require."""

    name = "peek"
    requires = ("count",)
    config_keys = ()
    summary = Output("summary", "summary.json", format="json")

    def run(self, ctx):
        target = os.environ.get("PEEK", "count:nothing")
        stage, output = target.split(":")
        ctx.read(registry()[stage].output(output))
        ctx.write("summary", {})
