"""Compose the real config, and every option of every group."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from support.paths import REPO
from pipeline.config import check_shared

CONF = REPO / "conf"
GROUPS = sorted(p.name for p in CONF.iterdir() if p.is_dir())


def options():
    for group in GROUPS:
        for f in sorted((CONF / group).glob("*.yaml")):
            yield group, f.stem


def test_default_config_is_valid():
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config")
    assert check_shared(cfg) == []
    assert cfg.outputs_dir == "outputs" and cfg.force is False


@pytest.mark.parametrize("group, option", list(options()))
def test_every_option_composes_and_validates(group, option):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=[f"{group}={option}"])
    assert check_shared(cfg) == []


def test_hydra_writes_under_the_run_folder():
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config", return_hydra_config=True, overrides=["run=abc", "outputs_dir=/tmp/o"])
    assert cfg.hydra.run.dir == "/tmp/o/abc"
    assert Path(cfg.hydra.sweep.dir) == Path("/tmp/o/abc")
