"""The rows of an evaluation: which model answers, from where, and a fingerprint of what it is.

``eval.models`` entries:
- a training method (``sft``, ``dpo``, ``cpo``, any registered one): the model that stage saved;
- ``base``: the base_model stage's model (``model.path``, or the tiny model it built);
- ``planner``: the symbolic planner (``eval.planner_mode``), the upper reference (a closed-loop kind's oracle);
- ``random``: a uniformly drawn legal action each turn (the floor; kinds that define it, such as grid);
- a kind's scripted policy (``TaskKind.policies``: the scene kind's ``frontier_search``, ``random_valid``,
  ``expert``, ...): its episodes answer it themselves;
- ``llm``: the run's ``llm`` config as it is (an OpenAI-compatible endpoint, recorded answers, ...);
- anything else: a local model folder, named by its last part, or ``<run>/<stage>`` when that part is ``model``
  (a stage's folder of a run, ``outputs/<run>/sft/model``), so two runs' models tell apart.

A model folder takes a name of its own as ``name=folder`` (``a=/runs/x/sft/model``; the name has no ``/``, so a
folder ``/runs/lr=0.1/model`` stays a folder); on the command line Hydra wants such an entry quoted:
``'eval.models=["a=/runs/x/sft/model","b=/runs/y/sft/model"]'``. The other rows keep their own names (the
report finds the base, planner and random rows by them).

Model folders of the run are read only through ``ctx.path`` (``registry()["sft"].model``): the stages they come from are
evaluate's upstream (:func:`row_stages`), so a retrained model makes the evaluation stale.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pipeline.errors import ConfigError
from pipeline.kinds import policy_rows
from pipeline.models.context import budget_problems
from pipeline.models.folder import folder_fingerprint
from pipeline.stages import registry
from pipeline.stages.base_model import BaseModel, base_model_path
from pipeline.train.methods import methods

BASE_ROW = "base"
KEY = "eval.models"


def row_words() -> list[str]:
    """The entries that are rows of their own (not folders), as an error lists them."""
    return [*sorted(methods()), BASE_ROW, "planner", "random", "llm", *sorted(policy_rows())]


def split_spec(spec: str) -> tuple[str | None, str]:
    """``name=folder`` -> (name, folder); an entry without a name (or a path with ``=`` in it) -> (None, entry)."""
    name, sep, entry = str(spec).partition("=")
    if not sep or "/" in name:
        return None, str(spec)
    return name.strip(), entry.strip()


def spec_problems(models) -> list[str]:
    """The syntax of eval.models' names, checked before any stage runs: a name and a folder on both sides of ``=``,
    the name no row's own, no name twice."""
    out, named = [], []
    words = row_words()
    for spec in (str(m) for m in models):
        name, entry = split_spec(spec)
        if name is None:
            continue
        example = "(name=folder, e.g. a=/runs/x/sft/model)"
        if not name:
            out.append(f"{KEY}: {spec!r}: the name before '=' is empty {example}")
        elif name in words:
            out.append(f"{KEY}: {spec!r}: {name!r} is a row of its own ({', '.join(words)}); pick another name")
        if not entry:
            out.append(f"{KEY}: {spec!r}: no model folder after '=' {example}")
        elif entry in words:
            out.append(f"{KEY}: {spec!r}: only a model folder takes a name; the {entry} row is named {entry!r}")
        named.append(name)
    out += [f"{KEY}: two rows are both named {d!r}" for d in sorted({n for n in named if n and named.count(n) > 1})]
    return out


@dataclass(frozen=True)
class Row:
    name: str  # the label in results and reports
    kind: str  # stage | path | endpoint | llm | planner | random | policy
    source: str  # model folder, endpoint URL, backend, or planner mode
    fingerprint: str  # changes when the model does (a trained stage's manifest hash, the llm config, ...)


def row_stages(cfg: DictConfig) -> tuple[str, ...]:
    """The stages whose models the rows read: the trained methods named, and base_model for ``base``."""
    trained = methods()
    stages = []
    for spec in (str(s) for s in cfg.eval.models):
        if spec in trained:
            stages.append(spec)
        elif spec == BASE_ROW:
            stages.append(BaseModel.name)
    return tuple(dict.fromkeys(stages))


def _folder_row(name: str, kind: str, path: Path, fingerprint: str, template: dict | None = None) -> Row:
    from pipeline.llm.transformers_backend import check_model_dir

    check_model_dir(str(path))  # a clear error before anything loads
    # The chat template arguments change every prompt, so the stored answers of another setting are not these.
    extra = f":{sorted(template.items())!r}" if template else ""
    return Row(name, kind, str(path), f"{fingerprint}:{folder_fingerprint(path)}{extra}")


def _base_template(cfg: DictConfig) -> dict:
    """model.chat_template_kwargs: the base model's, so also the models trained from it (base and stage rows)."""
    model = cfg.get("model")
    kwargs = model.get("chat_template_kwargs") if model is not None else None
    return dict(OmegaConf.to_container(kwargs, resolve=True)) if kwargs else {}


