"""evaluate: each model row plans the held-out problems; the validator scores every answer.

The evaluation set is the ``eval`` split of the seen families plus every
problem of the unseen families (``sample_problems``), or with ``eval.benchmark``
every problem of that benchmark folder (``stage=benchmark``'s fixed sets on the
reference domains, of this run or any other, or a plain folder of PDDL as PlanBench
and the IPC collections ship it, labelled by ``eval.labels`` through
:mod:`pipeline.benchmark_folder` and cached here), at most ``eval.limit`` per
family. Each problem is an episode of its task kind: for PDDL one turn,
the paper's B.2.3 system and user prompts (``prompt_cot`` adds one
instruction), the answer's last ``<FINAL>...</FINAL>`` block read by the
plan parser (``eval.extract``: lenient or strict, handed to the episode) and scored by the validator (success, goal
fraction,
progress score, first invalid step).

Rows are ``eval.models`` x ``eval.baselines`` (see :mod:`pipeline.evaluation.rows`);
the planner row answers with the kind's oracle (the symbolic planner) in
parallel worker processes; model rows generate in chunks of ``eval.chunk`` in
this process. Answers are cached per (row, problem) by the runner, keyed by the row, its
generation settings (``eval.extract`` among them: answers are scored before
they are stored) and the problem's content (its record, domain and problem
files, not their paths), so an
interrupted run resumes; an answer whose generation failed is transient
(scored as a failure in this run, asked again on a rerun). Outputs:
``results.jsonl`` (one record per answer) and ``summary.json`` (per row:
overall, per family, per bin, seen vs unseen).
"""

from __future__ import annotations

import gc
import logging
import random
import re
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pipeline import cost
from pipeline.benchmark_folder import folder_tasks, import_folder, references, stage_shaped
from pipeline.cost import CostRow
from pipeline.cot.compact import format_key
from pipeline.errors import ConfigError, InputFileError, LLMError, StageFailed
from pipeline.evaluation.rows import Row, model_llm_config, resolve_rows, row_sampling, row_stages, spec_problems
from pipeline.evaluation.scoring import SCORE_FORMAT, majority
from pipeline.evaluation.summary import summarize
from pipeline.io import content_hash
from pipeline.kinds import Score, kind
from pipeline.kinds.groups import kind_configs, kind_settings, unused_groups, with_settings
from pipeline.outputs import Output, RunReader
from pipeline.records import EvalAnswer, Problem
from pipeline.stages import Stage, register, with_kind_groups
from pipeline.stages.base_model import BaseModel
from pipeline.stages.benchmark import Benchmark
from pipeline.stages.sample_problems import SampleProblems
from pipeline.train.methods import methods
from pipeline.work import Item, Outcome

log = logging.getLogger("pipeline.evaluate")


def _bin_start(label: str) -> float:
    m = re.match(r"(\d+)", label)
    return float(m.group(1)) if m else float("inf")


def row_label(row: Row, baseline: str, k: int) -> str:
    if row.kind == "planner" or baseline == "plain":
        return row.name
    suffix = {"prompt_cot": "prompt_cot", "majority": f"majority@{k}", "pass_k": f"pass@{k}"}[baseline]
    return f"{row.name}+{suffix}"


@dataclass(frozen=True)
class EvalJob:
    """One row's answers to one problem (the payload of a map)."""

    problem: Problem
    files: Path
    label: str
    model_kind: str
    baseline: str
    params: dict  # generation settings (tokens, k, temperature, instruction) or the planner's


def _answer(
    job: EvalJob, sample: int, output: str, score: Score, tokens: int, prompt_tokens: int, finish_reason: str, **extra
) -> EvalAnswer:
    p = job.problem
    return EvalAnswer(
        **vars(score),
        problem_id=p.id,
        family=p.family,
        family_split=p.family_split,
        task_type=p.task_type,
        length_bin=p.length_bin,
        reference_length=p.reference_length,
        model=job.label,
        model_kind=job.model_kind,
        baseline=job.baseline,
        sample=sample,
        output=output,
        tokens=tokens,
        prompt_tokens=prompt_tokens,
        finish_reason=finish_reason,
        **extra,
    )


