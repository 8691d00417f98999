"""Compose the real config and every option of every group (and every experiment); check each against the schema."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from support.paths import REPO
from support.placeholders import FILLED

from pipeline import schema
from pipeline.config import check_schema, stage_config
from pipeline.kinds import kinds

CONF = REPO / "conf"
GROUPS = sorted(p.name for p in CONF.iterdir() if p.is_dir() and any(p.glob("*.yaml")))


def compose_with(*overrides: str):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def options():
    for group in GROUPS:
        for f in sorted((CONF / group).glob("*.yaml")):
            yield group, f.stem


def test_default_config_is_valid():
    cfg = compose_with()
    assert check_schema(cfg) == []
    assert cfg.outputs_dir == "outputs" and cfg.force is False


@pytest.mark.parametrize("group, option", list(options()))
def test_every_option_composes_and_validates(group, option):
    # every key of every preset and experiment is one the schema knows, of the type it states
    filled = FILLED.get(f"{group}={option}", ())
    assert check_schema(compose_with(f"{group}={option}", "model.path=/models/m", *filled)) == []


def test_every_schema_group_is_a_config_key_and_back():
    kinds()  # the task kinds register their groups' schemas (grid, scene)
    cfg = compose_with()
    assert set(schema.groups()) | {f for f in schema.root_schema().__dataclass_fields__} == set(cfg)


def test_planner_presets_differ_only_in_mode():
    base = OmegaConf.to_container(compose_with().planner)
    for option in (p.stem for p in (CONF / "planner").glob("*.yaml")):
        planner = OmegaConf.to_container(compose_with(f"planner={option}").planner)
        assert planner == {**base, "mode": option}


def test_every_problem_is_listed_with_its_path():
    cfg = compose_with(
        "workers=0",
        "sample.dedupe=fuzzy",
        "cot.style=poem",
        "+eval.batchsize=4",
        "train.method=adapter",
        "planner.timeout=-1",
        "llm.sampling.top_p=2",
        "+nonsense=1",
        "families=[nope]",
    )
    problems = check_schema(cfg)
    for part in (
        "workers=0: expected a whole number >= 1",
        "sample.dedupe='fuzzy': expected one of exact, renaming",
        "cot.style='poem': expected one of template, llm, symbolic",
        "eval.batchsize: unknown key",
        "train.method='adapter': expected one of lora, full, qlora",
        "planner.timeout=-1: expected seconds > 0",
        "llm.sampling.top_p=2",
        "nonsense: unknown key",
        "families[0]='nope': family 'nope'",
    ):
        assert sum(part in p for p in problems) == 1, (part, problems)
    assert len(problems) == 9


def test_families_are_checked_on_disk_after_the_schema(tmp_path):
    twin = tmp_path / "blocksworld"  # a folder named like a bundled family: the stages would merge the two
    twin.mkdir()
    problems = check_schema(compose_with(f"families=[blocksworld,{twin}]"))
    assert problems == [
        f"families={['blocksworld', str(twin)]!r}: two families with the same folder name: "
        f"blocksworld, {twin} (both 'blocksworld')"
    ]
    # a malformed list is the schema's to report: nothing is looked up on disk for it
    assert check_schema(compose_with("families=[]")) == ["families=[]: expected a non-empty list such as [blocksworld]"]


def test_a_plugin_group_passes_when_a_stage_hashes_it_or_a_schema_is_registered():
    from dataclasses import dataclass, field

    from pipeline.schema.fields import rule
    from pipeline.stages import Stage, register, unregister

    cfg = compose_with("+toy.n=3")
    assert check_schema(cfg) == ["toy: unknown key; known: " + ", ".join(sorted([*schema.groups(), *_root_keys()]))]

    @register
    class ToyStage(Stage):
        name = "toy_stage"
        config_keys = ("toy",)

    try:
        assert check_schema(cfg) == []  # the stage's own validate_config checks its keys

        @dataclass
        class Toy:
            n: int = field(metadata=rule(min=5))

        schema.register("toy", Toy)
        assert check_schema(cfg) == ["toy.n=3: expected a whole number >= 5"]
    finally:
        unregister("toy_stage")
        del schema.ConfigStore.instance().repo[schema.GROUP]["toy.yaml"]


def test_a_block_of_train_is_allowed_for_a_stage_that_hashes_train():
    from pipeline.stages import Stage, register, unregister

    cfg = compose_with("+train.toy_trainer.beta=2")
    assert check_schema(cfg)[0].startswith("train.toy_trainer: unknown key; known: ")
    assert "dpo" in check_schema(cfg)[0]  # the training methods' own blocks are listed

    @register
    class ToyTrainer(Stage):
        name = "toy_trainer"
        config_keys = ("train",)

    try:
        assert check_schema(cfg) == []  # its block is its own to check
        assert check_schema(compose_with("+eval.toy_trainer=1")) != []  # only where the schema allows stage blocks
    finally:
        unregister("toy_trainer")


def _root_keys():
    return list(schema.root_schema().__dataclass_fields__)


def test_speed_and_control_keys_are_not_hashed():
    cfg = compose_with()
    assert sorted(schema.unhashed_keys(stage_config(cfg, None) | {"workers": 1})) == sorted(
        [
            "stage",
            "run",
            "outputs_dir",
            "force",
            "workers",
            "plugins",
            "stages",
            "trust_remote_code",
            "llm.record",
            "llm.cache_dir",
            "sample.generator_timeout",
            "sample.allow_shortfall",
            "cot.llm.chunk",
            "train.activation_checkpointing",
            "train.report_to",
            "train.save_steps",
            "train.save_total_limit",
            "eval.device",
            "eval.batch_size",
            "eval.chunk",
            "executor.kind",
            "executor.address",
            "executor.num_cpus_per_task",
            "executor.max_in_flight",
            "executor.max_retries",
            "executor.runtime_env",
            "executor.include_dashboard",
        ]
    )
    keys = ("eval", "llm", "planner", "model")
    same = compose_with("eval.batch_size=1", "eval.chunk=3", "eval.device=cpu", "workers=7", "llm.cache_dir=/c")
    assert stage_config(same, keys) == stage_config(cfg, keys)
    assert stage_config(compose_with("eval.k=2"), keys) != stage_config(cfg, keys)
    # sample.batch steers which draws are made: it is hashed
    assert stage_config(compose_with("sample.batch=1"), ("sample",)) != stage_config(cfg, ("sample",))
    openai = compose_with("llm=openai")
    assert stage_config(compose_with("llm=openai", "llm.concurrency=1", "llm.timeout=5"), ("llm",)) == stage_config(
        openai, ("llm",)
    )
    assert "dpo" not in stage_config(cfg, ("train",), ignore=("train.dpo",))["train"]


def test_an_interpolation_that_fails_is_a_problem_not_a_crash():
    problems = check_schema(compose_with("llm.model=${model.nothing}"))
    assert problems == ["llm.model: Interpolation key 'model.nothing' not found"]


def test_hydra_writes_under_the_run_folder(tmp_path):
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config", return_hydra_config=True, overrides=["run=abc", f"outputs_dir={tmp_path}"])
    assert cfg.hydra.run.dir == str(tmp_path / "abc")  # resolving it checks the folder (and creates it)
    assert Path(cfg.hydra.sweep.dir) == tmp_path / "abc"
    assert check_schema(cfg) == []  # Hydra's own node is not the schema's


def test_a_root_key_that_does_not_resolve_is_reported_once():
    assert check_schema(compose_with("run=${nothing}")) == ["run: Interpolation key 'nothing' not found"]
