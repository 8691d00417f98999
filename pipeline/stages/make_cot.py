"""make_cot: chain-of-thought records and the training datasets (SFT and preference pairs).

For every plan of ``solve`` (plan kinds in ``cot.plans``) of a seen family's
problem, one SFT record: the task kind's question (for PDDL the paper's B.2.3
evaluation prompt; its request reworded on the train split when
``cot.paraphrase`` is set: fixed rewordings, or one the run's LLM writes per
record) and an assistant answer in ``cot.style`` that ends with the plan in
``<FINAL>`` tags. Template and symbolic answers are kept only when their final
plan replays valid, reaches the goal and equals the ground truth and (template)
every statement agrees with the simulator; otherwise they are rejected with the
reason. An LLM's alignment CoT (``llm``, the paper's B.3.2 prompt, with an
EXAMPLE reasoning when ``cot.example.source=template``) is judged by the
mechanical checks, and ``cot.checks`` decides: ``record`` keeps every alignment
(the paper) with the verdict in the record and counts in ``stats.json``,
``filter`` drops the failing ones. ``direct`` (the Self-Distill and Distill-xB
baselines) has the LLM answer the question itself, one record per problem,
scored by the task kind's evaluation scorer; ``filter`` keeps only answers that
succeed. Unseen families are evaluation-only.

Answers without an LLM are made in parallel by a pure function (``cot_one``);
LLM answers are generated in chunks of ``cot.llm.chunk`` in this process and
cached with their verdict (so ``cot.checks`` is applied afterwards and
switching it asks the LLM nothing), and a failed call is transient: not
cached, so a rerun asks again. Preference pairs per problem come from the kind
(PDDL: chosen is the answer for the optimal or best known plan; rejected is
drawn from ``cot.preference.mix`` and checked worse), in parallel too
(``pairs_one``); none are made from direct answers or unverified rows. Every
answer and every problem's pairs are cached by the content key of what made
them, so an unchanged rerun reuses them all and a changed input or setting
makes only its own rows again.

Outputs: ``sft.jsonl``, ``preference.jsonl``, the same as one Hub-layout dataset
(``sft/`` and ``preference/``: Parquet files of the splits ``train`` and ``eval``, and
the dataset card ``README.md`` whose YAML header declares them as configs; see
:mod:`pipeline.cot.datasets`), and ``stats.json``.
"""

from __future__ import annotations

import gc
import logging
import random
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pipeline import cost
from pipeline.config import stage_config
from pipeline.cost import CostRow
from pipeline.cot import card, verdicts
from pipeline.cot.compact import format_key
from pipeline.cot.datasets import rows_digest, save_datasets, written_header
from pipeline.cot.example import Examples
from pipeline.cot.llm_cot import with_example
from pipeline.cot.prompt import REQUEST, read_paraphrase, template_paraphrase, with_request
from pipeline.errors import LLMError, PipelineError, StageFailed
from pipeline.families import load_family
from pipeline.io import content_hash, file_hash
from pipeline.kinds import kind, kind_groups
from pipeline.kinds.groups import kind_configs, kind_settings, unused_groups
from pipeline.outputs import Output
from pipeline.records import CotRecord, PreferencePair, Problem, Reason, Rejection, Solution
from pipeline.stages import Stage, register, with_kind_groups
from pipeline.stages.sample_problems import SampleProblems
from pipeline.stages.solve import Solve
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
    settings: dict  # cot.template and the like: what the answer depends on (a kind's group typed)
    seed: str  # the record's own random choices (phrasing, paraphrase) are drawn from it
    example: str = ""  # the EXAMPLE reasoning for the alignment prompt (cot.example), empty for none


