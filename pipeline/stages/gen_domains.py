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

Output per family: ``gen_domains/<family>/domain.pddl``; every LLM attempt
(prompt, answer, error, tokens) in ``attempts.jsonl``; a summary per family in
the manifest. A family that never validates is marked failed and the others go
on; the stage exits non-zero only when every family failed.
"""

from __future__ import annotations

import logging
from dataclasses import replace

from omegaconf import DictConfig, OmegaConf

from pipeline.domaingen.extract import ExtractionError, extract_domain
from pipeline.domaingen.prune import prune
from pipeline.domaingen.suite import Suite
from pipeline.errors import PipelineError, StageFailed
from pipeline.families import Family, load_family
from pipeline.io import atomic_write_jsonl, atomic_write_text, content_hash
from pipeline.pddl.parse import domain_name_of
from pipeline.prompts import render_chat
from pipeline.stages import Stage, register

log = logging.getLogger("pipeline.gen_domains")

SOURCES = ("reference", "llm", "learn")


def _family_files_hash(family: Family) -> str:
    parts = []
    for path in [family.domain_file, family.description_file, family.demos_file, *family.example_problems]:
        parts.append((path.name, path.read_text() if path.exists() else None))
    return content_hash(parts)


def sampled_problems(family_ref: str, family: Family, n: int, seed: int) -> list[tuple[str, str]]:
    """``n`` problems drawn for the family's reference domain (small sizes), as (name, PDDL text)."""
    if n <= 0 or not family.domain_file.exists():
        return []
    from pipeline.sampling.draws import DrawSpec, make_draft

    lo = family.size_range((1, 1))[0] if family.generator else 1
    hi = family.size_range((lo, lo + 4))[1] if family.generator else 4
    out = []
    for i in range(n):
        size = lo + (i % max(1, min(hi - lo + 1, 4)))
        task_types = list(family.task_types) or [""]
        spec = DrawSpec(family_ref, str(family.domain_file), seed, i, size, task_types[i % len(task_types)],
                        "ff", 1.0, "ff", 1.0, 1024)  # fmt: skip
        out.append((f"sampled-{i}", make_draft(spec).problem))
    return out


def _demo_lines(demo: dict) -> list[str]:
    lines = [f"state: {' '.join(demo['states'][0])}"]
    for action, after in zip(demo["actions"], demo["states"][1:]):
        lines += [f"action: {action}", f"state: {' '.join(after)}"]
    return lines


