"""gen_domains: one PDDL domain per family, from the reference, from an LLM, or learned from demonstrations.

``gen_domains.source``:
- ``reference``: copy the family's curated ``domain.pddl``;
- ``llm``: prompt with the family's description, example problems and a few
  demonstrations; extract the PDDL; run the validation suite (parses, example
  and sampled problems solvable, demonstrations replay); on failure send the
  paper's repair prompt with the precise error, up to ``max_repairs`` rounds;
  then prune by hill climbing (drops that keep the suite passing and the
  plans valid in the validated domain);
- ``learn``: safe action-model learning (SAM) from ``demos.jsonl``, or from
  ``gen_domains.demos`` problems sampled and solved with the reference domain.

Whenever a reference domain exists, the manifest gets the generated domain's
soundness (share of its plans the reference accepts) and completeness (share
of reference plans it accepts) on ``quality.problems`` sampled problems.

Outputs: ``domains.jsonl`` (a DomainResult per family), ``pddl/<family>/domain.pddl``,
every LLM attempt (prompt, answer, error, tokens) in ``attempts.jsonl``, and a
summary per family in the manifest. A family that never validates is rejected
(``no_valid_domain``) and the others go on; the stage exits non-zero only when
every family failed. Reference and learned domains are made in parallel worker
processes; LLM domains one family at a time in this process.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass, replace

from omegaconf import DictConfig, OmegaConf

from pipeline import cost
from pipeline.config import stage_config
from pipeline.cost import CostRow
from pipeline.domaingen.extract import ExtractionError, extract_domain
from pipeline.domaingen.prune import prune
from pipeline.domaingen.suite import Suite
from pipeline.errors import LLMError, PipelineError, StageFailed
from pipeline.families import Family, load_family
from pipeline.io import atomic_write_text, content_hash
from pipeline.outputs import Output
from pipeline.pddl.parse import domain_name_of
from pipeline.prompts import render_chat
from pipeline.records import DomainAttempt, DomainResult, Reason, Rejection
from pipeline.schema.gen_domains import GenDomains as GenDomainsSettings
from pipeline.stages import Stage, register
from pipeline.work import Item, Outcome

log = logging.getLogger("pipeline.gen_domains")


def _family_files_hash(family: Family) -> str:
    parts = []
    for path in [family.domain_file, family.description_file, family.demos_file, *family.example_problems]:
        parts.append((path.name, path.read_text() if path.exists() else None))
    return content_hash(parts)


def sampled_problems(
    family_ref: str, family: Family, n: int, seed: int, g: GenDomainsSettings
) -> list[tuple[str, str]]:
    """``n`` small problems for the family's reference domain, as (name, PDDL text).

    They cycle through the ``gen_domains.validation.sizes`` smallest sizes of the family (of the generic
    walk's goal atoms for folders without a generator).
    """
    if n <= 0 or not family.domain_file.exists():
        return []
    from pipeline.sampling.draws import DraftSpec, make_draft

    walk = g.walk
    lo, hi = family.size_range((walk.goal_atoms.min, walk.goal_atoms.max))
    cycle = max(1, min(hi - lo + 1, g.validation.sizes))
    task_types = list(family.task_types) or [""]
    out = []
    for i in range(n):
        spec = DraftSpec(
            family_ref,
            str(family.domain_file),
            seed,
            i,
            lo + i % cycle,
            task_types[i % len(task_types)],
            walk.max_walk,
            walk.pre_walk,
        )
        out.append((f"sampled-{i}", make_draft(spec).problem))
    return out


def _demo_lines(demo: dict) -> list[str]:
    lines = [f"state: {' '.join(demo['states'][0])}"]
    for action, after in zip(demo["actions"], demo["states"][1:], strict=False):
        lines += [f"action: {action}", f"state: {' '.join(after)}"]
    return lines


@dataclass(frozen=True)
class DomainJob:
    """One family's domain to make (the payload of the map)."""

    ref: str  # the family as named in families=[...]
    family: Family
    settings: GenDomainsSettings  # ctx.cfg.gen_domains


def _outcome(result: DomainResult, attempts: list[DomainAttempt]) -> Outcome:
    out = Outcome(records=[result, *attempts])
    if result.status != "ok":
        out.rejections.append(
            Rejection(Reason.NO_VALID_DOMAIN, result.reason or "no valid domain", family=result.family)
        )
    return out


def domain_one(job: DomainJob) -> Outcome:
    """The reference or learned domain of one family (pure: no LLM, so it runs in worker processes)."""
    g, family = job.settings, job.family
    if g.source == "reference":
        return _outcome(DomainResult(family.name, "reference", "ok", domain=family.domain_file.read_text()), [])
    domain, info = _learn(job.ref, family, g)
    return _outcome(_with_quality(job, DomainResult(family.name, "learn", "ok", domain=domain, learned=info)), [])


def _with_quality(job: DomainJob, result: DomainResult) -> DomainResult:
    if result.domain and job.family.domain_file.exists():
        return result.replace(quality=_quality(job.ref, job.family, result.domain, job.settings))
    return result


class _LLMDomains:
    """gen_domains.source=llm: one family at a time through the LLM, in this process."""

    def __init__(self, cfg: DictConfig):
        self.cfg = cfg
        self.llm = None  # built on the first family the cache does not hold: a resumed run may need none

    def __call__(self, jobs: list[DomainJob]) -> list[Outcome]:
        from pipeline.llm import make_llm, sampling_params

        if self.llm is None:
            self.llm = make_llm(self.cfg.llm, trust_remote_code=self.cfg.trust_remote_code)
            self.params = sampling_params(self.cfg.llm)
        outcomes = []
        for job in jobs:
            attempts: list[DomainAttempt] = []
            domain, info = _llm_domain(job, self.llm, self.params, attempts)
            status = "ok" if domain else "failed"
            result = DomainResult(job.family.name, "llm", status, domain=domain, rounds=len(attempts), **info)
            outcomes.append(_outcome(_with_quality(job, result), attempts))
        return outcomes


@register
class GenDomains(Stage):
    name = "gen_domains"
    config_keys = ("families", "gen_domains", "llm")
    domains = Output("domains", "domains.jsonl", DomainResult)
    attempts = Output("attempts", "attempts.jsonl", DomainAttempt)
    domain_files = Output("domain_files", "pddl", format="folder")  # <family>/domain.pddl

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        # Only an LLM-written domain depends on the llm settings.
        return () if cfg.gen_domains.source == "llm" else ("llm",)

    def cost(self, cfg: DictConfig) -> list[CostRow]:
        """Per family one generation and up to gen_domains.max_repairs repairs (gen_domains.source=llm)."""
        if cost.setting(cfg, "gen_domains.source") != "llm":
            return []
        n = len(cost.families(cfg)) * (1 + int(cost.setting(cfg, "gen_domains.max_repairs", 0)))
        budget = int(cost.setting(cfg, "llm.sampling.max_new_tokens", 0))
        return [CostRow(self.name, cost.llm_name(cfg), n, n * budget)]

    def validate_config(self, cfg: DictConfig) -> list[str]:
        # The schema checks the values (pipeline/schema/gen_domains.py); here: the families and the LLM.
        g = cfg.gen_domains
        problems = []
        for ref in cfg.families or []:
            try:
                family = load_family(ref, require_domain=g.source != "llm")
            except PipelineError as exc:
                problems.append(f"family '{ref}': {exc}")
                continue
            if g.source == "learn" and not family.domain_file.exists() and not family.demos_file.exists():
                problems.append(f"family '{ref}': source=learn needs demos.jsonl or a reference domain.pddl")
        if g.source == "llm":
            from pipeline.llm.config import problems as llm_problems

            problems += llm_problems(cfg)
        return problems

    def items(self, ctx) -> list[Item]:
        g = ctx.cfg.gen_domains
        hashed = OmegaConf.to_container(ctx.config.gen_domains, resolve=True)  # the item's key: as composed
        # without the llm keys that only change speed (concurrency, cache folder, ...)
        llm_settings = stage_config(ctx.config, ("llm",))["llm"] if g.source == "llm" else None
        items = []
        for ref in ctx.cfg.families:
            family = load_family(ref, require_domain=g.source != "llm")
            key = ctx.key("gen_domains", family.name, _family_files_hash(family), hashed, llm_settings)
            items.append(Item(key, DomainJob(ref, family, g)))
        return items

    def run(self, ctx) -> dict:
        items = self.items(ctx)
        if ctx.cfg.gen_domains.source == "llm":
            answer = _LLMDomains(ctx.config)
            outcomes = ctx.map(answer, items, progress="gen_domains", batch=1)
            usage = answer.llm.usage.to_dict() if answer.llm is not None else None
        else:
            outcomes, usage = ctx.map(domain_one, items, progress="gen_domains"), None
        return self.finish(ctx, items, outcomes, usage)

    def finish(self, ctx, items, outcomes, usage=None) -> dict:
        results = [r for o in outcomes for r in o.records if isinstance(r, DomainResult)]
        attempts = [r for o in outcomes for r in o.records if isinstance(r, DomainAttempt)]
        folder = ctx.output_path("domain_files")
        folder.mkdir(parents=True, exist_ok=True)
        for r in results:
            if r.domain:
                atomic_write_text(folder / r.family / "domain.pddl", r.domain)
            log.info("gen_domains %s: %s", r.family, r.status)
        ctx.write("domains", results)
        ctx.write("attempts", attempts)
        summary: dict = {
            "source": ctx.cfg.gen_domains.source,
            "families": {r.family: {k: v for k, v in r.to_json().items() if k != "domain"} for r in results},
        }
        if usage is not None:
            summary["llm_usage"] = usage
        failed = [r.family for r in results if r.status != "ok"]
        summary["failed_families"] = failed
        if failed and len(failed) == len(results):
            raise StageFailed(f"no family got a valid domain ({', '.join(failed)}); see {ctx.dir / 'attempts.jsonl'}")
        return summary


# ---- one family ----------------------------------------------------------------------------
def _suite(ref: str, family: Family, g: GenDomainsSettings, demos: list[dict]) -> Suite:
    problems = [(p.name, p.read_text()) for p in family.example_problems]
    v = g.validation
    problems += sampled_problems(ref, family, v.sampled_problems, v.seed, g)
    return Suite(problems, demos, v.timeout, v.planner)


def _llm_domain(job: DomainJob, llm, params, attempts: list[DomainAttempt]) -> tuple[str | None, dict]:
    """Generate, validate, repair and prune one family's domain: (domain or None, result fields)."""
    from pipeline.learn.sam import read_demos

    g, family = job.settings, job.family
    demos = [d.to_json() for d in read_demos(family.demos_file)] if family.demos_file.exists() else []
    suite = _suite(job.ref, family, g, demos)
    messages = render_chat(
        "gen_domain",
        description=family.description_file.read_text(),
        examples=[p.read_text() for p in family.example_problems[: g.prompt_examples]],
        demos=[_demo_lines(d) for d in demos[: g.prompt_demos]],
        domain_name=family.name,
    )
    validated = None
    rounds = 1 + g.max_repairs
    for rnd in range(rounds):
        # A new seed each round: a cached or replayed answer to the same request would repeat itself.
        gen = llm.generate([messages], replace(params, seed=params.seed + rnd))[0]
        attempt = DomainAttempt(
            family.name,
            rnd,
            "generate" if rnd == 0 else "repair",
            messages,
            gen.text,
            gen.finish_reason,
            gen.prompt_tokens,
            gen.completion_tokens,
        )
        attempts.append(attempt)
        if gen.error:
            # The server gave no answer (after the backend's retries): that is not a wrong domain, and
            # repair rounds spent on it would take hours against a server that hangs. Stop, name it.
            raise LLMError(f"gen_domains ({family.name}, round {rnd}): the LLM gave no answer: {gen.error}")
        try:
            domain = extract_domain(gen.text, gen.finish_reason)
        except ExtractionError as exc:
            attempt.error = f"extract: {exc}"
            messages = messages + [
                {"role": "assistant", "content": gen.text},
                {"role": "user", "content": f"{exc}. Return the complete domain in one ```pddl code block."},
            ]
            continue
        failure = suite.run(domain)
        if failure is None:
            validated = domain
            break
        attempt.error = f"{failure.check}: {failure.error}"
        messages = render_chat("repair_domain", domain=domain, problem=failure.problem or "(none)", error=failure.error)
    if validated is None:
        return None, {"reason": f"no valid domain after {rounds} round(s): {attempts[-1].error}"}
    if not g.prune:
        return validated, {}
    trusted = replace(suite, trusted_domain=validated)
    pruned, removed = prune(
        validated, domain_name_of(validated), lambda text: trusted.run(text) is None, g.max_prune_checks
    )
    return pruned, {"pruned": removed}


def _learn(ref: str, family: Family, g: GenDomainsSettings) -> tuple[str, dict]:
    from pipeline.learn import sam

    # The family's demos.jsonl, else problems sampled and solved with the reference domain.
    demos = sam.family_demos(ref, g.demos, seed=g.demos_seed, walk=asdict(g.walk))
    signature = sam.Signature.from_domain(family.domain_file.read_text(), str(family.domain_file))
    regime = g.sam_regime
    if regime == "auto":
        # Untyped domains make the positive regime's conservative deletes explode (every lifted atom
        # over the parameters, type predicates included) and Fast Downward chokes on the result;
        # classic SAM (exact effects, injective bindings) learns them cleanly.
        typed = any(t != "object" for t in signature.types)
        regime = "exact" if signature.negative_preconditions or not typed else "positive"
    domain = sam.learn_from_demos(signature, demos, exact=regime == "exact")
    return domain, {
        "demos": len(demos),
        "regime": regime,
        "demos_source": "demos.jsonl" if family.demos_file.exists() else "sampled",
    }


def _quality(ref: str, family: Family, domain: str, g: GenDomainsSettings) -> dict:
    from pipeline.learn.quality import domain_quality

    q = g.quality
    problems = [text for _, text in sampled_problems(ref, family, q.problems, q.seed, g)]
    result = domain_quality(domain, family.domain_file.read_text(), problems, timeout=q.timeout)
    keep = ("soundness", "completeness", "problems", "candidate_solved", "reference_solved")
    return {k: v for k, v in result.items() if k in keep}