def _record(
    job: CotJob,
    chat: list[dict],
    answer: str,
    paraphrase: dict,
    checks: dict | None = None,
    plan: list[str] | None = None,
) -> CotRecord:
    p, s = job.problem, job.solution
    plan = s.plan if plan is None else plan
    return CotRecord(
        problem_id=p.id,
        family=p.family,
        split=p.split,
        length_bin=p.length_bin,
        style=job.style,
        plan_kind="direct" if job.style == "direct" else s.plan_kind,
        reference_length=p.reference_length,
        plan=plan,
        length=len(plan),
        verified=bool((checks or {"passed": True})["passed"]),
        messages=[*chat, {"role": "assistant", "content": answer}],
        checks=checks or {},
        paraphrase=paraphrase,
    )


def _chat(job: CotJob, reworded: str | None = None, fallback: str | None = None) -> tuple[list[dict], dict]:
    """The record's question, and where its request paragraph came from (CotRecord.paraphrase)."""
    fmt, k = job.settings.get("format", "paper"), kind(job.problem.task_kind)
    # A kind written to the two-argument prompt(problem, files) keeps working in the paper's format.
    chat = k.prompt(job.problem, job.files, fmt) if fmt != "paper" else k.prompt(job.problem, job.files)
    if job.problem.split != "train" or REQUEST not in chat[1]["content"] or job.paraphrase == "none":
        return chat, {"source": "original"}  # evaluation prompts stay exactly the paper's
    if job.paraphrase == "template":
        return template_paraphrase(chat, random.Random(job.seed + "paraphrase")), {"source": "template"}
    if reworded:  # the hash tells the stats how many distinct rewordings the LLM gave
        return with_request(chat, reworded), {"source": "llm", "hash": content_hash(reworded)[:12]}
    return chat, {"source": "original", "fallback": fallback or "no rewording"}


def cot_one(job: CotJob) -> Outcome:
    """The verified SFT records of one plan (template and symbolic styles: no LLM, so it runs in any process):
    one for a one-turn kind, one a turn for a closed-loop kind (each turn asks its own question)."""
    made = kind(job.problem.task_kind).cot_turns(
        job.problem, job.files, job.solution, job.style, job.settings, random.Random(job.seed)
    )
    records = []
    for t in made.turns:
        if t.question is None:
            chat, source = _chat(job)
            records.append(_record(job, chat, t.answer, source))
        else:
            records.append(_record(job, t.question, t.answer, {"source": "original"}).replace(turn=t.step))
    return Outcome(records=records, rejections=made.rejections)


def _row_seed(job: CotJob, what: str) -> int:
    """A request's sampling seed, the record's own: the same whatever chunk the record is asked in."""
    return int(content_hash(job.seed + what)[:7], 16)


