"""The stage of a training method: what every training stage declares, reads and hashes the same way.

A stage made from a :class:`~pipeline.train.methods.Method` reads make_cot's
dataset the method names and the model it starts from (the base_model stage's,
or an earlier method's with ``train.init``), trains with the method's TRL
trainer and declares the same outputs as every other training stage. See
:mod:`pipeline.train.driver` for resume and docs/adding-a-training-method.md.
"""

from __future__ import annotations

from typing import ClassVar

from omegaconf import DictConfig

from pipeline.outputs import Output
from pipeline.stages import Stage, register, registry, unregister
from pipeline.train import driver, settings
from pipeline.train.methods import Method, add_method, drop_method, methods
from pipeline.train.model import start_stage, upstream_of


class TrainingStage(Stage):
    method: ClassVar[Method]
    requires = ("make_cot",)  # and the stage of the starting model (see upstream)
    config_keys = ("train",)  # model.path reaches it through the base_model stage's manifest
    # Every training stage's outputs; each method's stage class binds them to itself (registry()["sft"].model).
    model = Output("model", "model", format="folder")  # merged, with its tokenizer: what evaluate loads
    metrics = Output("metrics", "metrics.json", format="json")
    adapter = Output("adapter", "adapter", format="folder", optional=True)  # LoRA only
    loss_plot = Output("loss_plot", "loss.png", format="folder")  # a picture the stage draws (no record format)
    checkpoints = Output("checkpoints", "checkpoints", format="folder", optional=True)  # per key: resume from the last

    def upstream(self, cfg: DictConfig) -> tuple[str, ...]:
        return (*self.requires, *self.method.reads, upstream_of(self.method, cfg))

    def after(self) -> tuple[str, ...]:
        # In a chain, after every model it may start from (train.init chooses one).
        return (*self.requires, *self.method.reads, *(start_stage(s) for s in self.method.starts))

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        """Other methods' blocks, the tiny model's shape (base_model's), and train.init when there is no choice."""
        others = tuple(f"train.{name}" for name in methods() if name != self.name)
        fixed_start = ("train.init",) if len(self.method.starts) == 1 else ()
        return (*others, *fixed_start, "train.tiny", "train.suggested_model")

    def validate_config(self, cfg: DictConfig) -> list[str]:
        return settings.check(cfg, self.method)

    def run(self, ctx) -> dict:
        return driver.run(ctx, self.method)


def training_stage(method: Method) -> type[TrainingStage]:
    """The stage class of one method."""
    doc = f"{method.name}: {method.summary}."
    blocks = {f"train.{method.name}": method.block} if method.block is not None else {}
    attrs = {"name": method.name, "method": method, "config_blocks": blocks, "__doc__": doc, "__module__": __name__}
    return type(f"{method.name.title().replace('_', '')}Stage", (TrainingStage,), attrs)


def register_method(method: Method) -> Method:
    """Add a training method and its stage (after the stages already registered)."""
    stages = registry()  # the built-in stages first, so the chain keeps its order
    if method.name in stages and method.name not in methods():
        raise ValueError(f"training method {method.name}: a stage of that name exists and is not a training method")
    add_method(method)
    register(training_stage(method))
    return method


def unregister_method(name: str) -> None:
    """Remove a method and its stage (for tests that register their own)."""
    if drop_method(name):
        unregister(name)
