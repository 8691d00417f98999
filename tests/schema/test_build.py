"""The typed config: every composed option and experiment builds to the schema's dataclasses, with the YAML's values."""

from __future__ import annotations

import dataclasses
from enum import Enum
from typing import Any

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from support.paths import REPO
from support.placeholders import FILLED

from pipeline import schema
from pipeline.config import check_schema, plain
from pipeline.schema.build import build
from pipeline.schema.llm import OpenAI, Transformers
from pipeline.schema.train import Grpo, Lora, Train

CONF = REPO / "conf"
GROUPS = sorted(p.name for p in CONF.iterdir() if p.is_dir() and any(p.glob("*.yaml")) and p.name != "hydra")


def composed(*overrides: str) -> dict[str, Any]:
    """The plain config of the composed overrides, which passes the schema check."""
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=list(overrides))
    assert check_schema(cfg) == []
    values, failed = plain(cfg)
    assert not failed
    return values


def to_plain(obj: Any) -> Any:
    """The typed config back to plain values, extra attributes included (what the YAML said)."""
    if dataclasses.is_dataclass(obj):
        return {k: to_plain(v) for k, v in vars(obj).items()}
    if OmegaConf.is_config(obj):  # a key no schema describes: a read-only node of its values
        return OmegaConf.to_container(obj)
    if isinstance(obj, list):
        return [to_plain(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_plain(v) for k, v in obj.items()}
    assert not isinstance(obj, Enum)  # Enum fields keep the YAML's text
    return obj


def options():
    for group in GROUPS:
        for f in sorted((CONF / group).glob("*.yaml")):
            yield f"{group}={f.stem}"


@pytest.mark.parametrize("override", list(options()))
def test_every_option_builds_and_keeps_every_value(override):
    values = composed(override, *FILLED.get(override, ()))
    typed = schema.build_run(values)
    # the same values (floats may have been whole numbers in the YAML: 1 == 1.0)
    assert to_plain(typed) == {k: v for k, v in values.items() if k != "hydra"}


def test_groups_are_their_schemas_types():
    typed = schema.build_run(composed("llm=openai"), blocks={"train.grpo": Grpo})
    assert isinstance(typed.train, Train) and isinstance(typed.train.lora, Lora)
    assert isinstance(typed.train.grpo, Grpo)  # a method's block, built as the schema passed for it
    assert OmegaConf.is_config(typed.train.dpo) and typed.train.dpo.beta == 0.1  # no schema given: a node
    assert isinstance(typed.llm, OpenAI)  # the variant its backend key picks
    assert isinstance(typed.solve.ff, bool)
    assert isinstance(schema.build_run(composed()).llm, Transformers) or typed.llm.backend == "openai"
    assert typed.families == composed()["families"]


def test_a_float_field_holding_a_whole_number_is_a_float():
    typed = schema.build_run(composed("train.learning_rate=1", "train.warmup=0"))
    assert type(typed.train.learning_rate) is float and typed.train.learning_rate == 1.0
    assert type(typed.train.warmup) is float
    assert type(typed.train.epochs) is int


def test_enum_fields_keep_the_yaml_text():
    typed = schema.build_run(composed("train.method=full"))
    assert typed.train.method == "full" and type(typed.train.method) is str


def test_extra_blocks_stay_plain_unless_a_schema_is_given():
    @dataclasses.dataclass
    class Toy:
        beta: float

    value = {"beta": 1, "other": {"x": 1}}

    @dataclasses.dataclass
    class Holder:
        n: int

    held = build({"n": 2, "toy": value}, Holder)
    assert OmegaConf.to_container(held.toy) == value and held.toy.other.x == 1  # allowed extra key: its values
    with pytest.raises(Exception, match="read-only"):
        held.toy.beta = 2  # the typed config is a snapshot: nothing writes to it
    typed = build({"n": 2, "toy": {"beta": 1}}, Holder, blocks={"toy": Toy})
    assert isinstance(typed.toy, Toy) and typed.toy.beta == 1.0 and type(typed.toy.beta) is float


def test_building_does_not_touch_the_plain_config_that_hashes_use():
    values = composed()
    before = OmegaConf.to_yaml(OmegaConf.create(values))
    schema.build_run(values)
    assert OmegaConf.to_yaml(OmegaConf.create(values)) == before


def test_the_run_config_builds_every_registered_stages_block():
    from pipeline.config import typed_config
    from pipeline.schema.train import Cpo, Dpo

    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=["train.dpo.beta=1"])
    typed = typed_config(cfg)  # what ctx.cfg is: the training methods' blocks come from their Method.block
    assert isinstance(typed.train.dpo, Dpo) and type(typed.train.dpo.beta) is float
    assert isinstance(typed.train.cpo, Cpo) and isinstance(typed.train.grpo, Grpo)