def planner_one(job: EvalJob) -> Outcome:
    """The reference rows: the kind's oracle answers (``planner``), a random legal action (``random``) or a kind's
    scripted policy (``policy`` rows, answered by the episode under the row's name), scored like any answer (pure:
    runs in workers; the random row's draws are seeded by eval.seed and the problem)."""
    k = kind(job.problem.task_kind)
    episode = k.episode(job.problem, job.files, job.params)
    outputs, finish, why = [], "", None
    rng = random.Random(content_hash(["random row", job.params.get("seed", 0), job.problem.id]))
    while (messages := episode.messages()) is not None:
        answer = episode.reference_answer(job.label if job.model_kind == "policy" else job.model_kind, rng)
        if answer is None and job.model_kind == "policy":
            raise ConfigError(
                [
                    (
                        f"eval.models: row {job.label!r} is a scripted policy of another task kind than "
                        f"'{job.problem.task_kind}' (family {job.problem.family})"
                    )
                ]
            )
        if answer is None and job.model_kind == "random":
            answer = k.random_answer(job.problem, job.files, job.params, messages, rng)
        elif answer is None:
            answer = k.oracle_answer(job.problem, job.files, job.params, messages)
        output, finish, why = answer.output, answer.finish_reason, answer.reason
        outputs.append(output)
        episode.feed(output)
        if why:
            break  # the oracle failed: the episode is scored as it stands
    score = episode.score()
    if why:
        score = replace(score, reason=why)
    return Outcome.keep(_answer(job, 0, "\n".join(outputs), score, 0, 0, finish))


class _ModelAnswers:
    """A model row's answers to chunks of jobs: every episode of the chunk advances one turn per generate call."""

    def __init__(self, row: Row, cfg: DictConfig, params: dict):
        from pipeline.llm import SamplingParams, sampling_params

        self.row, self.cfg = row, cfg
        self._llm = None  # loaded on the first chunk the cache does not hold: a resumed run may need none
        # The run's llm rows keep their own top_p and stop strings; model folders sample plainly.
        base = sampling_params(cfg.llm) if row.kind in ("llm", "endpoint") else SamplingParams()
        self.sp = replace(
            base,
            max_new_tokens=params["max_new_tokens"],
            temperature=params["temperature"],
            seed=params["seed"],
            **params.get("cuts", {}),
        )
        self.k, self.instruction = params["k"], params["instruction"]

    @property
    def llm(self):
        if self._llm is None:
            from pipeline.llm import make_llm

            self._llm = make_llm(model_llm_config(self.row, self.cfg), trust_remote_code=self.cfg.trust_remote_code)
        return self._llm

    def _chat(self, chat: list[dict]) -> list[dict]:
        if not self.instruction:
            return chat
        return [chat[0], {"role": "user", "content": f"{chat[1]['content']}\n\n{self.instruction}"}, *chat[2:]]

    def __call__(self, jobs: list[EvalJob]) -> list[Outcome]:
        episodes = [
            [kind(j.problem.task_kind).episode(j.problem, j.files, j.params) for _ in range(self.k)] for j in jobs
        ]
        usage = [
            [{"tokens": 0, "prompt_tokens": 0, "finish": "", "error": None, "text": ""} for _ in range(self.k)]
            for _ in jobs
        ]
        while True:
            live = [(i, s) for i, eps in enumerate(episodes) for s, ep in enumerate(eps) if ep.messages() is not None]
            if not live:
                break
            gens = self.llm.generate([self._chat(episodes[i][s].messages()) for i, s in live], self.sp)
            if all(g.finish_reason == "error" for g in gens):
                raise LLMError(
                    f"model row '{self.row.name}' ({self.row.source}): every request failed: {gens[0].error}"
                )
            for (i, s), g in zip(live, gens, strict=False):
                u = usage[i][s]
                u["tokens"] += g.completion_tokens
                u["prompt_tokens"] += g.prompt_tokens
                u["finish"] = g.finish_reason
                u["text"] = g.text if not u["text"] else f"{u['text']}\n{g.text}"  # every turn's answer
                if g.finish_reason == "error":
                    u["error"] = g.error
                    episodes[i][s].feed("")  # a failed turn ends the episode as a failure
                else:
                    episodes[i][s].feed(g.text)
        return [self._outcome(job, eps, uses) for job, eps, uses in zip(jobs, episodes, usage, strict=False)]

    def _outcome(self, job: EvalJob, episodes, usage) -> Outcome:
        def record(s: int, **extra) -> EvalAnswer:
            u = usage[s]
            score = episodes[s].score()
            if u["error"]:
                score = replace(score, reason=f"generation failed: {u['error']}")
            values = {"tokens": u["tokens"], "prompt_tokens": u["prompt_tokens"], **extra}
            return _answer(job, s, u["text"], score, finish_reason=u["finish"], **values)

        if job.baseline == "majority":
            i = majority([u["text"] for u in usage], job.params.get("extract", "lenient"))
            # the cost of the vote: every sample's tokens
            records = [record(i, tokens=sum(u["tokens"] for u in usage), votes=len(usage))]
        else:
            records = [record(s) for s in range(len(usage))]
        if any(u["error"] for u in usage):  # used in this run, not cached: a rerun asks again
            return Outcome(records=records, transient="generation failed")
        return Outcome(records=records)

    def close(self) -> None:
        if self._llm is not None:  # free the model (GPU memory) before the next row loads its own
            self._llm = None
            gc.collect()


