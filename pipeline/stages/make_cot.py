"""make_cot: verified chain-of-thought records and the training datasets (SFT and preference pairs).

For every plan of ``solve`` (plan kinds in ``cot.plans``) of a seen family's
problem, one SFT record: the task kind's question (for PDDL the paper's B.2.3
evaluation prompt; its request reworded on the train split when
``cot.paraphrase`` is set) and an assistant answer in ``cot.style`` that ends
with the plan in ``<FINAL>`` tags. A record is kept only when its final plan
replays valid, reaches the goal and equals the ground truth, and (template)
every statement agrees with the simulator or (llm) the mechanical checks pass;
otherwise it is rejected with the reason. Unseen families are evaluation-only.

Answers without an LLM are made in parallel by a pure function (``cot_one``)
and not cached (a rerun makes them again, in seconds); LLM answers are
generated in chunks of ``cot.llm.chunk`` in this process and cached, and a
failed call is transient: not cached, so a rerun asks again. Preference pairs
per problem come from the kind (PDDL: chosen is the answer for the optimal or
best known plan; rejected is drawn from ``cot.preference.mix`` and checked worse).

Outputs: ``sft.jsonl``, ``preference.jsonl``, the same as ``datasets`` folders
``sft/`` and ``preference/`` (splits ``train`` and ``eval``), ``stats.json`` and
a dataset card ``README.md``.
"""

from __future__ import annotations

import gc
import logging
import random
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pipeline.config import stage_config
from pipeline.cot import card
from pipeline.cot.datasets import save_datasets
from pipeline.cot.prompt import REQUEST, template_paraphrase, with_request
from pipeline.errors import LLMError, PipelineError, StageFailed
from pipeline.families import load_family
from pipeline.io import content_hash, file_hash
from pipeline.kinds import kind
from pipeline.outputs import Output
from pipeline.records import CotRecord, PreferencePair, Problem, Reason, Rejection, Solution
from pipeline.stages import Stage, register
from pipeline.work import Item, Outcome

log = logging.getLogger("pipeline.make_cot")


@dataclass(frozen=True)
class CotJob:
    """One plan of one problem on its way to an SFT record (the payload of ``cot_one``)."""

    problem: Problem
    solution: Solution
    files: Path
    style: str
    paraphrase: str
    settings: dict  # cot.template and the like: what the answer depends on
    seed: str  # the record's own random choices (phrasing, paraphrase) are drawn from it


def _record(job: CotJob, chat: list[dict], answer: str) -> CotRecord:
    p, s = job.problem, job.solution
    return CotRecord(problem_id=p.id, family=p.family, split=p.split, length_bin=p.length_bin, style=job.style,
                     plan_kind=s.plan_kind, reference_length=p.reference_length, plan=s.plan, length=len(s.plan),
                     verified=True, messages=[*chat, {"role": "assistant", "content": answer}])  # fmt: skip


def _chat(job: CotJob, reworded: str | None = None) -> list[dict]:
    chat = kind(job.problem.task_kind).prompt(job.problem, job.files)
    if job.problem.split != "train" or REQUEST not in chat[1]["content"]:
        return chat  # evaluation prompts stay exactly the paper's
    if job.paraphrase == "template":
        return template_paraphrase(chat, random.Random(job.seed + "paraphrase"))
    if job.paraphrase == "llm" and reworded:
        return with_request(chat, reworded)
    return chat


def cot_one(job: CotJob) -> Outcome:
    """The verified SFT record of one plan (template and symbolic styles: no LLM, so it runs in any process)."""
    answer, rejection = kind(job.problem.task_kind).cot_answer(job.problem, job.files, job.solution, job.style,
                                                               job.settings, random.Random(job.seed))  # fmt: skip
    if rejection is not None:
        return Outcome.reject(rejection)
    return Outcome.keep(_record(job, _chat(job), answer))


