"""Fixtures the stage tests share."""

from __future__ import annotations

import pytest
from support.cot_data import FAST, ready_to_train
from support.pipeline_run import run_stage


@pytest.fixture(scope="session")
def after_sft(tmp_path_factory):
    """A run with make_cot data and a trained tiny sft model: dpo and cpo start from it (each in its own stage
    folder)."""
    out = tmp_path_factory.mktemp("after_sft")
    ready_to_train(out, "demo")
    run_stage(out, "stage=sft", "run=demo", *FAST)
    return out
