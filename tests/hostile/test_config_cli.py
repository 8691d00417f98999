"""Hostile configs and command lines: each is exit 2 with a message naming the key, never a silent wrong
run, never a traceback, and nothing written before the run name and outputs_dir are checked."""

from __future__ import annotations

import shutil
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from support.paths import REPO
from support.unprivileged import raised_as_nobody, shared_tmp

from pipeline import runner
from pipeline.__main__ import QUICKSTART, with_quickstart
from pipeline.config import check_schema, run_dir
from pipeline.errors import ConfigError, OutputLocationError
from pipeline.stages import registry

CONF = REPO / "conf"


def cli(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pipeline", *args], capture_output=True, text=True, cwd=tmp_path, timeout=60, check=False
    )


def compose_with(*overrides: str):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def tree(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


# ---- silent wrong runs ---------------------------------------------------------------------------


def test_an_unknown_experiment_is_exit_2_naming_the_ones_that_exist(tmp_path):
    r = cli(tmp_path, "stage=solve", "experiment=paprr", f"outputs_dir={tmp_path / 'out'}")
    assert r.returncode == 2, r.stderr
    assert "unknown experiment 'paprr' (did you mean paper?)" in r.stderr
    assert all(e in r.stderr for e in ("paper", "quickstart", "teacher_student"))
    assert "Config search path" not in r.stderr  # Hydra's own message is not what the user reads
    assert "Traceback" not in r.stderr and not (tmp_path / "out").exists()


def test_an_unknown_option_of_any_group_is_exit_2_and_known_ones_pass(tmp_path):
    r = cli(tmp_path, "stage=solve", "llm=vlm", f"outputs_dir={tmp_path / 'out'}")
    assert r.returncode == 2 and "unknown llm 'vlm' (did you mean vllm?)" in r.stderr, r.stderr
    from pipeline.__main__ import unknown_option

    assert unknown_option(["experiment=paper", "llm=replay", "train=tiny", "sample.n=3", "--cfg", "job"]) is None
    assert unknown_option(["train.lr=1", "families=[bw_classic]", "model.path=/x"]) is None  # keys, not groups


def test_two_families_with_the_same_folder_name_are_refused_naming_both(tmp_path):
    shutil.copytree(REPO / "domains" / "bw_classic", tmp_path / "bw_classic")
    other = str(tmp_path / "bw_classic")
    problems = check_schema(compose_with(f"families=[bw_classic,{other}]"))
    assert len(problems) == 1 and "same folder name" in problems[0], problems
    assert "bw_classic, " + other in problems[0]
    assert check_schema(compose_with("families=[bw_classic,bw_hard]")) == []


def test_no_stage_but_other_keys_is_the_quickstart_with_those_keys():
    assert with_quickstart([]) == QUICKSTART
    assert with_quickstart(["outputs_dir=/scratch"]) == [*QUICKSTART, "outputs_dir=/scratch"]
    # the user's own keys win, and a stage or an experiment of their own is not the quickstart
    assert with_quickstart(["run=mine", "--cfg", "job"]) == [
        "stage=all",
        "experiment=quickstart",
        "run=mine",
        "--cfg",
        "job",
    ]
    assert with_quickstart(["stage=solve", "workers=1"]) == ["stage=solve", "workers=1"]
    assert with_quickstart(["experiment=paper"]) == ["experiment=paper"]
    assert with_quickstart(["+stage=solve"]) == ["+stage=solve"]


@pytest.mark.parametrize("experiment", ["quickstart", "r2c_quickstart", "r2c_four_parts", "orionnav_quickstart"])
def test_a_quickstart_experiment_without_a_stage_runs_its_whole_chain(experiment):
    """The README's `python -m pipeline experiment=r2c_quickstart`: the quickstarts name stage=all themselves."""
    assert compose_with(f"experiment={experiment}").stage == "all"
    assert compose_with(f"experiment={experiment}", "stage=solve").stage == "solve"  # the command line wins
    # the paper's protocol costs GPU-hours: without a stage it is still refused, naming the stages
    assert compose_with("experiment=paper").stage is None


def test_the_quickstart_elsewhere_composes_as_the_quickstart(tmp_path):
    r = cli(tmp_path, f"outputs_dir={tmp_path / 'scratch'}", "--cfg", "job")
    assert r.returncode == 0, r.stderr
    job = OmegaConf.create(r.stdout)
    assert (job.stage, job.run, job.outputs_dir) == ("all", "quickstart", str(tmp_path / "scratch"))
    assert "bw_classic" in job.families


# ---- the run name and outputs_dir, before Hydra writes -------------------------------------------


@pytest.mark.parametrize("run", ["../../x", "../sibling", "a/b", "/abs"])
def test_a_run_that_is_a_path_writes_nothing_anywhere(tmp_path, run):
    out = tmp_path / "a" / "b" / "out"
    out.mkdir(parents=True)
    (tmp_path / "a" / "b" / "sibling").mkdir()
    before = tree(tmp_path)
    r = cli(tmp_path, "stage=solve", f"run={run}", f"outputs_dir={out}")
    assert r.returncode == 2 and f"run='{run}'" in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert tree(tmp_path) == before


def test_outputs_dir_under_proc_is_exit_2_naming_it(tmp_path):
    r = cli(tmp_path, "stage=solve", "outputs_dir=/proc/x")
    assert r.returncode == 2 and "outputs_dir /proc/x cannot be created" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_outputs_dir_that_is_a_file_or_not_writable_names_the_path(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("")
    with pytest.raises(OutputLocationError, match=f"outputs_dir {afile} is a file"):
        run_dir(str(afile), "r")
    with pytest.raises(OutputLocationError, match=f"outputs_dir {afile / 'sub'} cannot be created"):
        run_dir(str(afile / "sub"), "r")
    with pytest.raises(ConfigError, match="run='..': expected"):
        run_dir(str(tmp_path), "..")
    assert run_dir(str(tmp_path / "o"), "r") == str(tmp_path / "o" / "r")
    assert tree(tmp_path / "o") == ["r"]  # the write probe leaves nothing


def test_a_read_only_outputs_dir_names_the_path():
    ro = shared_tmp() / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        raised = raised_as_nobody(lambda: run_dir(str(ro), "r"))
        assert raised == ("OutputLocationError", f"outputs_dir {ro} is not writable: Permission denied")
        assert list(ro.iterdir()) == []
    finally:
        shutil.rmtree(ro.parent)


# ---- config values: never a traceback -----------------------------------------------------------

# The defaults, and each llm backend for the keys of its own (the other groups have one schema each).
VARIANTS = [pytest.param((), "", id="defaults")] + [
    pytest.param((f"llm={b}",), "llm.", id=f"llm={b}") for b in ("openai", "vllm", "transformers")
]


def numeric_keys(node, path: str = ""):
    """Dotted paths of every number, and of every list of numbers, in a plain config."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from numeric_keys(value, f"{path}.{key}" if path else str(key))
    elif isinstance(node, list):
        if node and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in node):
            yield path
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield path


@pytest.mark.parametrize("overrides, under", VARIANTS)
def test_every_numeric_key_set_to_text_zero_or_negative_is_accepted_or_named(overrides, under, monkeypatch):
    from pipeline.stages import sample_problems

    # The families do not change in this test: parse their examples once, not once per value.
    monkeypatch.setattr(sample_problems, "_family_problems", cache(sample_problems._family_problems))
    cfg = compose_with(*overrides)
    # The built-in stages: other tests may have registered stages of their own in this process.
    stages = [cls() for cls in registry().values() if cls.__module__.startswith("pipeline.")]
    runner.check_config(cfg, stages)  # the composition itself is valid
    # Unresolved: a key that is an interpolation (gen_domains.walk: ${sample.generic}) is set where it points.
    keys = [k for k in numeric_keys(OmegaConf.to_container(cfg, resolve=False)) if k.startswith(under)]
    assert len(keys) > (30 if not under else 3), keys  # the walk found the groups' numbers
    for key in keys:
        original = OmegaConf.select(cfg, key)
        for value in ("abc", 0, -1):
            OmegaConf.update(cfg, key, value, merge=False)
            try:
                runner.check_config(cfg, stages)
            except ConfigError as exc:
                assert any(p.startswith(key) for p in exc.problems), (key, value, exc.problems)
            # any other exception fails the test with its traceback
        OmegaConf.update(cfg, key, original, merge=False)


def test_the_issues_bad_values_are_exit_2_each_named(tmp_path):
    bad = [
        "sample.eval_ratio=abc",
        "sample.train_ratio=5",
        "sample.give_up_after=abc",
        "cot.template.backtrack=abc",
        "sample.batch=0",
        "sample.max_draws_per_problem=0",
    ]
    r = cli(tmp_path, "stage=all", f"outputs_dir={tmp_path / 'out'}", *bad)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert f"invalid configuration ({len(bad)} problem(s))" in r.stderr
    for override in bad:
        assert f"  - {override.split('=')[0]}=" in r.stderr, override


def test_an_empty_stages_list_is_exit_2_naming_stages_not_the_whole_chain(tmp_path, monkeypatch):
    """``stages=[]`` once fell through to every stage (with experiment=paper: GPU training); families=[] is refused."""

    def no_stage_runs(cfg, stage):
        raise AssertionError(f"stage {stage.name} started")

    monkeypatch.setattr(runner, "execute", no_stage_runs)
    cfg = compose_with("stage=all", "stages=[]", f"outputs_dir={tmp_path / 'out'}")
    with pytest.raises(ConfigError) as raised:
        runner.run(cfg)
    assert raised.value.exit_code == 2
    assert raised.value.problems == ["stages=[]: expected a non-empty list of stage names or null (every stage)"]
    assert any(p.startswith("stages=[]: expected a non-empty list") for p in check_schema(cfg))
    assert check_schema(compose_with("stages=null")) == []


@pytest.mark.parametrize(
    "args, said",
    [
        (
            ["experiment=quickstart", "experiment=r2c_quickstart"],
            "experiment= given 2 times (quickstart, r2c_quickstart)",
        ),
        (["experiment=[quickstart,r2c_quickstart]"], "experiment=[quickstart,r2c_quickstart]: one experiment a run"),
    ],
)
def test_two_experiments_are_refused_not_merged(tmp_path, args, said):
    # Hydra composed both, the later winning key by key (issue 30).
    r = cli(tmp_path, *args)
    assert r.returncode == 2 and said in r.stderr and "Traceback" not in r.stderr
    assert not any(tmp_path.iterdir())  # nothing written


def test_a_family_path_through_dot_dot_is_no_family_named_dot_dot():
    # "bw_classic/.." was domains/ itself, read as a family named ".." (issue 30).
    problems = check_schema(compose_with("families=[bw_classic/..]"))
    assert any("family 'bw_classic/..' is neither a folder under" in p for p in problems), problems
    assert check_schema(compose_with("families=[bw_classic]")) == []