class _LLMAnswers:
    """cot.style=llm and/or cot.paraphrase=llm: chunks of jobs answered by one LLM in this process."""

    def __init__(self, cfg: DictConfig, descriptions: dict[str, str]):
        self.cfg, self.descriptions = cfg, descriptions
        self.llm = None  # built on the first chunk the cache does not hold: a resumed run may need none
        self.failures = 0

    def generate(self, chats: list[list[dict]], seed_offset: int = 0) -> list:
        from dataclasses import replace

        from pipeline.llm import make_llm, sampling_params

        if self.llm is None:
            self.llm = make_llm(self.cfg.llm)
        params = sampling_params(self.cfg.llm)
        return self.llm.generate(chats, replace(params, seed=params.seed + seed_offset))

    def paraphrases(self, jobs: list[CotJob]) -> dict[int, str]:
        """LLM rewordings of the request paragraph for the train-split jobs (index -> text)."""
        from pipeline.prompts import render_chat

        wanted = [i for i, j in enumerate(jobs) if j.problem.split == "train"]
        if not wanted:
            return {}
        # The same chat for every job: the k-th copy in a call is sampled with seed + k, and each
        # call starts where the last one ended (by the first job's hash), so rewordings do not repeat.
        offset = int(content_hash(jobs[wanted[0]].seed)[:8], 16)
        gens = self.generate([render_chat("paraphrase", request=REQUEST) for _ in wanted], offset)
        out = {}
        for i, g in zip(wanted, gens):
            text = g.text.strip().strip('"')
            if g.finish_reason == "stop" and 20 <= len(text) <= 4 * len(REQUEST) and "<" not in text:
                out[i] = text
        return out

    def __call__(self, jobs: list[CotJob]) -> list[Outcome]:
        reworded = self.paraphrases(jobs) if self.cfg.cot.paraphrase == "llm" else {}
        if self.cfg.cot.style != "llm":  # template or symbolic answers, LLM rewordings of the request
            outcomes = []
            for i, job in enumerate(jobs):
                o = cot_one(job)
                if o.records and i in reworded:
                    rec = o.records[0]
                    o = Outcome.keep(rec.replace(messages=[*_chat(job, reworded[i]), rec.messages[-1]]))
                outcomes.append(o)
            return outcomes
        chats = [kind(j.problem.task_kind).cot_request(j.problem, j.files, j.solution,
                                                       self.descriptions.get(j.problem.family, "")) for j in jobs]  # fmt: skip
        gens = self.generate(chats)
        if all(g.finish_reason == "error" for g in gens):
            # Every request of the chunk failed after the backend's retries: the server is not answering.
            raise LLMError(f"make_cot: every LLM request of a chunk failed: {gens[0].error}")
        outcomes = []
        for i, (job, gen) in enumerate(zip(jobs, gens)):
            if gen.finish_reason == "error":
                self.failures += 1  # not cached: a failed call (rate limit, timeout) is retried on a rerun
                outcomes.append(Outcome(transient=f"LLM call failed: {gen.error}"))
                continue
            answer, rejection = kind(job.problem.task_kind).cot_judge(job.problem, job.files, job.solution, gen.text)
            outcomes.append(Outcome.reject(rejection) if rejection else
                            Outcome.keep(_record(job, _chat(job, reworded.get(i)), answer)))  # fmt: skip
        return outcomes