class _LLMAnswers:
    """cot.style=llm or direct, and/or cot.paraphrase=llm: chunks of jobs answered by one LLM in this process."""

    def __init__(self, cfg: DictConfig, descriptions: dict[str, str]):
        self.cfg, self.descriptions = cfg, descriptions
        self.llm = None  # built on the first chunk the cache does not hold: a resumed run may need none
        self.failures = 0

    def generate(self, chats: list[list[dict]], seeds: list[int]) -> list:
        from pipeline.llm import make_llm, sampling_params
        from pipeline.llm.base import generate_rows
        from pipeline.llm.types import normalize_chat

        if self.llm is None:
            self.llm = make_llm(self.cfg.llm, trust_remote_code=self.cfg.trust_remote_code)
        params = sampling_params(self.cfg.llm)
        seeds = [params.seed + s for s in seeds]
        gens = generate_rows(self.llm, [normalize_chat(c, i) for i, c in enumerate(chats)], params, seeds)
        if gens and all(g.finish_reason == "error" for g in gens):
            # Every request of the chunk failed after the backend's retries: the server is not answering.
            raise LLMError(f"make_cot: every LLM request of a chunk failed: {gens[0].error}")
        return gens

    def paraphrases(self, jobs: list[CotJob]) -> dict[int, tuple[str | None, str | None]]:
        """The LLM's rewording of the request paragraph for each train-split job: index -> (text, None), or
        (None, why it is not used), or (None, None) when the call failed (transient: asked again on a rerun)."""
        from pipeline.prompts import render_chat

        wanted = [i for i, j in enumerate(jobs) if j.problem.split == "train"]
        if not wanted:
            return {}
        # One request per record, with the record's own seed (B.3.1: paraphrased dynamically, per example).
        chat = render_chat("paraphrase", request=REQUEST)
        gens = self.generate([chat for _ in wanted], [_row_seed(jobs[i], "paraphrase") for i in wanted])
        out = {}
        for i, g in zip(wanted, gens, strict=False):
            if g.finish_reason == "error":
                self.failures += 1
                out[i] = (None, None)
            else:
                out[i] = read_paraphrase(g.text, g.finish_reason)
        return out

    def __call__(self, jobs: list[CotJob]) -> list[Outcome]:
        reworded = self.paraphrases(jobs) if self.cfg.cot.paraphrase == "llm" else {}
        failed = {i for i, (text, why) in reworded.items() if text is None and why is None}
        # A record whose rewording failed waits for it: transient (not cached, a rerun asks again), and its
        # answer is not asked for now.
        ready = [i for i in range(len(jobs)) if i not in failed]
        todo = [jobs[i] for i in ready]
        chats = [_chat(jobs[i], *reworded.get(i, (None, None))) for i in ready]
        style = self.cfg.cot.style
        if style in ("template", "symbolic"):  # answers without an LLM, LLM rewordings of the request
            answered = []
            for job, (chat, source) in zip(todo, chats, strict=False):
                o = cot_one(job)
                if o.records:
                    rec = o.records[0]
                    o = Outcome.keep(rec.replace(messages=[*chat, rec.messages[-1]], paraphrase=source))
                answered.append(o)
        elif style == "direct":
            answered = self._direct(todo, chats) if todo else []
        else:
            answered = self._aligned(todo, chats) if todo else []
        outcomes = [Outcome(transient="LLM call for the paraphrase failed") for _ in jobs]
        for i, o in zip(ready, answered, strict=False):
            outcomes[i] = o
        return outcomes

    def _aligned(self, jobs: list[CotJob], chats: list[tuple[list[dict], dict]]) -> list[Outcome]:
        """cot.style=llm: the B.3.2 alignment prompt; the answer judged and kept with its verdict."""
        requests = []
        for j in jobs:
            chat = kind(j.problem.task_kind).cot_request(
                j.problem, j.files, j.solution, self.descriptions.get(j.problem.family, "")
            )
            requests.append(with_example(chat, j.example) if j.example else chat)
        gens = self.generate(requests, [_row_seed(j, "cot") for j in jobs])
        outcomes = []
        for job, gen, (chat, source) in zip(jobs, gens, chats, strict=False):
            if gen.finish_reason == "error":
                self.failures += 1  # not cached: a failed call (rate limit, timeout) is retried on a rerun
                outcomes.append(Outcome(transient=f"LLM call failed: {gen.error}"))
                continue
            judged = kind(job.problem.task_kind).cot_judge(job.problem, job.files, job.solution, gen.text)
            answer, rejection = judged.text, judged.rejection
            if answer is None:
                outcomes.append(Outcome.reject(rejection))
                continue
            # An answer with a rejection is one the mechanical checks object to: kept with the verdict here,
            # dropped or not by cot.checks at the end (MakeCot.apply_checks).
            failed = dict(rejection.info.get("checks") or {"check": rejection.detail}) if rejection else {}
            outcomes.append(Outcome.keep(_record(job, chat, answer, source, {"passed": not failed, "failed": failed})))
        return outcomes

    def _direct(self, jobs: list[CotJob], chats: list[tuple[list[dict], dict]]) -> list[Outcome]:
        """cot.style=direct: the LLM answers the record's question itself; the evaluation's scorer gives the
        verdict (the answer is kept as it is, whatever it says)."""
        gens = self.generate([chat for chat, _ in chats], [_row_seed(j, "direct") for j in jobs])
        outcomes = []
        for job, gen, (chat, source) in zip(jobs, gens, chats, strict=False):
            if gen.finish_reason == "error":
                self.failures += 1
                outcomes.append(Outcome(transient=f"LLM call failed: {gen.error}"))
                continue
            # Scored as evaluate scores it: the same scorer and <FINAL> reader (eval.extract).
            episode = kind(job.problem.task_kind).episode(
                job.problem,
                job.files,
                {"extract": job.settings["extract"], "format": job.settings.get("format", "paper")},
            )
            episode.messages()
            episode.feed(gen.text)
            sc = episode.score()
            verdict = {
                "passed": bool(sc.success),
                "failed": {} if sc.success else {"plan_succeeds": sc.reason or "the plan does not reach the goal"},
                "score": {
                    "valid": sc.valid,
                    "goal_reached": sc.goal_reached,
                    "success": sc.success,
                    "progress_score": sc.progress_score,
                    "length": len(sc.plan),
                    "finish_reason": gen.finish_reason,
                },
            }
            outcomes.append(Outcome.keep(_record(job, chat, gen.text, source, verdict, plan=list(sc.plan))))
        return outcomes