def folder_name(path: Path) -> str:
    """An unnamed folder row's name: its last part, or ``<run>/<stage>`` for a stage's ``model`` folder of a run."""
    if path.name == "model" and path.parent.name and path.parent.parent.name:
        return f"{path.parent.parent.name}/{path.parent.name}"
    return path.name


def resolve_row(spec: str, ctx) -> Row:
    """The row of one eval.models entry; ``name=entry`` names it."""
    name, entry = split_spec(spec)
    row = _resolve(entry, ctx)
    return row if name is None else replace(row, name=name)


def _resolve(spec: str, ctx) -> Row:
    cfg = ctx.config  # a row's fingerprint is part of every answer's key: from the config as composed
    if spec in methods():
        return _folder_row(
            spec, "stage", ctx.path(registry()[spec].model), ctx.upstream_hashes[spec], _base_template(cfg)
        )
    if spec == BASE_ROW:
        path = Path(base_model_path(ctx))
        return _folder_row(BASE_ROW, "path", path, str(path), _base_template(cfg))
    if spec == "planner":
        mode = cfg.eval.planner_mode
        return Row("planner", "planner", str(mode), f"{mode}:{cfg.planner.timeout}")
    if spec == "random":
        return Row("random", "random", "uniform legal", f"random:{cfg.eval.seed}")
    if spec in policy_rows():
        return Row(spec, "policy", policy_rows()[spec], f"policy:{spec}:{cfg.eval.seed}")
    if spec == "llm":
        llm = OmegaConf.to_container(cfg.llm, resolve=True)
        kind = "endpoint" if llm.get("backend") == "openai" else "llm"
        source = llm.get("base_url") if kind == "endpoint" else llm.get("backend")
        if isinstance(source, list):  # a pool of servers
            source = ", ".join(source)
        name = str(llm.get("model") or llm.get("backend"))
        return Row(name, kind, str(source), repr(sorted(llm.items())))
    path = Path(spec).expanduser()
    if not path.is_dir():  # neither a row nor a folder: say which rows there are, not llm.model's message
        rows = ", ".join(row_words())
        raise ConfigError([f"eval.models: {spec!r} is neither a row ({rows}) nor a model folder (no such folder)"])
    return _folder_row(folder_name(path) or spec, "path", path, f"{path.resolve()}")


def resolve_rows(ctx) -> list[Row]:
    """The rows of ``eval.models``, in order; two rows of one name, or a budget no row's model can hold, are refused."""
    rows = [resolve_row(spec, ctx) for spec in ctx.cfg.eval.models]
    names = [r.name for r in rows]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        said = "; name them: eval.models=['a=<folder>','b=<folder>']"
        raise ConfigError([f"{KEY}: two rows are both named {d!r}{said}" for d in dupes])
    problems = [p for r in rows for p in context_problems(r, ctx.config)]
    if problems:
        raise ConfigError(problems)
    return rows


def context_problems(row: Row, cfg: DictConfig) -> list[str]:
    """The evaluation budget (eval.max_new_tokens) must fit the row's model before it answers anything."""
    budget = int(cfg.eval.max_new_tokens)
    if (row.kind == "stage" or row.name == BASE_ROW) and cfg.model.path is None:
        return []  # the tiny smoke-test model (train=tiny): random weights and RoPE, its context is only nominal
    if row.kind in ("stage", "path"):
        return budget_problems(row.source, f"eval.models row {row.name!r}: model", budget, "eval.max_new_tokens")
    if row.kind == "llm":
        llm = OmegaConf.to_container(cfg.llm, resolve=True)
        if llm.get("backend") in ("transformers", "vllm"):
            return budget_problems(
                llm.get("model"),
                "llm.model",
                budget,
                "eval.max_new_tokens",
                llm.get("max_model_len"),
                "llm.max_model_len",
            )
    return []  # the planner, or a server: no folder of ours to read a context from


def model_llm_config(row: Row, cfg: DictConfig) -> dict | DictConfig:
    """The llm config that answers for a model row."""
    if row.kind in ("llm", "endpoint"):
        return cfg.llm
    e = cfg.eval
    # The context check of make_llm must see the evaluation's budget, not the llm group's default.
    out = {
        "backend": e.backend,
        "model": row.source,
        "dtype": e.dtype,
        "sampling": {"max_new_tokens": int(e.max_new_tokens)},
    }
    if e.backend == "transformers":
        out.update(device=e.device, batch_size=int(e.batch_size))
    if row.kind == "stage" or row.name == BASE_ROW:
        out["chat_template_kwargs"] = _base_template(cfg)  # the base model's way of being talked to
    return out


def row_sampling(row: Row, cfg: DictConfig) -> dict | None:
    """The recommended sampling of a row's model (model.sampling, conf/model/), for base and trained rows.

    ``{"temperature", "top_p", "top_k", "min_p"}``; None where the run names none (no model preset, a folder row,
    the planner, the run's llm). evaluate samples with it where the paper samples (it names no greedy decoding).
    """
    if not (row.kind == "stage" or row.name == BASE_ROW):
        return None
    model = getattr(cfg, "model", None)
    s = model.sampling if model is not None else None
    if s is None or s.temperature == 0:
        return None
    return {"temperature": s.temperature, "top_p": s.top_p, "top_k": s.top_k, "min_p": s.min_p}