@register
class GenDomains(Stage):
    name = "gen_domains"
    config_keys = ("families", "gen_domains", "llm")

    records_file = "domains.jsonl"

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        # Only an LLM-written domain depends on the llm settings.
        return () if cfg.gen_domains.source == "llm" else ("llm",)

    def validate_config(self, cfg: DictConfig) -> list[str]:
        g = cfg.get("gen_domains")
        if g is None:
            return ["gen_domains: missing (conf/gen_domains/default.yaml)"]
        problems = []
        if g.source not in SOURCES:
            problems.append(f"gen_domains.source={g.source!r}: expected one of {', '.join(SOURCES)}")
        if g.sam_regime not in ("auto", "positive", "exact"):
            problems.append(f"gen_domains.sam_regime={g.sam_regime!r}: expected auto, positive or exact")
        if not isinstance(g.max_repairs, int) or g.max_repairs < 0:
            problems.append(f"gen_domains.max_repairs={g.max_repairs!r}: expected a whole number >= 0")
        for ref in cfg.families or []:
            try:
                family = load_family(ref, require_domain=g.source != "llm")
            except PipelineError as exc:
                problems.append(f"family '{ref}': {exc}")
                continue
            if g.source == "learn" and not family.domain_file.exists() and not family.demos_file.exists():
                problems.append(f"family '{ref}': source=learn needs demos.jsonl or a reference domain.pddl")
        if g.source == "llm" and cfg.get("llm") is None:
            problems.append("gen_domains.source=llm needs an llm config (llm=replay|transformers|openai|vllm)")
        return problems

    def run(self, ctx) -> dict:
        cfg = ctx.cfg
        g = cfg.gen_domains
        llm = None
        attempts: list[dict] = []
        summary: dict = {"source": g.source, "families": {}}
        settings = OmegaConf.to_container(g, resolve=True)
        llm_settings = OmegaConf.to_container(cfg.llm, resolve=True) if g.source == "llm" else None
        for ref in cfg.families:
            family = load_family(ref, require_domain=g.source != "llm")
            key = ctx.key("gen_domains", family.name, _family_files_hash(family), settings, llm_settings)
            if not ctx.store.has(key):
                if g.source == "llm" and llm is None:
                    from pipeline.llm import make_llm

                    llm = make_llm(cfg.llm)
                result = self._family(ctx, ref, family, llm)
                ctx.store.add(key, result)
            result = ctx.store.get(key)
            attempts += result.pop("attempts", [])
            if result.get("domain"):
                atomic_write_text(ctx.dir / family.name / "domain.pddl", result["domain"])
            summary["families"][family.name] = {k: v for k, v in result.items() if k != "domain"}
            log.info("gen_domains %s: %s", family.name, result["status"])
        atomic_write_jsonl(ctx.dir / "attempts.jsonl", attempts)
        if llm is not None:
            summary["llm_usage"] = llm.usage.to_dict()
        failed = [f for f, r in summary["families"].items() if r["status"] != "ok"]
        summary["failed_families"] = failed
        if failed and len(failed) == len(summary["families"]):
            raise StageFailed(f"no family got a valid domain ({', '.join(failed)}); see {ctx.dir / 'attempts.jsonl'}")
        return summary

    # ---- one family ------------------------------------------------------------------------
    def _family(self, ctx, ref: str, family: Family, llm) -> dict:
        g = ctx.cfg.gen_domains
        source = g.source
        result: dict = {"family": family.name, "source": source, "attempts": []}
        if source == "reference":
            domain = family.domain_file.read_text()
            result.update(status="ok", domain=domain)
            return result
        if source == "learn":
            domain, info = self._learn(ref, family, g)
            result.update(info)
        else:
            domain = self._llm(ctx, ref, family, llm, result)
        result["domain"] = domain
        result["status"] = "ok" if domain else "failed"
        if domain and family.domain_file.exists():
            result["quality"] = self._quality(ref, family, domain, g)
        return result

    def _suite(self, ref: str, family: Family, g, demos: list[dict]) -> Suite:
        problems = [(p.name, p.read_text()) for p in family.example_problems]
        problems += sampled_problems(ref, family, int(g.validation.sampled_problems), seed=0)
        return Suite(problems, demos, float(g.validation.timeout), g.validation.planner)

    def _llm(self, ctx, ref: str, family: Family, llm, result: dict) -> str | None:
        from pipeline.llm import sampling_params

        g = ctx.cfg.gen_domains
        from pipeline.learn.sam import read_demos

        demos = [d.to_json() for d in read_demos(family.demos_file)] if family.demos_file.exists() else []
        suite = self._suite(ref, family, g, demos)
        params = sampling_params(ctx.cfg.llm)
        messages = render_chat(
            "gen_domain",
            description=family.description_file.read_text(),
            examples=[p.read_text() for p in family.example_problems[:2]],
            demos=[_demo_lines(d) for d in demos[: int(g.prompt_demos)]],
            domain_name=family.name,
        )
        validated = None
        rounds = 1 + int(g.max_repairs)
        for rnd in range(rounds):
            # A new seed each round: a cached or replayed answer to the same request would repeat itself.
            gen = llm.generate([messages], replace(params, seed=params.seed + rnd))[0]
            attempt = {"family": family.name, "round": rnd, "kind": "generate" if rnd == 0 else "repair",
                       "messages": messages, "answer": gen.text, "finish_reason": gen.finish_reason,
                       "prompt_tokens": gen.prompt_tokens, "completion_tokens": gen.completion_tokens}  # fmt: skip
            result["attempts"].append(attempt)
            if gen.error:
                attempt["error"] = f"llm error: {gen.error}"
                continue
            try:
                domain = extract_domain(gen.text, gen.finish_reason)
            except ExtractionError as exc:
                attempt["error"] = f"extract: {exc}"
                messages = messages + [
                    {"role": "assistant", "content": gen.text},
                    {"role": "user", "content": f"{exc}. Return the complete domain in one ```pddl code block."},
                ]
                continue
            failure = suite.run(domain)
            if failure is None:
                attempt["error"] = None
                validated = domain
                break
            attempt["error"] = f"{failure.check}: {failure.error}"
            messages = render_chat("repair_domain", domain=domain, problem=failure.problem or "(none)",
                                   error=failure.error)  # fmt: skip
        result["rounds"] = len(result["attempts"])
        if validated is None:
            result["reason"] = f"no valid domain after {rounds} round(s): {result['attempts'][-1].get('error')}"
            return None
        if g.prune:
            trusted = replace(suite, trusted_domain=validated)
            pruned, removed = prune(validated, domain_name_of(validated), lambda text: trusted.run(text) is None,
                                    int(g.max_prune_checks))  # fmt: skip
            result["pruned"] = removed
            return pruned
        return validated

    def _learn(self, ref: str, family: Family, g) -> tuple[str, dict]:
        from pipeline.learn import sam

        # The family's demos.jsonl, else problems sampled and solved with the reference domain.
        demos = sam.family_demos(ref, int(g.demos), seed=0)
        signature = sam.Signature.from_domain(family.domain_file.read_text(), str(family.domain_file))
        regime = g.sam_regime
        if regime == "auto":
            # Untyped domains make the positive regime's conservative deletes explode (every lifted atom
            # over the parameters, type predicates included) and Fast Downward chokes on the result;
            # classic SAM (exact effects, injective bindings) learns them cleanly.
            typed = any(t != "object" for t in signature.types)
            regime = "exact" if signature.negative_preconditions or not typed else "positive"
        domain = sam.learn_from_demos(signature, demos, exact=regime == "exact")
        return domain, {"demos": len(demos), "regime": regime,
                        "demos_source": "demos.jsonl" if family.demos_file.exists() else "sampled"}  # fmt: skip

    def _quality(self, ref: str, family: Family, domain: str, g) -> dict:
        from pipeline.learn.quality import domain_quality

        problems = [text for _, text in sampled_problems(ref, family, int(g.quality.problems), int(g.quality.seed))]
        q = domain_quality(domain, family.domain_file.read_text(), problems, timeout=float(g.quality.timeout))
        return {k: v for k, v in q.items() if k in ("soundness", "completeness", "problems", "candidate_solved",
                                                        "reference_solved")}  # fmt: skip
