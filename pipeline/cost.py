"""What a run will cost before it starts: LLM generations and the most tokens they may write, per stage and row.

Computed from the config alone (nothing is read from earlier stages, nothing is generated), so it can be printed
at the start of ``stage=all``::

    from pipeline.cost import estimate, format_estimate
    log.info("%s", format_estimate(estimate(cfg)))

Each stage gives its own rows (:meth:`pipeline.stages.Stage.cost`; none by default): this module adds them up
over the chain and holds what several stages count with (problems per split, per evaluated family). Every
number is an upper bound: a problem the sampler cannot fill, a plan kind equal to another (the FF plan is
often the optimal one) or an answer that stops early makes the run cheaper. What each built-in stage counts is
in its ``cost`` docstring (gen_domains, make_cot and evaluate generate; the others do not).
"""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import DictConfig, OmegaConf

from pipeline.stages import chain, registry


@dataclass(frozen=True)
class CostRow:
    stage: str
    row: str  # what generates: the llm, a model row and baseline, or the paraphrases
    generations: int  # LLM calls at most
    max_tokens: int  # new tokens at most (generations x the budget of each)


def setting(cfg: DictConfig, dotted: str, default=None):
    """A config value by dotted path, plain (the estimate reads configs that may lack a group)."""
    value = OmegaConf.select(cfg, dotted, default=default)
    return OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value


def unseen(family: str) -> bool:
    from pipeline.families import load_family

    return load_family(family, require_domain=False).unseen


def _family_name(family: str) -> str:
    from pipeline.families import family_name

    return family_name(family)


def split_counts(cfg: DictConfig, family: str) -> dict[str, int]:
    """Problems sample_problems draws for ``family`` at most, per split (train, eval)."""
    name = _family_name(family)
    counts = (setting(cfg, "sample.counts") or {}).get(name)
    if isinstance(counts, dict):
        train, evals = int(counts.get("train") or 0), int(counts.get("eval") or 0)
    else:
        n = int(setting(cfg, "sample.n", 0))
        evals = round(n * float(setting(cfg, "sample.eval_ratio", 0.0)))
        train = n - evals
    if unseen(family):
        return {"train": 0, "eval": train + evals}  # an unseen family is evaluated on, never trained on
    return {"train": train, "eval": evals}


def eval_problems(cfg: DictConfig, family: str) -> int:
    """Problems of ``family`` each model row answers (before ``k``)."""
    if setting(cfg, "eval.benchmark") is not None:
        spec = (setting(cfg, "benchmark.sets") or {}).get(_family_name(family)) or {}
        per_type = spec.get("per_task_type") or {}
        n = sum(int(v) for v in per_type.values()) if per_type else int(spec.get("n") or 0)
    else:
        n = split_counts(cfg, family)["eval"]
    limit = setting(cfg, "eval.limit")
    return min(n, int(limit)) if limit is not None else n


def llm_name(cfg: DictConfig) -> str:
    """The row label of the data stages' LLM."""
    return f"llm {setting(cfg, 'llm.model') or setting(cfg, 'llm.backend')}"


def estimate(cfg: DictConfig) -> list[CostRow]:
    """The generations and most new tokens of each stage and row of the chain ``stage=all`` runs: the targets of
    ``cfg``'s ``stages`` and every stage they need (every stage when null)."""
    stages = registry()
    return [row for name in chain(cfg) for row in stages[name]().cost(cfg)]


def families(cfg: DictConfig) -> list[str]:
    """The run's families, as given."""
    return [str(f) for f in setting(cfg, "families", [])]


def format_estimate(rows: list[CostRow]) -> str:
    """A table of the rows with a total line (upper bounds)."""
    if not rows:
        return "cost estimate: this run generates nothing with an LLM"
    header = ("stage", "row", "generations", "max new tokens")
    body = [(r.stage, r.row, f"{r.generations:,}", f"{r.max_tokens:,}") for r in rows]
    total = ("total", "", f"{sum(r.generations for r in rows):,}", f"{sum(r.max_tokens for r in rows):,}")
    widths = [max(len(line[i]) for line in (header, *body, total)) for i in range(4)]

    def fmt(line) -> str:
        return "  ".join(
            c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(line, widths, strict=False))
        )

    rule = "  ".join("-" * w for w in widths)
    lines = [
        "cost estimate (upper bounds, from the config alone):",
        fmt(header),
        rule,
        *map(fmt, body),
        rule,
        fmt(total),
    ]
    return "\n".join(lines)
