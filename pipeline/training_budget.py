"""What a training stage will hold and take, printed before ``stage=all`` starts: effective batch, memory, GPU-hours.

From the config alone, as :mod:`pipeline.cost` is, beside its LLM rows:

- the effective batch: ``train.per_device_batch_size`` x ``train.gradient_accumulation_steps`` x the processes of
  ``train.accelerate_config``'s ``num_processes`` (1 without one: a plain process);
- full fine-tuning's memory for the model's weights, gradients and Adam's states, at the parameter count of
  ``model.path``'s config.json (a Llama-style decoder: embeddings, attention, gated MLP; "unknown" without one),
  sharded over the processes under ZeRO-3, and what the preset offloads to host memory. Activations are left
  out: they depend on the rows' lengths and on activation checkpointing;
- GPU-hours: unknown. They would be the training tokens over a measured tokens/s of this model on this GPU and
  preset, and the repository holds no such figure (sft's metrics.json records one after a run); inventing one
  would print a number nobody measured. The tokens at most (rows x epochs x train.max_length) are printed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import yaml

from pipeline.cost import families, setting, split_counts
from pipeline.families import REPO_ROOT

GIB = 1024**3


@dataclass(frozen=True)
class Layout:
    """Bytes a parameter for weights, gradients and Adam's states, and where the preset keeps each."""

    weights: int
    gradients: int
    adam: int  # fp32 moments, and under DeepSpeed the fp32 master weights
    sharded: bool  # ZeRO-3: each of the processes holds 1/N of all three
    offloaded: tuple[str, ...]  # parts kept in host memory


def preset(cfg) -> dict:
    """``train.accelerate_config``'s settings ({} without one; relative paths from the repository root)."""
    name = setting(cfg, "train.accelerate_config")
    if not name:
        return {}
    path = Path(name).expanduser()
    path = path if path.is_absolute() else REPO_ROOT / path
    if not path.exists():
        return {}  # the driver says the preset's file is missing when the stage starts
    return yaml.safe_load(path.read_text()) or {}


def processes(acc: dict) -> int:
    return int(acc.get("num_processes") or 1)


def layout(acc: dict) -> Layout:
    ds = acc.get("deepspeed_config") or {}
    if acc.get("distributed_type") == "DEEPSPEED":
        # bf16 weights and gradients; fp32 master weights and Adam's two moments (4 + 4 + 4 bytes)
        offloaded = []
        if ds.get("offload_param_device") == "cpu":
            offloaded.append("weights")
        if ds.get("offload_optimizer_device") == "cpu":
            # ZeRO-Offload steps Adam on the CPU: the gradients are reduced into host memory for it
            offloaded += ["gradients", "Adam states"]
        return Layout(2, 2, 12, int(ds.get("zero_stage") or 0) == 3, tuple(offloaded))
    # a plain process or DDP with bf16 autocast: fp32 weights and gradients, Adam's two fp32 moments
    return Layout(4, 4, 8, False, ())


def parameters(model_path: str | None) -> int | None:
    """The parameter count of a Llama-style decoder (Qwen3, Llama, Gemma) from its config.json, or None."""
    if not model_path:
        return None
    file = Path(model_path).expanduser() / "config.json"
    try:
        c = json.loads(file.read_text())
    except (OSError, ValueError):
        return None
    c = c.get("text_config", c)  # multimodal configs (Gemma 3) nest the decoder's
    try:
        h, layers, inner, vocab = c["hidden_size"], c["num_hidden_layers"], c["intermediate_size"], c["vocab_size"]
    except KeyError:
        return None
    heads = c.get("num_attention_heads", 1)
    head_dim = c.get("head_dim") or h // heads
    kv = c.get("num_key_value_heads", heads)
    attention = 2 * h * heads * head_dim + 2 * h * kv * head_dim  # q and o; k and v
    per_layer = attention + 3 * h * inner + 2 * h  # gate, up and down; two norms
    embeddings = vocab * h * (1 if c.get("tie_word_embeddings", False) else 2)
    return embeddings + layers * per_layer + h


def training_rows(cfg) -> int:
    return sum(split_counts(cfg, f)["train"] for f in families(cfg))


def lines(cfg, stages: list[str]) -> list[str]:
    """The print for the training stages among ``stages`` (none: [])."""
    from pipeline.stages import registry
    from pipeline.train.stage import TrainingStage

    trained = [s for s in stages if isinstance(registry()[s](), TrainingStage)]
    if not trained:
        return []
    acc = preset(cfg)
    per_device = int(setting(cfg, "train.per_device_batch_size", 1))
    accumulation = int(setting(cfg, "train.gradient_accumulation_steps", 1))
    n = processes(acc)
    where = setting(cfg, "train.accelerate_config") or "a plain process"
    out = [
        f"training ({', '.join(trained)}), under {where}:",
        f"  effective batch: {per_device} per device x {accumulation} accumulation x {n} process(es) = "
        f"{per_device * accumulation * n} rows an optimizer step",
        "  " + memory(cfg, acc, n),
    ]
    epochs, max_length = setting(cfg, "train.epochs"), setting(cfg, "train.max_length")
    rows = training_rows(cfg)
    tokens = f"{rows * int(epochs) * int(max_length):,}" if epochs and max_length else "unknown"
    out.append(
        f"  GPU-hours: unknown (no measured tokens/s for this model, GPU and preset in the repository); tokens at "
        f"most {tokens} ({rows:,} rows x {epochs} epochs x train.max_length {max_length})"
    )
    return out


def memory(cfg, acc: dict, n: int) -> str:
    method = setting(cfg, "train.method")
    if method != "full":
        return f"memory: train.method={method} trains an adapter; the full fine-tuning estimate does not apply"
    params = parameters(setting(cfg, "model.path"))
    if params is None:
        return "memory for full fine-tuning: unknown (model.path has no config.json to count parameters from)"
    lay = layout(acc)
    share = n if lay.sharded else 1
    parts = {"weights": lay.weights, "gradients": lay.gradients, "Adam states": lay.adam}
    each = ", ".join(f"{k} {params * b / share / GIB:.1f}" for k, b in parts.items())
    total = params * sum(parts.values()) / share / GIB
    sharded = f" a process (ZeRO-3 over {n})" if lay.sharded else " a process"
    off = f"; in host memory: {', '.join(lay.offloaded)}" if lay.offloaded else "; all on the GPU"
    return (
        f"memory for full fine-tuning, {params / 1e9:.2f}B parameters: {each} = {total:.1f} GiB{sharded}{off}; "
        "activations not included"
    )