def one_plan_per_problem(solutions: list, plans: list[str], seed: int) -> list:
    """For each problem, one of its distinct plans of the kinds in ``plans``, drawn by a seeded hash.

    The draw depends on the problem and the seed only, not on the order solve wrote the plans in.
    """
    by_problem: dict[str, dict[tuple, object]] = {}
    for sol in solutions:
        if sol.plan_kind in plans:
            by_problem.setdefault(sol.problem_id, {}).setdefault(tuple(sol.plan), sol)  # first kind of a plan
    return [
        min(distinct.values(), key=lambda s, pid=pid: content_hash(["one_plan", pid, s.plan, seed]))
        for pid, distinct in by_problem.items()
    ]


@register
class MakeCot(Stage):
    name = "make_cot"
    requires = ("sample_problems", "solve")
    config_keys = with_kind_groups("cot", "llm", "model", "train")
    sft = Output("sft", "sft.jsonl", CotRecord)
    preference = Output("preference", "preference.jsonl", PreferencePair)
    sft_dataset = Output("sft_dataset", "sft", format="folder")
    preference_dataset = Output("preference_dataset", "preference", format="folder")
    stats = Output("stats", "stats.json", format="json")
    card = Output("card", "README.md", format="text")

    def cost(self, cfg: DictConfig) -> list[CostRow]:
        """Per problem of a seen family one answer per plan kind of cot.plans (cot.style llm or direct; one a
        problem for direct or cot.per_problem=one), and one paraphrase per train record with cot.paraphrase=llm."""
        counts = [cost.split_counts(cfg, f) for f in cost.families(cfg) if not cost.unseen(f)]
        style = cost.setting(cfg, "cot.style")
        one = style == "direct" or cost.setting(cfg, "cot.per_problem") == "one"
        per_problem = 1 if one else len(cost.setting(cfg, "cot.plans") or [])
        budget = int(cost.setting(cfg, "llm.sampling.max_new_tokens", 0))
        rows = []
        if style in ("llm", "direct"):
            n = sum((c["train"] + c["eval"]) * per_problem for c in counts)
            rows.append(CostRow(self.name, f"{cost.llm_name(cfg)} ({style} answers)", n, n * budget))
        if cost.setting(cfg, "cot.paraphrase") == "llm":
            n = sum(c["train"] * per_problem for c in counts)
            rows.append(CostRow(self.name, f"{cost.llm_name(cfg)} (paraphrases)", n, n * budget))
        return rows

    def validate_config(self, cfg: DictConfig) -> list[str]:
        # The schema checks the values (pipeline/schema/cot.py); an LLM, when one answers, must be usable.
        c = cfg.cot
        if c.format == "compact" and (c.style == "llm" or c.paraphrase != "none"):
            what = (
                "cot.style=llm (the B.3.2 alignment prompt explains the paper's prompt)"
                if c.style == "llm"
                else f"cot.paraphrase={c.paraphrase} (the compact prompt has no request paragraph to reword)"
            )
            return [
                f"cot.format=compact does not go with {what}; compact styles: plan, symbolic, template, direct"
                + ("" if c.style == "llm" else "; set cot.paraphrase=none")
            ]
        if not self._uses_llm(cfg):
            return []
        from pipeline.llm.config import problems

        return problems(cfg)

    @staticmethod
    def _uses_llm(cfg: DictConfig) -> bool:
        return cfg.cot.style in ("llm", "direct") or cfg.cot.paraphrase == "llm"

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        # With template or symbolic answers (and no LLM paraphrase) the llm config changes nothing here.
        # Of train, only max_length: the card counts the rows a training would drop over it.
        unused_train = tuple(f"train.{key}" for key in cfg.train if key != "max_length")
        return unused_train + (() if self._uses_llm(cfg) else ("llm",)) + unused_groups(cfg)

    # ---- items ------------------------------------------------------------------------------
    def _answer_settings(self, cfg: DictConfig, descriptions: dict[str, str]) -> dict:
        """What an answer depends on (part of its key): the style's settings, and for LLM answers the model,
        the prompts and the family descriptions; not the preference mix, the card's settings or cot.checks
        (an LLM answer is cached with its verdict and cot.checks applied afterwards)."""
        c = OmegaConf.to_container(cfg.cot, resolve=True)
        out = {"style": c["style"], "paraphrase": c["paraphrase"], "seed": c["seed"]}
        out.update(format_key(c["format"]))
        out.update(kind_settings(cfg))  # a kind's own settings (grid: the game rules, CoT-D parts), for its runs
        if c["style"] == "template":
            out["template"] = c["template"]
        if c["style"] == "direct":  # the verdict is the evaluation's, with its <FINAL> reader
            out["extract"] = str(OmegaConf.select(cfg, "eval.extract", default="lenient"))
        if c["style"] == "llm":
            out["verdict"] = "recorded"  # cached outcomes keep failing CoTs with their verdict
            if c["example"]["source"] != "none":  # the example's own text is in each item's key
                out["example"] = {**c["example"], "template": c["template"]}
        if self._uses_llm(cfg):
            from pipeline.prompts import PROMPTS_DIR

            out["llm"] = stage_config(cfg, ("llm",))["llm"]  # without the keys that only change speed
            out["prompts"] = {
                n: file_hash(PROMPTS_DIR / f"{n}.j2") for n in ("cot_alignment", "paraphrase", "evaluate")
            }
            out["descriptions"] = {k: content_hash(v) for k, v in descriptions.items()}
        return out

    def items(self, ctx, descriptions: dict[str, str] | None = None) -> list[Item]:
        cfg = ctx.cfg
        problems = {p.id: p for p in ctx.read(SampleProblems.problems)}
        files = ctx.path(SampleProblems.pddl)
        settings = self._answer_settings(ctx.config, descriptions or {})  # part of each key: as composed
        given = {**settings, **kind_configs(ctx.config, cfg)}  # what the job reads: the kinds' groups typed
        plans = cfg.cot.plans
        style = cfg.cot.style
        solutions = list(ctx.read(Solve.solutions))
        examples = None
        if style == "llm" and cfg.cot.example.source == "template":
            examples = Examples(
                problems,
                solutions,
                files,
                cfg.cot.example.steps,
                settings["example"]["template"],  # the template's settings as composed (in the key)
                descriptions or {},
                cfg.cot.seed,
            )
        self.examples: dict[str, str | None] = {}  # family -> the example problem most jobs got (stats)
        self.skipped: Counter = Counter()
        items, seen = [], set()
        if cfg.cot.per_problem == "one" and style != "direct":
            solutions = one_plan_per_problem(solutions, plans, cfg.cot.seed)
        for sol in solutions:
            p = problems.get(sol.problem_id)
            if p is None:
                raise PipelineError(
                    f"solve's solution for {sol.problem_id} has no problem in sample_problems; rerun solve (force=true)"
                )
            if p.family_split == "unseen":
                self.skipped["unseen_family"] += 1
                continue
            if sol.plan_kind not in plans:
                self.skipped[f"plan_kind_{sol.plan_kind}_not_in_cot.plans"] += 1
                continue
            if style == "direct":  # one direct answer per problem, whatever its plans
                if p.id in seen:
                    self.skipped["direct_one_answer_per_problem"] += 1
                    continue
                seen.add(p.id)
                seed = content_hash(["make_cot", p.id, "direct", settings])
            else:
                if (p.id, tuple(sol.plan)) in seen:  # the FF plan is often the optimal one
                    self.skipped["same_plan_twice"] += 1
                    continue
                seen.add((p.id, tuple(sol.plan)))
                seed = content_hash(["make_cot", p.id, sol.plan, sol.plan_kind, settings])
            example = examples.for_problem(p) if examples is not None else None
            if examples is not None:
                self.examples.setdefault(p.family, example.problem_id if example else None)
                if example is None:
                    self.skipped["no_example_for_family"] += 1
            text = example.text if example else ""
            job = CotJob(p, sol, files, style, cfg.cot.paraphrase, given, seed, text)
            extra = (content_hash(text),) if text else ()
            items.append(Item(ctx.key("make_cot", seed, content_hash(p.to_json()), sol.to_json(), *extra), job))
        return items

    def run(self, ctx) -> dict:
        descriptions = self._descriptions(ctx.cfg) if self._uses_llm(ctx.cfg) else {}
        items = self.items(ctx, descriptions)
        title = f"make_cot ({ctx.cfg.cot.style})"
        if self._uses_llm(ctx.cfg):
            answer = _LLMAnswers(ctx.config, descriptions)
            outcomes = ctx.map(answer, items, progress=title, batch=ctx.cfg.cot.llm.chunk)
            failures = answer.failures
            del answer  # free the model (GPU memory) before later stages run in this process
            gc.collect()
        else:
            # Template and symbolic answers are cached too: making them again costs more than reading them
            # back (issue 33: an unchanged rerun of 5,555 rows redid them all in 157 s), at the price of the
            # rows' third copy on disk (cache.jsonl, beside sft.jsonl and the datasets folder).
            outcomes, failures = ctx.map(cot_one, items, progress=title, chunksize=4), 0
        for it, o in zip(items, outcomes, strict=False):
            if o.transient:
                job = it.payload
                ctx.reject(
                    Rejection(
                        Reason.LLM_FAILED,
                        f"{o.transient}; rerun the stage to retry",
                        family=job.problem.family,
                        problem_id=job.problem.id,
                        key=it.key,
                        info={"split": job.problem.split, "plan": job.solution.plan},
                    )
                )
        return self.finish(ctx, items, outcomes, failures)

    @staticmethod
    def _descriptions(cfg) -> dict[str, str]:
        out = {}
        for ref in cfg.families:
            fam = load_family(ref, require_domain=False)
            out[fam.name] = fam.description_file.read_text(encoding="utf-8")
        return out

    # ---- outputs ----------------------------------------------------------------------------
    def finish(self, ctx, items: list[Item], outcomes: list[Outcome], failures: int = 0) -> dict:
        c = ctx.cfg.cot
        judged = [r for o in outcomes for r in o.records]
        sft = self.apply_checks(ctx, judged)
        # Preference pairs need a verified chosen answer: none from direct answers or from unverified rows.
        pairs = [] if c.style == "direct" else self._pairs(ctx, items, [r for r in sft if r.verified])
        ctx.write("sft", sft)
        ctx.write("preference", pairs)
        # sft/, preference/ and the card's header, unless the card says they hold these rows already.
        digest = rows_digest(ctx.cfg.run, sft, pairs)
        splits = {"sft": {r.split for r in sft}, "preference": {p.split for p in pairs}}
        head = written_header(ctx.dir, digest, splits)
        if head is None:
            head = card.header(save_datasets(ctx.dir, sft, pairs), ctx.cfg.run, digest)
        tokenizer = c.tokenizer or ctx.cfg.model.path
        # The rows as JSON one at a time (stats) or only the samples (the card): never all at once.
        st = card.stats(
            (r.to_json() for r in sft),
            (p.to_json() for p in pairs),
            tokenizer,
            max_length=ctx.cfg.train.max_length,
            trust_remote_code=ctx.cfg.trust_remote_code,
        )
        st["rejected"] = dict(Counter(str(r.reason) for r in ctx.rejections))
        st["skipped"] = dict(self.skipped)
        st["checks"] = verdicts.checks_stats(judged, c.checks, c.style)
        st["paraphrase"] = verdicts.paraphrase_stats(sft, c.paraphrase)
        if getattr(self, "examples", None):
            st["example"] = {"source": c.example.source, "steps": c.example.steps, "by_family": self.examples}
        ctx.write("stats", st)
        n = c.card_samples
        ctx.write(
            "card",
            card.card_text(ctx.cfg.run, st, [r.to_json() for r in sft[:n]], [p.to_json() for p in pairs[:n]], n, head),
        )
        if items and not sft:
            raise StageFailed(f"make_cot kept no record; see {ctx.dir / 'rejected.jsonl'}")
        log.info(
            "make_cot: %d SFT records, %d preference pairs, %d rejected; card %s",
            len(sft),
            len(pairs),
            len(ctx.rejections),
            ctx.output_path("card"),
        )
        return {"stats": st, "llm_failures": failures, "preference_pairs": len(pairs)}

    @staticmethod
    def apply_checks(ctx, judged: list[CotRecord]) -> list[CotRecord]:
        """cot.checks on the LLM's answers: record keeps them all (verdicts in the rows), filter rejects the
        ones a check objects to (llm_check_failed for alignment CoTs, final_fails for direct answers)."""
        if ctx.cfg.cot.checks == "record":
            return judged
        kept = []
        for r in judged:
            if r.verified:
                kept.append(r)
                continue
            reason = Reason.FINAL_FAILS if r.style == "direct" else Reason.LLM_CHECK_FAILED
            ctx.reject(
                Rejection(
                    reason,
                    "; ".join(r.checks.get("failed", {}).values()) or "a check failed",
                    family=r.family,
                    problem_id=r.problem_id,
                    info={
                        "split": r.split,
                        "plan": r.plan,
                        "plan_kind": r.plan_kind,
                        "checks": r.checks.get("failed", {}),
                    },
                )
            )
        return kept

    def _pairs(self, ctx, items: list[Item], sft: list[CotRecord]) -> list[PreferencePair]:
        # The kind draws its pairs' choices from these (plain, as composed: they seed its generator).
        settings = {**OmegaConf.to_container(ctx.config.cot.preference, resolve=True), "seed": ctx.cfg.cot.seed}
        problems = {it.payload.problem.id: it.payload for it in items}
        by_problem: dict[str, list[CotRecord]] = {}
        for r in sft:
            by_problem.setdefault(r.problem_id, []).append(r)
        work = []
        for pid, records in by_problem.items():
            job = problems[pid]
            # A kind's own settings travel with the pairs' (grid: the rules and CoT-D parts its answers are made in).
            own = {k: job.settings[k] for k in (*kind_groups(), "format", "style") if k in job.settings}
            given = {**settings, **own}
            # Keyed by what the pairs are made of: the problem, its records as kept, the settings.
            key = ctx.key(
                "make_cot_pairs",
                content_hash(job.problem.to_json()),
                [content_hash(r.to_json()) for r in records],
                given,
            )
            work.append(Item(key, PairsJob(job.problem, job.files, records, given)))
        return [p for o in ctx.map(pairs_one, work, chunksize=4) for p in o.records]


@dataclass(frozen=True)
class PairsJob:
    """One problem's kept records on their way to preference pairs (the payload of ``pairs_one``)."""

    problem: Problem
    files: Path
    records: list[CotRecord]
    settings: dict


def pairs_one(job: PairsJob) -> Outcome:
    """One problem's preference pairs, and the rejected answers that were not worse (a pure function)."""
    made = kind(job.problem.task_kind).preference_pairs(job.problem, job.files, job.records, job.settings)
    return Outcome(records=list(made.pairs), rejections=list(made.rejections))
