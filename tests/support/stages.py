"""Stages registered only by the tests (imported with plugins=[support.stages])."""

from __future__ import annotations

import os

from omegaconf import DictConfig

from pipeline.errors import StageFailed
from pipeline.stages import Stage, register


@register
class CountStage(Stage):
    """Squares the numbers 0..n-1; odd ones are rejected. Can crash part way for resume tests."""

    name = "count"
    config_keys = ("count",)

    def validate_config(self, cfg: DictConfig) -> list[str]:
        problems = []
        c = cfg.get("count") or {}
        if not isinstance(c.get("n"), int) or c.get("n") < 0:
            problems.append(f"count.n={c.get('n')!r}: expected a whole number >= 0")
        if not isinstance(c.get("power"), int):
            problems.append(f"count.power={c.get('power')!r}: expected a whole number")
        return problems

    def run(self, ctx):
        crash_at = int(os.environ.get("COUNT_CRASH_AT", "-1"))
        computed = []
        keys = []
        for i in ctx.progress(range(ctx.cfg.count.n), description="count"):
            key = ctx.key("count", i, ctx.cfg.count.power)
            keys.append(key)
            if ctx.store.has(key):
                continue
            if i == crash_at:
                raise KeyboardInterrupt
            computed.append(i)
            if i % 2:
                ctx.store.reject(key, "odd number", value=i)
            else:
                ctx.store.add(key, {"value": i, "result": i ** ctx.cfg.count.power})
        ctx.store.finalize(keys)
        (ctx.dir / "computed.txt").write_text(" ".join(map(str, computed)))
        return {"computed_values": computed}


@register
class AfterCountStage(Stage):
    name = "after_count"
    requires = ("count",)
    config_keys = ()

    def run(self, ctx):
        n = sum(1 for _ in open(ctx.upstream_dir("count") / "records.jsonl"))
        if os.environ.get("AFTER_COUNT_FAIL"):
            raise StageFailed("every input failed")
        return {"upstream_records": n}
