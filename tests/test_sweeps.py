"""Hydra sweeps (``python -m pipeline -m ...``): each job's own run folder (pipeline/sweep.py) and the Slurm
launcher."""

from __future__ import annotations

import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from support.pipeline_run import CONF, config

from pipeline.__main__ import unknown_option
from pipeline.config import plain, run_name_problem
from pipeline.sweep import MAX_LEN, job_run


def _installed(module: str) -> bool:
    """Whether a module can be imported (find_spec raises, not returns None, when its parent package is missing)."""
    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:
        return False


SUBMITIT = _installed("hydra_plugins.hydra_submitit_launcher")
SAMPLE = ["stage=sample_problems", "families=[bw_classic]", "workers=1"]


def plain_config(tmp_path, *overrides):
    return plain(config(tmp_path, *overrides))[0]


def sweep(tmp_path: Path, *overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pipeline", "-m", f"outputs_dir={tmp_path}", *overrides],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
        timeout=300,
    )


def problems(run_folder: Path) -> list[dict]:
    return [json.loads(x) for x in (run_folder / "sample_problems" / "problems.jsonl").read_text().splitlines()]


# ---- the job's run name ------------------------------------------------------------------------


def test_a_job_run_is_the_run_and_its_overrides_sorted_by_key(tmp_path):
    values = plain_config(tmp_path, "train=qwen3_4b", "cot.style=llm")
    assert job_run("default", ["train=qwen3_4b", "cot.style=llm"], values) == "default__cot.style-llm__train-qwen3_4b"
    assert job_run("default", ["cot.style=llm", "train=qwen3_4b"], values) == "default__cot.style-llm__train-qwen3_4b"


def test_keys_that_change_no_result_stay_out_of_the_name(tmp_path):
    # a rerun with another stage, more workers, force or another executor must reach the same run folder
    values = plain_config(tmp_path, "cot.style=llm", "executor=ray", "eval.batch_size=4")
    unhashed = [
        "stage=report",
        "run=mine",
        "workers=8",
        "force=true",
        "executor=ray",
        "eval.batch_size=4",
        f"outputs_dir={tmp_path}",
    ]
    assert job_run("default", ["cot.style=llm", *unhashed], values) == "default__cot.style-llm"
    assert job_run("default", unhashed, values) == "default"  # nothing that changes results: the run itself


def test_overrides_that_are_no_folder_name_get_a_hash_and_never_collide(tmp_path):
    values = plain_config(tmp_path)
    names = {job_run("default", [f"model.path={p}"], values) for p in ("/ckpt/a_b", "/ckpt_a/b", "/ckpt/a/b")}
    assert len(names) == 3
    for name in names:
        assert name.startswith("default__model.path-ckpt") and run_name_problem(name) is None
    long = job_run("default", [f"model.path=/{'x' * 300}", "families=[bw_classic,blocksworld]"], values)
    assert len(long) <= MAX_LEN and run_name_problem(long) is None
    assert long != job_run("default", [f"model.path=/{'x' * 301}", "families=[bw_classic,blocksworld]"], values)


def test_hydras_own_groups_are_left_to_hydra():
    # plugins add launcher options that conf/hydra/launcher/ does not list
    assert unknown_option(["hydra/launcher=submitit_local", "hydra/launcher=basic"]) is None
    assert "unknown experiment 'paprr'" in unknown_option(["experiment=paprr"])


# ---- a real local sweep ------------------------------------------------------------------------


def test_a_local_sweep_gives_every_job_its_own_run_and_resumes(tmp_path):
    r = sweep(tmp_path, *SAMPLE, "sample.n=4,5", "cot.style=template,llm")
    assert r.returncode == 0, r.stderr
    runs = sorted(p.name for p in tmp_path.iterdir() if (p / "sample_problems" / "manifest.json").exists())
    assert len(runs) == 4 and all(run_name_problem(name) is None for name in runs)  # one run per job
    by_job = {
        (n, style): next(tmp_path / x for x in runs if f"sample.n-{n}" in x and f"cot.style-{style}" in x)
        for n in (4, 5)
        for style in ("template", "llm")
    }
    assert len(set(by_job.values())) == 4
    # sample.n changes the problems; cot.style does not concern sample_problems, so its two jobs agree
    assert len(problems(by_job[4, "template"])) == 4 and len(problems(by_job[5, "template"])) == 5
    assert problems(by_job[4, "template"]) == problems(by_job[4, "llm"])
    assert problems(by_job[5, "template"]) == problems(by_job[5, "llm"])
    assert not (tmp_path / "default" / "sample_problems").exists()  # the base run is nobody's folder
    for folder in by_job.values():
        assert json.loads((folder / "sample_problems" / "manifest.json").read_text())["run"] == folder.name
    # the same sweep again, with more workers and in another order: the same folders, every record reused
    r = sweep(tmp_path, *SAMPLE, "cot.style=llm,template", "sample.n=5,4", "workers=2")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir() if (p / "sample_problems").exists()) == runs
    for folder in by_job.values():
        counts = json.loads((folder / "sample_problems" / "manifest.json").read_text())["counts"]
        assert counts["computed"] == 0 and counts["reused"] > 0, folder.name


def test_a_bad_value_in_a_later_job_stops_the_sweep_before_job_0_runs(tmp_path):
    r = sweep(tmp_path, *SAMPLE, "sample.n=2,0")
    assert r.returncode == 2, r.stderr
    assert re.search(r"sweep job 1 \(.* sample\.n=0\): sample\.n=0: expected a whole number >= 1\n", r.stderr)
    assert "sweep job 0" not in r.stderr and "Traceback" not in r.stderr
    assert not [p.name for p in tmp_path.iterdir() if (p / "sample_problems").exists()]  # no job ran, not even 0


# ---- the Slurm launcher (hydra-submitit-launcher, the optional extra `slurm`) ---------------------


@pytest.mark.skipif(not SUBMITIT, reason="hydra-submitit-launcher is not installed (pip install -e '.[slurm]')")
def test_the_slurm_launcher_composes_and_names_the_plugins_class(tmp_path):
    from hydra.utils import get_class

    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose(
            "config",
            return_hydra_config=True,
            overrides=["hydra/launcher=slurm", f"outputs_dir={tmp_path}", "hydra.launcher.partition=gpu"],
        )
    launcher = cfg.hydra.launcher
    assert get_class(launcher._target_).__name__ == "SlurmLauncher"
    assert launcher.partition == "gpu" and launcher.gpus_per_node == 1 and launcher.array_parallelism == 16
    assert {"timeout_min", "cpus_per_task", "mem_gb", "max_num_timeout", "setup"} <= set(launcher)


@pytest.mark.slow
@pytest.mark.skipif(not SUBMITIT, reason="hydra-submitit-launcher is not installed (pip install -e '.[slurm]')")
def test_a_sweep_through_submitit_names_the_runs_as_the_local_one(tmp_path):
    # submitit_local runs each job in a process of its own from a pickle, as a Slurm node would
    r = sweep(tmp_path, "hydra/launcher=submitit_local", *SAMPLE, "sample.n=4,5")
    assert r.returncode == 0, r.stderr
    runs = sorted(p.name for p in tmp_path.iterdir() if (p / "sample_problems" / "manifest.json").exists())
    values = plain_config(tmp_path, *SAMPLE)
    assert runs == sorted(job_run("default", [*SAMPLE, f"sample.n={n}"], values) for n in (4, 5))
