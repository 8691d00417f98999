"""The model card of a trained ``model/``: a README.md with the Hub's YAML header (huggingface_hub's ModelCard).

The header says what the Hub reads (``base_model`` when the run names the hub
id of its model, ``library_name``, ``pipeline_tag``, ``tags``, the eval split's
loss as a ``model-index`` result) and, under ``plan2evolve``, what the run
knows: the run and stage, the make_cot data it trained on (its manifest hash),
where it started, the method and every hyperparameter of the stage's ``train``
block. The body repeats them for a reader. The evaluate stage's success rates
are not in it: that stage runs later and writes only its own folder
(``outputs/<run>/evaluate/``), so the card says where they will be.
"""

from __future__ import annotations

from omegaconf import OmegaConf

from pipeline.train.methods import Method, methods


def hyperparameters(cfg, method: Method) -> dict:
    """The stage's ``train`` settings: the shared keys, its own block, LoRA's only when it trains LoRA."""
    train = OmegaConf.to_container(cfg.train, resolve=True)
    others = {name for name in methods() if name != method.name}
    drop = others | {"tiny", "suggested_model", "accelerate_config"}
    if train.get("method") == "full":
        drop |= {"lora", "qlora"}
    elif train.get("method") == "lora":
        drop.add("qlora")
    return {k: v for k, v in train.items() if k not in drop}


def model_card(cfg, method: Method, metrics: dict, make_cot_manifest: str | None) -> str:
    """The card's text for the model ``method``'s stage trained, with ``metrics`` (metrics.json's)."""
    from huggingface_hub import EvalResult, ModelCard, ModelCardData

    run, stage, config = cfg.run, method.name, method.dataset.removesuffix("_dataset")
    hub_id = cfg.model.get("name")  # a local folder is no Hub id: base_model is left out then
    evals = []
    if metrics.get("eval_loss") is not None:
        evals.append(
            EvalResult(
                task_type="text-generation",
                dataset_type="make_cot",
                dataset_name=f"make_cot ({run})",
                dataset_config=config,
                dataset_split="eval",
                metric_type="loss",
                metric_name="eval loss",
                metric_value=float(metrics["eval_loss"]),
            )
        )
    params = hyperparameters(cfg, method)
    data = ModelCardData(
        base_model=hub_id or None,
        library_name="transformers",
        pipeline_tag="text-generation",
        tags=["plan2evolve", "trl", stage, str(cfg.train.method)],
        model_name=f"{run}/{stage}",
        eval_results=evals or None,
        plan2evolve={
            "run": run,
            "stage": stage,
            "data": {"stage": "make_cot", "config": config, "manifest": make_cot_manifest},
            "init": metrics["init"],
            "start": str(metrics["base_model"]),
            "method": str(cfg.train.method),
            "hyperparameters": params,
        },
    )
    rows = "".join(f"| `{k}` | `{v}` |\n" for k, v in params.items() if not isinstance(v, dict))
    blocks = "".join(f"| `{k}` | `{v}` |\n" for k, v in params.items() if isinstance(v, dict))
    result = {k: metrics.get(k) for k in ("train_loss_first", "train_loss_last", "eval_loss", "steps", "tokens")}
    body = "\n".join(
        [
            f"# {run}/{stage}\n",
            f"{method.summary}. Trained by plan2evolve's `{stage}` stage ({cfg.train.method}) from "
            f"`{metrics['base_model']}` ({metrics['init']}) on the `{config}` config of the run's make_cot "
            "dataset (its train split; its eval split gives the eval loss).\n",
            "## Hyperparameters\n",
            "| key | value |\n| --- | --- |\n" + rows + blocks,
            "## Training\n",
            "| metric | value |\n| --- | --- |\n" + "".join(f"| {k} | {v} |\n" for k, v in result.items()),
            "## Evaluation\n",
            f"Plans scored by the validator: the evaluate stage's tables, in `outputs/{run}/evaluate/` once it has "
            "run (not known when this card is written).\n",
        ]
    )
    return str(ModelCard(f"---\n{data.to_yaml()}\n---\n\n{body}"))
