"""A test-only stage whose per-item function kills its own worker process once (plugins=[support.ray_stage]).

Item ``killcount.kill_at`` SIGKILLs the process computing it the first time (a marker file in
``killcount.marker_dir`` says it happened), as a lost Ray worker or node would; a retry computes it.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

from pipeline.outputs import Output
from pipeline.stages import Stage, register
from pipeline.work import Item, Outcome
from support.stages import Square


def square_or_die(payload: tuple[int, int, str]) -> Outcome:
    i, kill_at, marker_dir = payload
    marker = Path(marker_dir) / f"killed-{i}"
    if i == kill_at and not marker.exists():
        marker.touch()
        os.kill(os.getpid(), signal.SIGKILL)
    (Path(marker_dir) / f"computed-{i}-{os.getpid()}-{os.urandom(4).hex()}").touch()  # one file per computation
    return Outcome.keep(Square(i, i * i))


@register
class KillCountStage(Stage):
    """Squares 0..n-1; one item's first computation kills its worker."""

    name = "killcount"
    config_keys = ("killcount",)
    outputs = (Output("squares", "squares.jsonl", Square),)
    work = square_or_die

    def validate_config(self, cfg):
        c = cfg.get("killcount") or {}
        return [] if isinstance(c.get("n"), int) and c.get("marker_dir") else ["killcount: expected n and marker_dir"]

    def items(self, ctx):
        c = ctx.cfg.killcount
        return [Item(ctx.key("killcount", i), (i, int(c.kill_at), str(c.marker_dir))) for i in range(c.n)]

    def finish(self, ctx, items, outcomes):
        ctx.write("squares", [r for o in outcomes for r in o.records])
        return {"items": len(items)}
