"""What a run will cost before it starts: LLM generations and the most tokens they may write, per stage and row.

Computed from the config alone (nothing is read from earlier stages, nothing is generated), so it can be printed
at the start of ``stage=all``::

    from pipeline.cost import estimate, format_estimate
    log.info("%s", format_estimate(estimate(cfg)))

Every number is an upper bound: a problem the sampler cannot fill, a plan kind equal to another (the FF plan is
often the optimal one) or an answer that stops early makes the run cheaper. What is counted:

- gen_domains (``gen_domains.source=llm``): per family one generation and up to ``gen_domains.max_repairs``
  repairs, each up to ``llm.sampling.max_new_tokens``;
- make_cot (``cot.style`` llm or direct): per problem of a seen family (train and eval splits, ``sample.counts``
  or ``sample.n`` with ``sample.eval_ratio``) one answer per plan kind of ``cot.plans`` (direct, or
  ``cot.per_problem=one``: one per problem);
  with ``cot.paraphrase=llm`` one more generation per train-split record;
- evaluate: per row of ``eval.models`` x ``eval.baselines`` one answer per problem (``k`` for majority and
  pass_k), up to ``eval.max_new_tokens``, over the evaluation set: the eval split of the seen families and every
  problem of the unseen ones, or with ``eval.benchmark`` the ``benchmark.sets`` sizes; at most ``eval.limit`` a
  family. The planner row generates nothing and is left out.
"""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import DictConfig, OmegaConf

from pipeline.stages import chain

SAMPLED = ("majority", "pass_k")  # baselines that answer k times a problem


@dataclass(frozen=True)
class CostRow:
    stage: str
    row: str  # what generates: the llm, a model row and baseline, or the paraphrases
    generations: int  # LLM calls at most
    max_tokens: int  # new tokens at most (generations x the budget of each)


def _get(cfg: DictConfig, dotted: str, default=None):
    value = OmegaConf.select(cfg, dotted, default=default)
    return OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value


def _unseen(family: str) -> bool:
    from pipeline.families import load_family

    return load_family(family, require_domain=False).unseen


def _family_name(family: str) -> str:
    from pipeline.families import family_name

    return family_name(family)


def split_counts(cfg: DictConfig, family: str) -> dict[str, int]:
    """Problems sample_problems draws for ``family`` at most, per split (train, eval)."""
    name = _family_name(family)
    counts = (_get(cfg, "sample.counts") or {}).get(name)
    if isinstance(counts, dict):
        train, evals = int(counts.get("train") or 0), int(counts.get("eval") or 0)
    else:
        n = int(_get(cfg, "sample.n", 0))
        evals = round(n * float(_get(cfg, "sample.eval_ratio", 0.0)))
        train = n - evals
    if _unseen(family):
        return {"train": 0, "eval": train + evals}  # an unseen family is evaluated on, never trained on
    return {"train": train, "eval": evals}


def eval_problems(cfg: DictConfig, family: str) -> int:
    """Problems of ``family`` each model row answers (before ``k``)."""
    if _get(cfg, "eval.benchmark") is not None:
        spec = (_get(cfg, "benchmark.sets") or {}).get(_family_name(family)) or {}
        per_type = spec.get("per_task_type") or {}
        n = sum(int(v) for v in per_type.values()) if per_type else int(spec.get("n") or 0)
    else:
        n = split_counts(cfg, family)["eval"]
    limit = _get(cfg, "eval.limit")
    return min(n, int(limit)) if limit is not None else n


def _llm_name(cfg: DictConfig) -> str:
    return f"llm {_get(cfg, 'llm.model') or _get(cfg, 'llm.backend')}"


def _label(model: str, baseline: str, k: int) -> str:
    suffix = {"plain": "", "prompt_cot": "+prompt_cot", "majority": f"+majority@{k}", "pass_k": f"+pass@{k}"}
    return f"{model}{suffix.get(baseline, '+' + baseline)}"


def estimate(cfg: DictConfig) -> list[CostRow]:
    """The generations and most new tokens of each stage and row of the chain ``stage=all`` runs: the targets of
    ``cfg``'s ``stages`` and every stage they need (every stage when null)."""
    stages = None if _get(cfg, "stages") is None else chain(cfg)
    wanted = (lambda s: True) if stages is None else (lambda s: s in stages)
    families = [str(f) for f in _get(cfg, "families", [])]
    budget = int(_get(cfg, "llm.sampling.max_new_tokens", 0))
    rows: list[CostRow] = []

    if wanted("gen_domains") and _get(cfg, "gen_domains.source") == "llm":
        n = len(families) * (1 + int(_get(cfg, "gen_domains.max_repairs", 0)))
        rows.append(CostRow("gen_domains", _llm_name(cfg), n, n * budget))

    if wanted("make_cot"):
        seen = [f for f in families if not _unseen(f)]
        counts = {f: split_counts(cfg, f) for f in seen}
        style = _get(cfg, "cot.style")
        one = style == "direct" or _get(cfg, "cot.per_problem") == "one"
        per_problem = 1 if one else len(_get(cfg, "cot.plans") or [])
        if style in ("llm", "direct"):
            n = sum((c["train"] + c["eval"]) * per_problem for c in counts.values())
            rows.append(CostRow("make_cot", f"{_llm_name(cfg)} ({style} answers)", n, n * budget))
        if _get(cfg, "cot.paraphrase") == "llm":
            n = sum(c["train"] * per_problem for c in counts.values())
            rows.append(CostRow("make_cot", f"{_llm_name(cfg)} (paraphrases)", n, n * budget))

    if wanted("evaluate"):
        # A benchmark is every family of its sets, whatever `families` (the training families) lists.
        evaluated = list(_get(cfg, "benchmark.sets") or {}) if _get(cfg, "eval.benchmark") is not None else families
        problems = sum(eval_problems(cfg, f) for f in evaluated)
        k = int(_get(cfg, "eval.k", 1))
        eval_budget = int(_get(cfg, "eval.max_new_tokens", 0))
        for model in (str(m) for m in _get(cfg, "eval.models", [])):
            if model == "planner":
                continue  # the symbolic planner: no generation
            for baseline in _get(cfg, "eval.baselines", []):
                n = problems * (k if baseline in SAMPLED else 1)
                rows.append(CostRow("evaluate", _label(model, baseline, k), n, n * eval_budget))
    return rows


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
