"""StageContext.stream: map's outcomes one by one, in item order, cached ones read back when their turn comes."""

from __future__ import annotations

from pathlib import Path

from support.pipeline_run import config

from pipeline.records import Reason, Rejection
from pipeline.runner import StageContext
from pipeline.stages.solve import Solve
from pipeline.work import Item, Outcome


def _ctx(tmp_path: Path, *overrides: str) -> StageContext:
    folder = tmp_path / "run" / "solve"
    folder.mkdir(parents=True, exist_ok=True)
    return StageContext(config(tmp_path, *overrides), Solve(), folder.parent, folder)


class Counted:
    """A batch work function (runs in this process) that records which payloads it was given."""

    def __init__(self):
        self.calls: list[str] = []

    def __call__(self, payloads: list[str]) -> list[Outcome]:
        self.calls += payloads
        return [Outcome.reject(Rejection(Reason.TIMEOUT, f"made {p}")) for p in payloads]


def _made(outcome: Outcome) -> str:
    return outcome.rejections[0].detail


def test_outcomes_come_in_item_order_one_at_a_time_mixing_cached_and_new(tmp_path):
    items = [Item(k, k) for k in ("a", "b", "c", "d")]
    first = _ctx(tmp_path)
    fn = Counted()
    assert [_made(o) for o in first.map(fn, items[1:3], batch=1)] == ["made b", "made c"]
    first.cache.compact()

    ctx, fn = _ctx(tmp_path), Counted()
    stream = ctx.stream(fn, items, batch=1)
    item, outcome = next(stream)
    assert (item.key, _made(outcome), fn.calls) == ("a", "made a", ["a"])  # nothing after "a" was asked yet
    rest = list(stream)
    assert [(i.key, _made(o), o.reused) for i, o in rest] == [
        ("b", "made b", True),
        ("c", "made c", True),
        ("d", "made d", False),
    ]
    assert fn.calls == ["a", "d"] and dict(ctx.tally) == {"reused": 2, "computed": 2}
    assert [r.detail for r in ctx.rejections] == ["made a", "made b", "made c", "made d"]
    assert ctx.cache.used == ["a", "b", "c", "d"]  # known once the stream is consumed


def test_a_key_listed_twice_is_done_once_and_given_twice_without_the_cache(tmp_path):
    ctx, fn = _ctx(tmp_path), Counted()
    items = [Item("a", "a"), Item("b", "b"), Item("a", "a")]
    got = [(i.key, _made(o)) for i, o in ctx.stream(fn, items, batch=1, cache=False)]
    assert got == [("a", "made a"), ("b", "made b"), ("a", "made a")]
    assert fn.calls == ["a", "b"] and len(ctx.rejections) == 2  # collected once a key


def test_force_computes_every_item_again(tmp_path):
    first = _ctx(tmp_path)
    first.map(Counted(), [Item("a", "a")], batch=1)
    ctx, fn = _ctx(tmp_path, "force=true"), Counted()
    assert [_made(o) for _, o in ctx.stream(fn, [Item("a", "a")], batch=1)] == ["made a"]
    assert fn.calls == ["a"] and ctx.tally["reused"] == 0
