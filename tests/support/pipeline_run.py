"""Run stages in-process on the real config (faster than a subprocess per call)."""

from __future__ import annotations

from pathlib import Path

from hydra import compose, initialize_config_dir

from pipeline import runner

CONF = Path(__file__).resolve().parents[2] / "conf"


def config(tmp_path: Path, *overrides: str):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        return compose("config", overrides=[f"outputs_dir={tmp_path}", "workers=1", *overrides])


def run_stage(tmp_path: Path, *overrides: str) -> dict:
    """Run one stage; returns its manifest."""
    return runner.run(config(tmp_path, *overrides))[-1]