def own_benchmark(cfg: DictConfig) -> bool:
    """Whether eval.benchmark is this run's own benchmark stage folder."""
    folder = Path(cfg.eval.benchmark).expanduser().resolve()
    return folder == RunReader.of(cfg).folder(Benchmark).resolve()


def plain_benchmark(cfg: DictConfig) -> bool:
    """Whether eval.benchmark is a plain folder of PDDL (PlanBench's, an IPC domain's), not a benchmark stage's."""
    folder = cfg.eval.benchmark
    return folder is not None and not own_benchmark(cfg) and not stage_shaped(Path(folder).expanduser())


def benchmark_problems(folder: Path) -> list[str]:
    """What is wrong with a benchmark folder, as messages naming eval.benchmark."""
    if stage_shaped(folder):
        bench = RunReader.stage_folder(Benchmark, folder)
        if bench.path(Benchmark.pddl).is_dir():
            return []
        return [f"eval.benchmark={folder}: {Benchmark.problems.file} but no {Benchmark.pddl.file}/ beside it"]
    try:
        folder_tasks(folder)  # the layout only: the files are parsed when they are labelled
    except InputFileError as exc:
        return [
            (
                f"eval.benchmark={folder}: expected a benchmark folder with {Benchmark.problems.file} and "
                f"{Benchmark.pddl.file}/ (as `python -m pipeline stage=benchmark` writes them under "
                f"outputs/<run>/benchmark) or a plain folder of PDDL (a domain and its problems): {exc}"
            )
        ]
    return []


def problem_text_hash(p: Problem, files: Path, texts: dict[str, str]) -> str:
    """Content hash of a problem's domain and problem files (each file read once per call site's ``texts``)."""

    def text(rel: str) -> str:
        if rel not in texts:
            path = files / rel
            try:
                texts[rel] = content_hash(path.read_text(encoding="utf-8"))
            except OSError as exc:
                raise InputFileError(f"{path}: cannot read the file of problem {p.id} ({exc.strerror})") from None
        return texts[rel]

    # A kind without PDDL files (its problem lives in the record's data) has nothing more to hash.
    return content_hash([text(rel) if rel is not None else None for rel in (p.domain_file, p.problem_file)])


def _plain_count(folder: Path, limit: int | None) -> int:
    """The problems a plain PDDL folder gives, at most ``limit`` a family (0 when its layout is wrong: the config
    check says why)."""
    try:
        tasks = folder_tasks(folder)
    except InputFileError:
        return 0
    per_family = Counter(t.family for t in tasks)
    return sum(min(n, limit) if limit is not None else n for n in per_family.values())


SAMPLED = ("majority", "pass_k")  # baselines that answer k times a problem


def _cost_label(model: str, baseline: str, k: int) -> str:
    suffix = {"plain": "", "prompt_cot": "+prompt_cot", "majority": f"+majority@{k}", "pass_k": f"+pass@{k}"}
    return f"{model}{suffix.get(baseline, '+' + baseline)}"


