"""A family's generator and a plugin are code the pipeline calls but did not write: whatever they do, the stage
ends with a clear error or a rejected draw, never with exit status 0 and no manifest, never silently hung."""

from __future__ import annotations

import _thread
import json
import os
import threading

import pytest
from support.misbehaving_family import family
from support.pipeline_run import config

from pipeline import runner
from pipeline.errors import PipelineError

# Seconds after which a stage that should have given up on a hung generator is taken for hung itself.
HUNG = 20


def raised_by(cfg) -> BaseException | None:
    try:
        runner.run(cfg)
    except BaseException as exc:  # noqa: BLE001 -- a SystemExit or KeyboardInterrupt must not escape the test
        return exc
    return None


@pytest.mark.parametrize(
    "generator, words", [("exits", "called sys.exit(0)"), ("interrupts", "raised KeyboardInterrupt")]
)
def test_a_generator_that_ends_the_process_is_the_familys_error_not_exit_0(tmp_path, monkeypatch, generator, words):
    # As under `python -m pipeline`: the handlers are installed and no signal came, so the interrupt is the code's.
    monkeypatch.setattr("pipeline.signals._installed_pid", os.getpid())
    monkeypatch.setattr("pipeline.signals._received", None)
    folder = family(tmp_path, generator)
    cfg = config(tmp_path, "stage=sample_problems", "run=t", f"families=[{folder}]", "sample.n=2")
    exc = raised_by(cfg)
    assert isinstance(exc, PipelineError) and exc.exit_code == 2, repr(exc)
    assert str(exc).startswith(f"family '{generator}': its generator support.misbehaving_family:{generator} {words}")
    assert not (tmp_path / "t" / "sample_problems" / "manifest.json").exists()
    if generator == "interrupts":  # while a user's Ctrl-C (SIGINT came) is still the interrupt it is
        monkeypatch.setattr("pipeline.signals._received", 2)
        assert type(raised_by(cfg)) is KeyboardInterrupt


def test_a_plugin_that_exits_on_import_is_a_config_error_naming_it(tmp_path):
    exc = raised_by(config(tmp_path, "stage=sample_problems", "run=t", "plugins=[support.exiting_plugin]"))
    assert isinstance(exc, PipelineError) and exc.exit_code == 2, repr(exc)
    assert "plugins: importing 'support.exiting_plugin' called sys.exit(0)" in str(exc)


def test_a_generator_that_never_returns_is_a_rejected_draw_not_a_hung_stage(tmp_path):
    from pipeline.errors import StageFailed
    from pipeline.records import Reason

    folder = family(tmp_path, "hangs")
    cfg = config(
        tmp_path,
        "stage=sample_problems",
        "run=t",
        f"families=[{folder}]",
        "sample.n=1",
        "sample.max_draws_per_problem=2",
        "sample.generator_timeout=0.2",
    )
    # Without a limit the stage never returns: after a while the test interrupts it (a KeyboardInterrupt).
    watchdog = threading.Timer(HUNG, _thread.interrupt_main)
    watchdog.start()
    try:
        exc = raised_by(cfg)
    finally:
        watchdog.cancel()
    assert isinstance(exc, StageFailed) and "timeout" in str(exc), repr(exc)
    rejected = [json.loads(line) for line in (tmp_path / "t" / "sample_problems" / "rejected.jsonl").open()]
    assert [r["reason"] for r in rejected] == [Reason.TIMEOUT] * 2
    assert rejected[0]["detail"] == "the generator gave no problem within sample.generator_timeout=0.2s"
    # Not cached: a rerun (with a longer limit, say) draws them again
    cache = tmp_path / "t" / "sample_problems" / "cache.jsonl"
    assert not cache.exists() or not cache.read_text().strip()
