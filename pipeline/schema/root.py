"""The shared top-level keys of every run (conf/config.yaml), and the ``model`` group."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pipeline.schema.fields import rule


@dataclass
class Root:
    stage: str | None = field(metadata=rule(control=True))
    run: str = field(
        metadata=rule(
            pattern=r"[A-Za-z0-9][A-Za-z0-9._-]*", control=True, expect="a name of letters, digits, '.', '_' or '-'"
        )
    )
    outputs_dir: str = field(metadata=rule(min_len=1, control=True, expect="a folder path"))
    # Whether each family exists is pipeline.families.family_problems' to say (it reads the disk), after this check.
    families: list[str] = field(metadata=rule(min_len=1, expect="a non-empty list such as [blocksworld]"))
    force: bool = field(metadata=rule(control=True))
    workers: int = field(metadata=rule(min=1, speed=True))  # the runner gives the same outputs for 1 and N workers
    plugins: list[str] = field(metadata=rule(control=True))
    # null means every stage; an empty list is refused, not read as null (stage=all would run the whole chain).
    stages: list[str] | None = field(metadata=rule(min_len=1, control=True, expect="a non-empty list of stage names"))
    # Whether a model folder's own code may run when it is loaded (pipeline.models.remote_code); not hashed: it
    # decides whether such a folder loads at all, and the folders that load either way load the same.
    trust_remote_code: bool = field(metadata=rule(control=True))


@dataclass
class ModelSampling:
    """The model card's recommended sampling (conf/model/*.yaml), read by the stages that sample with the model."""

    temperature: float = field(metadata=rule(min=0, expect="a number >= 0 (0 is greedy)"))
    top_p: float = field(metadata=rule(gt=0, max=1))
    top_k: int = field(metadata=rule(min=0, expect="a whole number >= 0 (0: no top-k cut)"))
    min_p: float = field(metadata=rule(min=0, max=1))


@dataclass
class Model:
    path: str | None = field(metadata=rule(min_len=1, expect="a model folder (a hub id where online)"))
    name: str | None = field(metadata=rule(min_len=1, expect="a model name"))
    # Extra apply_chat_template arguments (Qwen3's enable_thinking): they change every prompt, so they are hashed.
    chat_template_kwargs: dict[str, Any]
    sampling: ModelSampling