@register
class Evaluate(Stage):
    name = "evaluate"
    requires = ("sample_problems",)
    config_keys = with_kind_groups("eval", "model", "llm", "planner", "cot")
    results = Output("results", "results.jsonl", EvalAnswer)
    summary = Output("summary", "summary.json", format="json")

    def upstream(self, cfg: DictConfig) -> tuple[str, ...]:
        # Trained models are inputs too: a retrained sft must make a finished evaluation out of date.
        # With eval.benchmark the problems come from that folder: the run's own benchmark stage is then an
        # upstream (its manifest hashed), another folder is read as it is.
        if cfg.eval.get("benchmark") is None:
            return (*self.requires, *row_stages(cfg))
        own = (Benchmark.name,) if own_benchmark(cfg) else ()
        return (*own, *row_stages(cfg))

    def after(self) -> tuple[str, ...]:
        # Whatever eval.benchmark and eval.models say, a chain evaluates after the benchmark and the models.
        return (*self.requires, Benchmark.name, BaseModel.name, *methods())

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        # Of cot, only the format: the prompt the models are asked in is the one they were trained on.
        # A grid prompt also says which CoT-D parts to answer (cot.style=plan: none): the style is then kept too.
        unused = unused_groups(cfg)
        kept = ("format",) if unused else ("format", "style")
        # eval.labels label a plain PDDL folder only: with any other evaluation set they change nothing.
        labels = () if plain_benchmark(cfg) else ("eval.labels",)
        return (*self.config_ignore, *(f"cot.{key}" for key in cfg.cot if key not in kept), *unused, *labels)

    def cost(self, cfg: DictConfig) -> list[CostRow]:
        """Per row of eval.models x eval.baselines one answer per problem (k for majority and pass_k), up to
        eval.max_new_tokens, over the evaluation set (the eval split of the seen families and every problem of
        the unseen ones, or with eval.benchmark the benchmark.sets sizes), at most eval.limit a family. The
        planner row generates nothing."""
        # A benchmark is every family of its sets, whatever `families` (the training families) lists.
        folder = cost.setting(cfg, "eval.benchmark")
        evaluated = list(cost.setting(cfg, "benchmark.sets") or {}) if folder is not None else cost.families(cfg)
        problems = sum(cost.eval_problems(cfg, f) for f in evaluated)
        if folder is not None and Path(folder).expanduser().is_dir() and not stage_shaped(Path(folder).expanduser()):
            problems = _plain_count(Path(folder).expanduser(), cost.setting(cfg, "eval.limit"))
        k = int(cost.setting(cfg, "eval.k", 1))
        budget = int(cost.setting(cfg, "eval.max_new_tokens", 0))
        rows = []
        for model in (str(m) for m in cost.setting(cfg, "eval.models", [])):
            if model == "planner":
                continue  # the symbolic planner: no generation
            for baseline in cost.setting(cfg, "eval.baselines", []):
                n = problems * (k if baseline in SAMPLED else 1)
                rows.append(CostRow(self.name, _cost_label(model, baseline, k), n, n * budget))
        return rows

    def validate_config(self, cfg: DictConfig) -> list[str]:
        problems = spec_problems(cfg.eval.models) + self._variant_problems(cfg)
        if "llm" in [str(m) for m in cfg.eval.models]:
            # The llm row builds the run's llm when it answers: what make_llm would refuse then (an unset
            # llm.model, say), refused before the first stage rather than after the benchmark is drawn.
            from pipeline.llm.config import problems as llm_problems

            problems += llm_problems(cfg)
        folder = cfg.eval.get("benchmark")
        if folder is None or own_benchmark(cfg):  # the run's own is checked when it has run
            return problems
        return problems + benchmark_problems(Path(folder))

    def _variant_problems(self, cfg: DictConfig) -> list[str]:
        """Each variant names a row of eval.models, its label is its own, and its settings are its kinds' keys."""
        models = [str(m) for m in cfg.eval.models]
        out = []
        for label, v in (cfg.eval.get("variants") or {}).items():
            where = f"eval.variants.{label}"
            if str(v.row) not in models:
                out.append(f"{where}.row={v.row!r}: not one of eval.models ({', '.join(models)})")
            if label in models:
                out.append(f"{where}: the label is a row of eval.models already")
            try:
                with_settings(cfg, OmegaConf.to_container(v.settings, resolve=True), f"{where}.settings")
            except ConfigError as exc:
                out += exc.problems
        return out

    def _source(self, ctx) -> tuple[list[Problem], Path]:
        """The problems to choose from and the folder their files are relative to."""
        folder = ctx.cfg.eval.benchmark
        if folder is None:
            return ctx.read(SampleProblems.problems), ctx.path(SampleProblems.pddl)
        if own_benchmark(ctx.cfg):
            return ctx.read(Benchmark.problems), ctx.path(Benchmark.pddl)
        if plain_benchmark(ctx.cfg):
            # Imported as stage=benchmark would (labelled and cached in this stage): the files stay where they are.
            path = Path(folder).expanduser().resolve()
            # eval.limit before labelling: the problems it leaves out are not worth a planner's time
            return import_folder(ctx, path, ctx.cfg.eval.labels, f"label {path.name}", ctx.cfg.eval.limit), path
        problems = benchmark_problems(Path(folder))
        if problems:
            raise InputFileError("; ".join(problems))
        bench = RunReader.stage_folder(Benchmark, Path(folder))  # another run's, or a copy: not this run's upstream
        return bench.read(Benchmark.problems), bench.path(Benchmark.pddl)

    def _problems(self, ctx) -> tuple[list[Problem], Path]:
        limit = ctx.cfg.eval.limit
        benchmark = ctx.cfg.eval.benchmark is not None
        source, files = self._source(ctx)
        out, per_family = [], {}
        for p in source:
            if not benchmark and p.family_split == "seen" and p.split != "eval":
                continue  # a benchmark's problems are all for evaluation
            n = per_family.get(p.family, 0)
            if limit is not None and n >= limit:
                continue
            per_family[p.family] = n + 1
            out.append(p)
        return out, files

    def _params(self, ctx, row: Row, baseline: str) -> dict:
        e = ctx.cfg.eval
        # The episode reads the plan with eval.extract and scores it before the answer is stored: in the key.
        extract = e.extract
        # eq. 10's reading (eval.progress): keyed only when it is not the target reading, so that answers
        # stored before the key existed keep their keys.
        reading = {"progress": e.progress} if e.progress != "target" else {}
        # The prompt's format (cot.format): the models are asked in the one they were trained on.
        shape = format_key(ctx.cfg.cot.format)
        # A kind's own settings (grid: the game rules and the filter), in the runs that have a family of that kind.
        own = kind_settings(ctx.config)
        if own:  # the style the models were trained in decides the parts a grid prompt asks for
            own["style"] = ctx.cfg.cot.style
        if row.kind == "planner":
            return {
                "planner_mode": e.planner_mode,
                "planner_timeout": ctx.cfg.planner.timeout,
                "memory_mb": ctx.cfg.planner.memory_mb,
                "extract": extract,
                **reading,
                **own,
            }
        if row.kind in ("random", "policy"):
            return {"seed": e.seed, "extract": extract, **reading, **shape, **own}
        sampled = baseline in ("majority", "pass_k")
        temperature, cuts = e.sample_temperature if sampled else 0.0, {}
        # eval.decoding=model: the model card's sampling (model.sampling) for every answer of its rows,
        # greedy ones included; rows whose model has no preset keep the greedy / sample_temperature default.
        card = row_sampling(row, ctx.cfg) if e.decoding == "model" else None
        if card is not None:
            temperature = card["temperature"]
            cuts = {"top_p": card["top_p"], "top_k": card["top_k"], "min_p": card["min_p"]}
        params = {
            "max_new_tokens": e.max_new_tokens,
            "k": e.k if sampled else 1,
            "seed": e.seed,
            "backend": e.backend,
            "dtype": e.dtype,
            "temperature": temperature,
            "instruction": e.prompt_cot_instruction if baseline == "prompt_cot" else None,
            "extract": extract,
            **reading,
            **shape,
            **own,
        }
        if cuts:  # only when set: answers stored before the key existed keep their keys
            params["cuts"] = cuts
        return params

    def _items(
        self,
        ctx,
        row: Row,
        baseline: str,
        label: str,
        problems: list[Problem],
        files: Path,
        settings: dict | None = None,
    ) -> list[Item]:
        """One item per problem. The key holds the row's name and source, not only its fingerprint:
        ``base`` and ``sft`` may share a fingerprint and must not share answers. It holds the problem's
        content (record, domain and problem text), not where its files lie: a benchmark evaluated from
        another folder, or a regenerated domain, is told apart by what it is."""
        params = self._params(ctx, row, baseline)
        # The key holds the kinds' groups as composed; the episodes get them typed (settings["grid"].rules).
        typed = {**params, **kind_configs(ctx.config, ctx.cfg)}
        if settings:  # a variant's groups, changed (in its key and its episodes)
            plain, changed = with_settings(ctx.config, settings, f"eval.variants.{label}.settings")
            params.update(plain)
            typed.update(changed)
        # SCORE_FORMAT: answers scored by an older scorer are scored again, not loaded without its fields.
        fixed = ("evaluate", row.name, row.kind, row.source, row.fingerprint, baseline, params, SCORE_FORMAT)
        texts: dict[str, str] = {}
        return [
            Item(
                ctx.key(*fixed, content_hash(p.to_json()), problem_text_hash(p, files, texts)),
                EvalJob(p, files, label, row.kind, baseline, typed),
            )
            for p in problems
        ]

    def run(self, ctx) -> dict:
        e = ctx.cfg.eval
        rows = resolve_rows(ctx)
        problems, files = self._problems(ctx)
        if not problems:
            where = (
                f"eval.benchmark={e.benchmark} holds no problem"
                if e.benchmark is not None
                else "sample_problems kept no eval-split or unseen problem"
            )
            raise StageFailed(f"the evaluation set is empty: {where}")
        if e.benchmark is not None:
            refs = references(problems)
            log.info(
                "evaluate: benchmark %s: %d problems of %s (reference lengths: %s)",
                e.benchmark,
                len(problems),
                ", ".join(sorted({p.family for p in problems})),
                ", ".join(f"{n} {ref}" for ref, n in refs.items()),
            )
        for row in rows:  # a scripted row plays only its own kind's episodes
            other = sorted({p.family for p in problems if row.kind == "policy" and p.task_kind != row.source})
            if other:
                raise ConfigError(
                    [
                        (
                            f"eval.models: {row.name!r} is the {row.source} task kind's scripted policy; "
                            f"families {', '.join(other)} are of another kind"
                        )
                    ]
                )
        # The reference rows answer once, as they are; the model rows with every baseline.
        fixed = {"planner": "planner", "random": "plain", "policy": "plain"}
        plan_rows = [(row, b) for row in rows for b in ([fixed[row.kind]] if row.kind in fixed else e.baselines)]
        labels = [row_label(row, b, e.k) for row, b in plan_rows]
        # eval.variants: a row evaluated again with other kind settings (greedy, as its plain row), its own label.
        by_spec = dict(zip((str(m) for m in e.models), rows, strict=True))
        changed: dict[str, dict] = {}
        for label, v in (ctx.config.eval.get("variants") or {}).items():
            row = by_spec[str(v.row)]
            plan_rows.append((row, fixed.get(row.kind, "plain")))
            labels.append(str(label))
            changed[str(label)] = OmegaConf.to_container(v.settings, resolve=True)
        if len(set(labels)) != len(labels):
            raise ConfigError(["eval.models x eval.baselines (and eval.variants): two rows get the same label"])
        records: list[EvalAnswer] = []
        transient = 0
        for (row, baseline), label in zip(plan_rows, labels, strict=False):
            items = self._items(ctx, row, baseline, label, problems, files, changed.get(label))
            log.info("evaluate %s: %d problems (%s)", label, len(items), row.source)
            if row.kind in fixed:
                outcomes = ctx.map(planner_one, items, progress=f"evaluate {label}")
            else:
                answers = _ModelAnswers(row, ctx.config, items[0].payload.params)
                try:
                    outcomes = ctx.map(answers, items, progress=f"evaluate {label}", batch=e.chunk)
                finally:
                    answers.close()
            records += [r for o in outcomes for r in o.records]
            transient += sum(1 for o in outcomes if o.transient)
        return self.finish(ctx, problems, plan_rows, labels, records, transient)

    def finish(self, ctx, problems, plan_rows, labels, records: list[EvalAnswer], transient: int) -> dict:
        families = {}
        for p in problems:
            families.setdefault(p.family, p.family_split)
        bins = sorted({p.length_bin for p in problems}, key=_bin_start)
        meta = [
            {"name": label, "kind": row.kind, "baseline": b, "source": row.source}
            for (row, b), label in zip(plan_rows, labels, strict=False)
        ]
        summary = summarize([r.to_json() for r in records], meta, families, bins)
        ctx.write("results", records)
        ctx.write("summary", summary)
        for name, m in summary["models"].items():
            o = m["overall"]
            log.info(
                "evaluate %s: success %.3f, progress %.3f, valid %.3f on %d problems, %.0f tokens/answer",
                name,
                o["success_rate"],
                o["progress_score"],
                o["valid_rate"],
                o["n"],
                o["mean_tokens"],
            )
        if transient:
            log.warning(
                "evaluate: %d answers failed to generate (scored as failures, not stored: rerun to retry)", transient
            )
        return {
            "models": {name: m["overall"] for name, m in summary["models"].items()},
            "problems": len(problems),
            # how the problems' reference lengths were found (a plain folder's: labelled by eval.labels)
            "references": references(problems),
            "rows": len(labels),
            "generation_errors": transient,
        }