@register
class MakeCot(Stage):
    name = "make_cot"
    requires = ("sample_problems", "solve")
    config_keys = ("cot", "llm", "model")
    outputs = (
        Output("sft", "sft.jsonl", CotRecord),
        Output("preference", "preference.jsonl", PreferencePair),
        Output("sft_dataset", "sft", format="folder"),
        Output("preference_dataset", "preference", format="folder"),
        Output("stats", "stats.json", format="json"),
        Output("card", "README.md", format="text"),
    )

    def validate_config(self, cfg: DictConfig) -> list[str]:
        # The schema checks the values (pipeline/schema/cot.py); an LLM, when one answers, must be usable.
        if not self._uses_llm(cfg):
            return []
        from pipeline.llm.config import problems

        return problems(cfg)

    @staticmethod
    def _uses_llm(cfg: DictConfig) -> bool:
        return cfg.cot.style == "llm" or cfg.cot.paraphrase == "llm"

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        # With template or symbolic answers (and no LLM paraphrase) the llm config changes nothing here.
        return () if self._uses_llm(cfg) else ("llm",)

    # ---- items ------------------------------------------------------------------------------
    def _answer_settings(self, cfg: DictConfig, descriptions: dict[str, str]) -> dict:
        """What an answer depends on (part of its key): the style's settings, and for LLM answers the model,
        the prompts and the family descriptions; not the preference mix or the card's settings."""
        c = OmegaConf.to_container(cfg.cot, resolve=True)
        out = {"style": c["style"], "paraphrase": c["paraphrase"], "seed": c["seed"]}
        if c["style"] == "template":
            out["template"] = c["template"]
        if self._uses_llm(cfg):
            from pipeline.prompts import PROMPTS_DIR

            out["llm"] = stage_config(cfg, ("llm",))["llm"]  # without the keys that only change speed
            out["prompts"] = {n: file_hash(PROMPTS_DIR / f"{n}.j2") for n in ("cot_alignment", "paraphrase")}
            out["descriptions"] = {k: content_hash(v) for k, v in descriptions.items()}
        return out

    def items(self, ctx, descriptions: dict[str, str] | None = None) -> list[Item]:
        cfg = ctx.cfg
        problems = {p.id: p for p in ctx.read("sample_problems", "problems")}
        files = ctx.path("sample_problems", "pddl")
        settings = self._answer_settings(cfg, descriptions or {})
        plans = list(cfg.cot.plans)
        self.skipped: Counter = Counter()
        items, seen = [], set()
        for sol in ctx.read("solve", "solutions"):
            p = problems.get(sol.problem_id)
            if p is None:
                raise PipelineError(f"solve's solution for {sol.problem_id} has no problem in sample_problems; "
                                    "rerun solve (force=true)")  # fmt: skip
            if p.family_split == "unseen":
                self.skipped["unseen_family"] += 1
                continue
            if sol.plan_kind not in plans:
                self.skipped[f"plan_kind_{sol.plan_kind}_not_in_cot.plans"] += 1
                continue
            if (p.id, tuple(sol.plan)) in seen:  # the FF plan is often the optimal one
                self.skipped["same_plan_twice"] += 1
                continue
            seen.add((p.id, tuple(sol.plan)))
            seed = content_hash(["make_cot", p.id, sol.plan, sol.plan_kind, settings])
            job = CotJob(p, sol, files, str(cfg.cot.style), str(cfg.cot.paraphrase), settings, seed)
            items.append(Item(ctx.key("make_cot", seed, content_hash(p.to_json()), sol.to_json()), job))
        return items

    def run(self, ctx) -> dict:
        descriptions = self._descriptions(ctx.cfg) if self._uses_llm(ctx.cfg) else {}
        items = self.items(ctx, descriptions)
        title = f"make_cot ({ctx.cfg.cot.style})"
        if self._uses_llm(ctx.cfg):
            answer = _LLMAnswers(ctx.cfg, descriptions)
            outcomes = ctx.map(answer, items, progress=title, batch=int(ctx.cfg.cot.llm.chunk))
            failures = answer.failures
            del answer  # free the model (GPU memory) before later stages run in this process
            gc.collect()
        else:
            # Template and symbolic answers cost less to redo than to store: not cached (the rows stay on
            # disk twice, as sft.jsonl and as the datasets folder, not three times).
            outcomes, failures = ctx.map(cot_one, items, progress=title, chunksize=4, cache=False), 0
        for it, o in zip(items, outcomes):
            if o.transient:
                job = it.payload
                ctx.reject(Rejection(Reason.LLM_FAILED, f"{o.transient}; rerun the stage to retry",
                                     family=job.problem.family, problem_id=job.problem.id, key=it.key,
                                     info={"split": job.problem.split, "plan": job.solution.plan}))  # fmt: skip
        return self.finish(ctx, items, outcomes, failures)

    @staticmethod
    def _descriptions(cfg: DictConfig) -> dict[str, str]:
        out = {}
        for ref in cfg.families:
            fam = load_family(str(ref), require_domain=False)
            out[fam.name] = fam.description_file.read_text(encoding="utf-8")
        return out

    # ---- outputs ----------------------------------------------------------------------------
    def finish(self, ctx, items: list[Item], outcomes: list[Outcome], failures: int = 0) -> dict:
        c = ctx.cfg.cot
        sft = [r for o in outcomes for r in o.records]
        pairs = self._pairs(ctx, items, sft)
        ctx.write("sft", sft)
        ctx.write("preference", pairs)
        save_datasets(ctx.output_path("sft_dataset"), ctx.output_path("preference_dataset"), sft, pairs)
        tokenizer = c.tokenizer or ctx.cfg.model.path
        st = card.stats([r.to_json() for r in sft], [p.to_json() for p in pairs], tokenizer)
        st["rejected"] = dict(Counter(str(r.reason) for r in ctx.rejections))
        st["skipped"] = dict(self.skipped)
        ctx.write("stats", st)
        ctx.write("card", card.card_text(ctx.cfg.run, st, [r.to_json() for r in sft], [p.to_json() for p in pairs],
                                         int(c.card_samples)))  # fmt: skip
        if items and not sft:
            raise StageFailed(f"make_cot kept no record; see {ctx.dir / 'rejected.jsonl'}")
        log.info("make_cot: %d SFT records, %d preference pairs, %d rejected; card %s",
                 len(sft), len(pairs), len(ctx.rejections), ctx.output_path("card"))  # fmt: skip
        return {"stats": st, "llm_failures": failures, "preference_pairs": len(pairs)}

    def _pairs(self, ctx, items: list[Item], sft: list[CotRecord]) -> list[PreferencePair]:
        settings = {**OmegaConf.to_container(ctx.cfg.cot.preference, resolve=True), "seed": int(ctx.cfg.cot.seed)}
        problems = {it.payload.problem.id: it.payload for it in items}
        by_problem: dict[str, list[CotRecord]] = {}
        for r in sft:
            by_problem.setdefault(r.problem_id, []).append(r)
        pairs = []
        for pid, records in by_problem.items():
            job = problems[pid]
            made, rejected = kind(job.problem.task_kind).preference_pairs(job.problem, job.files, records, settings)
            pairs += made
            for r in rejected:
                ctx.reject(r)
        return pairs
